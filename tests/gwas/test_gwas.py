"""GWAS library: lambda_GC, clumping and candidate windows, phenotype cleaning, GEMMA's sharp edges."""

from __future__ import annotations

import os
import subprocess
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from cereal3d.errors import InputError
from cereal3d.gwas import clump, gemma
from cereal3d.gwas.phenotypes import CleaningRules, aligned, assemble, read_numeric_table
from cereal3d.gwas.plink import Genotypes, write_plink
from cereal3d.gwas.plots import one_per_cell
from cereal3d.gwas.qc import snp_chunks
from cereal3d.gwas.screen import ANALYSED, SKIPPED, TraitScreen, screen_trait
from cereal3d.gwas.stats import lambda_gc, qq_band
from cereal3d.gwas.summary import summary_row, summary_table
from fixtures.defaults import default_config

CONFIG = default_config()
RULES = CleaningRules.from_config(CONFIG["gwas"]["phenotypes"])
FAM = [f"L{i:03d}" for i in range(1, 41)]


# ---------------------------------------------------------------- lambda_GC
def test_lambda_gc_of_uniform_p_values_is_one():
    p = np.random.default_rng(1).uniform(size=200_000)
    assert lambda_gc(p) == pytest.approx(1.0, abs=0.01)


def test_lambda_gc_recovers_a_known_inflation():
    chi2 = stats.chi2.rvs(df=1, size=200_000, random_state=2) * 1.3
    assert lambda_gc(stats.chi2.sf(chi2, df=1)) == pytest.approx(1.3 * 0.4549 / 0.456, abs=0.02)


def test_qq_band_contains_the_expected_line():
    expected, lower, upper = qq_band(1000)
    assert np.all(lower <= expected) and np.all(expected <= upper)


# ---------------------------------------------------------------- clumping and candidates
ASSOC = pd.DataFrame({
    "chr": [1, 1, 1, 1, 2, 2],
    "rs": ["a", "b", "c", "d", "e", "f"],
    "ps": [1_000_000, 1_150_000, 1_300_000, 5_000_000, 1_000_000, 1_050_000],
    "beta": 0.5, "se": 0.1, "af": 0.3,
    "p_wald": [1e-9, 1e-12, 1e-8, 0.5, 1e-7, 1e-10],
})


def test_clumping_groups_hits_within_the_window_around_the_lowest_p():
    leads = clump.clump(ASSOC, "p_wald", 1e-6, window_kb=200)
    # b (1e-12) takes a (150 kb away) and c (150 kb); f takes e; d is not significant
    assert leads["snp"].tolist() == ["b", "f"]
    assert leads["n_significant_snps"].tolist() == [3, 2]
    assert (leads.loc[0, "window_start"], leads.loc[0, "window_end"]) == (950_000, 1_350_000)


def test_clumping_starts_a_new_locus_beyond_the_window():
    leads = clump.clump(ASSOC, "p_wald", 1e-6, window_kb=100)
    assert leads["snp"].tolist() == ["b", "f", "a", "c"]


def test_candidate_genes_are_those_overlapping_the_window_and_known_ones_marked():
    genes = pd.DataFrame({
        "gene_id": ["g_in", "g_edge", "g_out", "g_other_chrom", "g_lead"],
        "name": ["g_in", "g_edge", "g_out", "g_other_chrom", "LEAD1"],
        "chrom": ["1", "1", "1", "2", "1"],
        "start": [1_200_000, 1_349_000, 1_351_000, 1_150_000, 1_149_000],
        "end": [1_210_000, 1_400_000, 1_360_000, 1_160_000, 1_151_000],
    })
    known = pd.DataFrame({"gene_id": ["g_lead", "g_out"], "symbol": ["sd1", "far1"]})
    leads = clump.clump(ASSOC[ASSOC["chr"] == 1], "p_wald", 1e-6, window_kb=200)
    candidates = clump.candidate_genes(leads, genes, known)
    assert candidates["gene_id"].tolist() == ["g_lead", "g_in", "g_edge"]  # by distance to the lead
    assert candidates["distance_to_lead_bp"].tolist() == [0, 50_000, 199_000]
    assert candidates["known"].tolist() == [True, False, False]
    leads = clump.annotate_leads(leads, candidates)
    assert leads.loc[0, "known_genes"] == "sd1" and leads.loc[0, "n_candidate_genes"] == 3
    assert clump.lead_label(1, candidates) == "sd1"


