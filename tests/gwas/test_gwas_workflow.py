"""The gwas rules on a tiny GWAS-only batch: degenerate traits skipped with their reason while the
others finish, a SNP without position kept out of the loci, and p-values identical to bare GEMMA."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from cereal3d.gwas.plink import Genotypes, write_plink
from helpers_workflow import copy_workflow, snakemake, write_yaml

N, M = 150, 1200
PLACED_QTL, UNPLACED_QTL = 300, 900  # SNP indices; the second one's .bim position is -9


def write_batch(folder: Path) -> dict:
    """PLINK files, a phenotype table and a GFF3 for a GWAS-only batch; returns the gwas config."""
    rng = np.random.default_rng(11)
    dosages = rng.integers(0, 3, (M, N)).astype(np.int8)
    ids = [f"L{i:03d}" for i in range(N)]
    bim = pd.DataFrame({"chrom": np.where(np.arange(M) < M // 2, "1", "2"),
                        "snp": [f"s{j}" for j in range(M)], "cm": 0,
                        "pos": (np.arange(M) % (M // 2) + 1) * 5000, "a1": "A", "a2": "G"})
    bim.loc[UNPLACED_QTL, "pos"] = -9
    fam = pd.DataFrame({"fid": ids, "iid": ids, "father": "0", "mother": "0", "sex": "0",
                        "phenotype": "-9"})
    write_plink(folder / "g", Genotypes(dosages, bim, fam))
    signal = 20 + 2.0 * dosages[PLACED_QTL] + 2.0 * dosages[UNPLACED_QTL] + rng.normal(0, 1, N)
    table = pd.DataFrame({"landrace": ids, "signal_cm": [f"{v:.4f}" for v in signal],
                          "constant_cm": "12.5", "empty_cm": "NA", "three_cm": "NA"})
    table.loc[:4, "signal_cm"] = "-9.0"  # the missing code, written as a float
    table.loc[:2, "three_cm"] = ["1.5", "2.5", "3.0"]
    table.to_csv(folder / "phenotypes.tsv", sep="\t", index=False)
    (folder / "genes.gff3").write_text(
        "##gff-version 3\n"
        f"chr1\tx\tgene\t{(PLACED_QTL + 1) * 5000 - 2000}\t{(PLACED_QTL + 1) * 5000 + 2000}\t.\t+\t.\t"
        "ID=gene:G1;Name=near1\n")
    return {"genotypes": str(folder / "g"), "annotation": str(folder / "genes.gff3"),
            "known_genes": None, "traits": ["signal_cm", "constant_cm", "empty_cm", "three_cm"],
            "phenotypes": {"measured": False, "external": str(folder / "phenotypes.tsv")},
            "lmm": {"snp_chunks": 3}}


@pytest.fixture(scope="module")
def gwas_run(tmp_path_factory):
    root = tmp_path_factory.mktemp("gwas_only")
    work = copy_workflow(root / "wf")
    override = write_yaml(work / "batch.yaml", {"gwas": write_batch(root)})
    done = snakemake(work, "--cores", "2", "--configfile", "config/config.yaml", str(override),
                     "--", "results/tables/gwas_summary.tsv")
    assert done.returncode == 0, done.stderr[-3000:]
    return work, pd.read_csv(work / "results/tables/gwas_summary.tsv", sep="\t").set_index("trait")


@pytest.mark.workflow
def test_degenerate_traits_are_skipped_with_their_reason_and_the_others_finish(gwas_run):
    work, summary = gwas_run
    assert summary["status"].to_dict() == {"signal_cm": "analysed", "constant_cm": "skipped",
                                           "empty_cm": "skipped", "three_cm": "skipped"}
    assert "no variance" in summary.loc["constant_cm", "reason"]
    assert summary.loc["empty_cm", "reason"].startswith("only 0 genotyped")
    assert summary.loc["three_cm", "reason"].startswith("only 3 genotyped")
    assert summary.loc[["constant_cm", "empty_cm", "three_cm"], "lambda_gc"].isna().all()
    assert summary.loc["signal_cm", "n"] == N - 5  # the five -9.0 cells are missing
    for trait in ("constant_cm", "empty_cm", "three_cm"):
        assert not (work / "results/gwas" / trait).exists()  # no outputs pretending to be results
        assert f"{trait}: SKIPPED" in (work / "logs/gwas/phenotypes.log").read_text()
        assert f"{trait}: SKIPPED" in (work / "logs/gwas/summary.log").read_text()


@pytest.mark.workflow
def test_snp_without_position_is_counted_and_joins_no_locus(gwas_run):
    work, summary = gwas_run
    assoc = pd.read_csv(work / "results/gwas/signal_cm/assoc.tsv", sep="\t")
    leads = pd.read_csv(work / "results/gwas/signal_cm/leads.tsv", sep="\t")
    unplaced = assoc.set_index("rs").loc[f"s{UNPLACED_QTL}"]
    assert unplaced["ps"] == -9 and unplaced["p_wald"] < 0.05 / M  # a real hit, but unplaced
    assert summary.loc["signal_cm", "snps_without_position"] == 1
    assert leads["snp"].tolist() == [f"s{PLACED_QTL}"] and (leads["window_start"] > 0).all()
    assert f"s{UNPLACED_QTL}" in (work / "logs/gwas/results_signal_cm.log").read_text()


@pytest.mark.workflow
def test_chunked_p_values_are_bit_identical_to_one_bare_gemma_run(gwas_run, tmp_path):
    work, _ = gwas_run
    results = work / "results/gwas"
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1"}
    subprocess.run(["gemma", "-bfile", str(results / "genotypes/qc"), "-p",
                    str(results / "gemma_phenotypes/signal_cm.txt"), "-k",
                    str(results / "kinship/kinship.cXX.txt"), "-c", str(results / "kinship/covariates.txt"),
                    "-lmm", "1", "-maf", "0.05", "-miss", "0.05", "-o", "bare"],
                   cwd=tmp_path, env=env, check=True, capture_output=True)
    bare = (tmp_path / "output/bare.assoc.txt").read_text()
    assert (results / "signal_cm/assoc.tsv").read_text() == bare
    assert len(bare.splitlines()) == M + 1


@pytest.mark.workflow
def test_logs_state_the_settings_that_differ_from_gemmas_defaults(gwas_run):
    work, _ = gwas_run
    logs = work / "logs/gwas"
    assert "GEMMA's default 0.01" in (logs / "genotype_qc.log").read_text()
    assert f"over all {N} genotyped landraces" in (logs / "kinship.log").read_text()
    assert "top 3 kinship eigenvectors (gwas.lmm.n_pcs; GEMMA's default is none)" in (
        logs / "kinship.log").read_text()
    assert "values beyond mean +- 3 SD dropped per trait" in (logs / "phenotypes.log").read_text()
    assert "1 kept SNPs have no position" in (logs / "genotype_qc.log").read_text()