def test_gff3_chromosome_names_match_plink_numbers(tmp_path):
    gff = tmp_path / "genes.gff3"
    gff.write_text("##gff-version 3\nchr01\tx\tgene\t10\t20\t.\t+\t.\tID=gene:G1;Name=abc1\n"
                   "chr01\tx\tmRNA\t10\t20\t.\t+\t.\tID=T1\nChr12\tx\tgene\t5\t9\t.\t-\t.\tID=G2\n")
    genes = clump.read_gff3_genes(gff)
    assert genes["gene_id"].tolist() == ["G1", "G2"]
    assert genes["name"].tolist() == ["abc1", "G2"]
    assert genes["chrom"].tolist() == ["1", "12"]


# ---------------------------------------------------------------- phenotypes
def write(path: Path, rows: list[str]) -> Path:
    path.write_text("\n".join(rows) + "\n")
    return path


def test_bad_phenotype_token_is_an_error_naming_line_column_and_value(tmp_path):
    path = write(tmp_path / "p.tsv", ["landrace\tt", "L001\t1.5", "L002\tabc", "L003\tNA", "L004\t"])
    with pytest.raises(InputError, match=r"line 3 column t: 'abc'"):
        read_numeric_table(path, ["t"], RULES.missing_values, RULES.physical_ranges)


def test_missing_codes_become_missing_not_values(tmp_path):
    path = write(tmp_path / "p.tsv", ["landrace\tt", "L001\t-9", "L002\tNA", "L003\t", "L004\t2"])
    table = read_numeric_table(path, ["t"], RULES.missing_values, RULES.physical_ranges)
    assert table["t"].isna().tolist() == [True, True, True, False]


def test_numeric_missing_codes_are_compared_as_numbers(tmp_path):
    cells = ["-9.0", "-9", " -9.00 ", "-9e0", "na", "nan", "-90", "-8.9", "9"]
    path = write(tmp_path / "p.tsv", ["landrace\tt", *(f"L{i:03d}\t{c}" for i, c in enumerate(cells))])
    table = read_numeric_table(path, ["t"], RULES.missing_values, RULES.physical_ranges)
    assert table["t"].isna().tolist() == [True] * 6 + [False] * 3
    assert table["t"].dropna().tolist() == [-90.0, -8.9, 9.0]


def test_values_outside_a_traits_physical_range_are_an_error_naming_file_line_and_column(tmp_path):
    path = write(tmp_path / "p.tsv", ["landrace\tpanicle_length_cm\tflag_leaf_angle_deg\tnull_trait",
                                      "L001\t21.5\t35\t-4", "L002\t-2.5\t40\t1",
                                      "L003\t20\t181\t2", "L004\t0\t180\t3"])
    with pytest.raises(InputError) as error:
        read_numeric_table(path, ["panicle_length_cm", "flag_leaf_angle_deg", "null_trait"],
                           RULES.missing_values, RULES.physical_ranges)
    message = str(error.value)
    assert message.startswith(str(path)) and "2 value(s) lie outside" in message
    assert "line 3 column panicle_length_cm: -2.5 (not in 0 to inf)" in message
    assert "line 4 column flag_leaf_angle_deg: 181 (not in 0 to 180)" in message
    assert "null_trait" not in message  # no unit suffix, no physical range


def test_infinite_phenotype_is_not_a_number(tmp_path):
    path = write(tmp_path / "p.tsv", ["landrace\tt", "L001\tinf", "L002\t1"])
    with pytest.raises(InputError, match=r"line 2 column t: 'inf'"):
        read_numeric_table(path, ["t"], RULES.missing_values, RULES.physical_ranges)


def test_unknown_landraces_are_an_error_listing_them():
    external = pd.DataFrame({"landrace": ["L001", "X9", "L002", "Y7"], "t": [1.0, 2.0, 3.0, 4.0]})
    with pytest.raises(InputError, match=r"2 landrace ID\(s\) are not in the genotype .fam: X9, Y7"):
        assemble(["t"], FAM, RULES, external=external, external_source="ext.tsv")


def test_flagged_values_are_dropped_before_averaging_and_reported():
    measured = pd.DataFrame({
        "sample": ["D1", "D2", "D3"], "landrace": ["L001", "L001", "L002"],
        "t": [10.0, 30.0, 12.0], "t_flags": ["", "leaf_occluded", ""],
    })
    table = assemble(["t"], FAM, RULES, measured=measured)
    assert table.values.set_index("landrace")["t"].to_dict() == {"L001": 10.0, "L002": 12.0}
    assert table.dropped[["sample", "trait", "value"]].values.tolist() == [["D2", "t", 30.0]]
    assert "leaf_occluded" in table.dropped.loc[0, "reason"]


def test_outliers_are_dropped_by_the_configured_rule_with_the_reason():
    values = np.r_[20 + stats.norm.ppf((np.arange(39) + 0.5) / 39), 60.0]  # 39 normal, 1 far off
    external = pd.DataFrame({"landrace": FAM, "t": values})
    table = assemble(["t"], FAM, RULES, external=external)
    assert table.dropped["landrace"].tolist() == ["L040"]
    assert "outlier" in table.dropped.loc[0, "reason"]
    mad = replace(RULES, outlier_method="mad")
    assert assemble(["t"], FAM, mad, external=external).dropped["landrace"].tolist() == ["L040"]
    off = replace(RULES, outlier_method="none")
    assert assemble(["t"], FAM, off, external=external).values["t"].notna().all()


def test_measured_values_replace_external_ones_for_captured_landraces():
    external = pd.DataFrame({"landrace": FAM[:5], "t": [1.0, 2.0, 3.0, 4.0, 5.0]})
    measured = pd.DataFrame({"sample": ["D1", "D2"], "landrace": ["L002", "L002"], "t": [7.0, 9.0]})
    measured_first = replace(RULES, outlier_method="none", precedence="measured")
    table = assemble(["t"], FAM, measured_first, measured=measured, external=external)
    assert table.values["t"].tolist() == [1.0, 8.0, 3.0, 4.0, 5.0]
    assert table.n_from_measured == {"t": 1}
    external_first = replace(measured_first, precedence="external")
    table = assemble(["t"], FAM, external_first, measured=measured, external=external)
    assert table.values["t"].tolist() == [1.0, 2.0, 3.0, 4.0, 5.0]


# ---------------------------------------------------------------- GEMMA
@pytest.fixture(scope="module")
def tiny_bfile(tmp_path_factory):
    """60 individuals x 400 SNPs with one causal SNP; small enough for GEMMA in a second."""
    rng = np.random.default_rng(5)
    n, m = 60, 400
    dosages = rng.integers(0, 3, (m, n)).astype(np.int8)
    ids = [f"L{i:03d}" for i in range(1, n + 1)]
    bim = pd.DataFrame({"chrom": "1", "snp": [f"s{j}" for j in range(m)], "cm": 0,
                        "pos": np.arange(1, m + 1) * 1000, "a1": "A", "a2": "G"})
    fam = pd.DataFrame({"fid": ids, "iid": ids, "father": "0", "mother": "0", "sex": "0",
                        "phenotype": "-9"})
    prefix = tmp_path_factory.mktemp("bfile") / "g"
    write_plink(prefix, Genotypes(dosages, bim, fam))
    y = dosages[17].astype(float) + rng.normal(0, 1, n)
    y[3] = np.nan
    gemma.write_phenotype(prefix.parent / "y.txt", y)
    return prefix, y, prefix.parent / "y.txt"


def test_lmm_p_values_and_pve_identical_to_a_direct_gemma_call(tiny_bfile, tmp_path):
    prefix, y, pheno = tiny_bfile
    run = gemma.kinship(prefix, len(y), tmp_path / "k", maf=0.05, max_missing=0.05)
    fit = gemma.lmm(prefix, run.output("cXX.txt"), pheno, tmp_path / "lmm", "wald", 0.05, 0.05)
    direct = tmp_path / "direct"
    direct.mkdir()
    (direct / "p.txt").write_text("".join("NA\n" if np.isnan(v) else f"{v!r}\n" for v in y.tolist()))
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1"}
    (direct / "ones.txt").write_text("1\n" * len(y))
    filters = ["-maf", "0.05", "-miss", "0.05"]
    subprocess.run(["gemma", "-bfile", str(prefix), "-p", "ones.txt", "-gk", "1", *filters, "-o", "k"],
                   cwd=direct, env=env, check=True, capture_output=True)
    subprocess.run(["gemma", "-bfile", str(prefix), "-p", "p.txt", "-k", "output/k.cXX.txt",
                    "-lmm", "1", *filters, "-o", "lmm"], cwd=direct, env=env, check=True, capture_output=True)
    ours = pd.read_csv(fit.assoc, sep="\t")
    theirs = pd.read_csv(direct / "output" / "lmm.assoc.txt", sep="\t")
    assert ours["p_wald"].tolist() == theirs["p_wald"].tolist()
    log = gemma.read_log(direct / "output" / "lmm.log.txt")
    assert fit.pve == float(log["pve estimate in the null model"])
    assert fit.n_individuals == len(y) - 1
    assert ours["p_wald"].idxmin() == 17


def test_gemma_write_failure_with_exit_0_is_an_error(tiny_bfile, tmp_path):
    prefix, y, pheno = tiny_bfile
    run = gemma.kinship(prefix, len(y), tmp_path / "k", maf=0.05, max_missing=0.05)
    # a real GEMMA that cannot write more than 512 bytes (a full disk): it exits 0 regardless
    limited = tmp_path / "gemma_full_disk"
    limited.write_text('#!/bin/sh\ntrap "" XFSZ\nulimit -f 1\nexec gemma "$@"\n')
    limited.chmod(0o755)
    with pytest.raises(gemma.GemmaError, match="missing or incomplete|association rows"):
        gemma.lmm(prefix, run.output("cXX.txt"), pheno, tmp_path / "lmm", "wald", 0.05, 0.05,
                  executable=str(limited))


def test_gemma_reporting_an_error_is_an_error(tiny_bfile, tmp_path):
    prefix, y, pheno = tiny_bfile
    with pytest.raises(gemma.GemmaError, match="exited|printed"):
        gemma.lmm(prefix, tmp_path / "no_such_kinship.txt", pheno, tmp_path / "lmm", "wald", 0.05, 0.05)


def test_phenotype_reaches_gemma_only_as_floats_with_na(tmp_path):
    gemma.write_phenotype(tmp_path / "p.txt", np.array([1.5, np.nan, -9.0]))
    assert (tmp_path / "p.txt").read_text() == "1.5\nNA\n-9.0\n"
    with pytest.raises(gemma.GemmaError, match="float"):
        gemma.write_phenotype(tmp_path / "q.txt", np.array(["1.5", "abc"]))


def test_configured_filters_are_always_passed_to_gemma(tiny_bfile, tmp_path):
    prefix, y, _ = tiny_bfile
    run = gemma.kinship(prefix, len(y), tmp_path / "k", maf=0.45, max_missing=0.01)
    assert run.command[run.command.index("-maf") + 1] == "0.45"
    assert run.command[run.command.index("-miss") + 1] == "0.01"
    assert 0 < int(run.log["number of analyzed SNPs/var"]) < 400  # some SNPs have MAF < 0.45


def test_kinship_close_to_identity_flags_the_reml_boundary(tiny_bfile, tmp_path):
    prefix, y, _ = tiny_bfile
    rng = np.random.default_rng(8)
    a = rng.normal(size=(len(y), 5))
    near_identity = tmp_path / "near_identity.txt"
    np.savetxt(near_identity, np.eye(len(y)) + 0.002 * (a @ a.T))
    noise = tmp_path / "noise.txt"  # under K ~ I, genetic and residual variance are not separable
    gemma.write_phenotype(noise, rng.normal(size=len(y)))
    fit = gemma.lmm(prefix, near_identity, noise, tmp_path / "lmm", "wald", 0.05, 0.05)
    assert fit.reml_boundary and fit.pve > 0.999


def test_a_trait_without_hits_gives_empty_leads_and_candidates():
    leads = clump.clump(ASSOC, "p_wald", 1e-20, window_kb=200)
    genes = pd.DataFrame({"gene_id": ["g"], "name": ["g"], "chrom": ["1"], "start": [1], "end": [9]})
    candidates = clump.candidate_genes(leads, genes, None)
    assert len(clump.annotate_leads(leads, candidates)) == 0 and len(candidates) == 0


def test_genotyped_landrace_without_phenotype_reaches_gemma_as_na(tmp_path):
    values = pd.DataFrame({"landrace": ["L002", "L001"], "t": [2.0, 1.0]})
    y = aligned(values, "t", ["L001", "L002", "L003"])
    gemma.write_phenotype(tmp_path / "p.txt", y)
    assert (tmp_path / "p.txt").read_text() == "1.0\n2.0\nNA\n"


# ---------------------------------------------------------------- traits screened before GEMMA
@pytest.mark.parametrize("values, reason", [
    (np.full(40, 12.5), "no variance: all 40 values are 12.5"),
    (12.5 + 1e-12 * np.arange(40), "no variance"),  # rounding, not variance
    (np.zeros(40), "no variance: all 40 values are 0"),
    (np.full(40, np.nan), "only 0 genotyped landrace(s) with a value"),
    (np.r_[1.0, 2.0, 3.0, np.full(37, np.nan)], "only 3 genotyped landrace(s) with a value"),
])
def test_degenerate_traits_are_skipped_with_the_reason(values, reason):
    screen = screen_trait("t", values, min_individuals=30)
    assert screen.status == SKIPPED and screen.reason.startswith(reason)


def test_a_trait_with_enough_varying_values_goes_to_gemma():
    values = np.r_[np.linspace(10, 11, 30), np.full(10, np.nan)]
    assert screen_trait("t", values, min_individuals=30) == TraitScreen("t", 30, ANALYSED, "")


def test_summary_lists_skipped_traits_with_reason_and_no_statistics():
    screen = pd.DataFrame({"trait": ["a", "b"], "n": [40, 3], "status": [ANALYSED, SKIPPED],
                           "reason": ["", "only 3"]})
    fit = {"trait": "a", "n_individuals": 40, "n_snps": 100, "n_snps_without_position": 2,
           "pve": 0.5, "se_pve": 0.1, "lambda_gc": 1.01, "n_significant_snps": 0,
           "n_suggestive_snps": 0, "reml_boundary": False}
    empty = pd.DataFrame(columns=clump.CANDIDATE_COLUMNS)
    table = summary_table(screen, {"a": summary_row(fit, pd.DataFrame(columns=clump.LEAD_COLUMNS), empty)})
    assert table["status"].tolist() == [ANALYSED, SKIPPED]
    assert table.loc[1, "reason"] == "only 3" and table.loc[1, "n"] == 3
    assert table.loc[1, ["snps", "pve", "lambda_gc", "loci"]].isna().all()
    assert table.loc[0, "snps_without_position"] == 2


# ---------------------------------------------------------------- SNP chunks
def test_snp_chunks_are_contiguous_and_cover_every_snp_once():
    snps = pd.Series([f"s{i}" for i in range(10)])
    chunks = snp_chunks(snps, 3, "g.bim")
    assert [len(c) for c in chunks] == [3, 4, 3] and sum(chunks, []) == snps.tolist()


def test_snp_chunks_refuse_repeated_ids():
    snps = pd.Series(["a", ".", ".", "b"])
    with pytest.raises(InputError, match=r"g.bim: 1 SNP ID\(s\) appear more than once \(\.\)"):
        snp_chunks(snps, 2, "g.bim")
    assert snp_chunks(snps, 1, "g.bim") == [snps.tolist()]  # one chunk needs no -snps


def test_chunks_of_different_null_models_are_not_concatenated(tiny_bfile, tmp_path):
    prefix, y, pheno = tiny_bfile
    run = gemma.kinship(prefix, len(y), tmp_path / "k", maf=0.05, max_missing=0.05)
    other = tmp_path / "other.txt"
    gemma.write_phenotype(other, np.random.default_rng(3).normal(size=len(y)))
    chunks = []
    for i, (phenotype, ids) in enumerate([(pheno, ["s1", "s2"]), (other, ["s3", "s4"])]):
        (tmp_path / f"{i}.snps").write_text("\n".join(ids) + "\n")
        chunks.append(gemma.lmm(prefix, run.output("cXX.txt"), phenotype, tmp_path / f"c{i}", "wald",
                                0.05, 0.05, snps=tmp_path / f"{i}.snps"))
    with pytest.raises(gemma.GemmaError, match="another null model"):
        gemma.concatenate_chunks(chunks, tmp_path / "assoc.txt", tmp_path / "log.txt")


# ---------------------------------------------------------------- SNPs without position
def test_snps_without_position_join_no_locus_and_are_listed_apart():
    assoc = ASSOC.assign(ps=[1_000_000, -9, 1_300_000, 5_000_000, 0, 1_050_000])
    assoc.loc[assoc["rs"] == "f", "chr"] = 0
    leads = clump.clump(assoc, "p_wald", 1e-6, window_kb=200)
    assert leads["snp"].tolist() == ["a", "c"]  # b (-9), e (0) and f (chromosome 0) are unplaced
    assert (leads["pos"] > 0).all() and (leads["window_start"] >= 1).all()
    assert clump.unplaced_hits(assoc, "p_wald", 1e-6)["rs"].tolist() == ["b", "f", "e"]


# ---------------------------------------------------------------- plots
def test_thinning_keeps_one_point_per_cell_and_every_isolated_point():
    rng = np.random.default_rng(4)
    bulk = rng.uniform(0, 1, (100_000, 2))  # dense: far more points than cells
    isolated = np.array([[5.0, 9.0], [7.0, 3.0]])
    x, y = np.r_[bulk[:, 0], isolated[:, 0]], np.r_[bulk[:, 1], isolated[:, 1]]
    kept = one_per_cell(x, y, (0, 10), (0, 10), (100, 100))
    assert len(kept) == 100 + 2  # the 10 x 10 cells under the bulk, and both isolated points
    assert set(kept[-2:]) == {100_000, 100_001}


def test_qq_band_at_chosen_ranks_equals_the_full_band():
    full = qq_band(1000)
    ranks = np.array([1, 10, 500, 1000])
    assert all(np.array_equal(f[ranks - 1], part) for f, part in zip(full, qq_band(1000, ranks)))
