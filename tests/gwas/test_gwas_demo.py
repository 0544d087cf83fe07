"""GWAS on the demo population: calibration, planted QTLs found, and the workflow's own outputs."""

from __future__ import annotations

import copy
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from cereal3d.gwas import gemma
from cereal3d.gwas.plink import write_plink
from cereal3d.gwas.qc import filter_snps
from cereal3d.gwas.stats import kinship_principal_components, lambda_gc
from cereal3d.simulate.population import NULL_TRAIT, PopulationConfig, simulate_population
from helpers_workflow import copy_workflow, snakemake, write_yaml
from fixtures.defaults import default_config

ROOT = Path(__file__).resolve().parents[2]
CONFIG = default_config()


@pytest.fixture(scope="module")
def demo_gwas(tmp_path_factory):
    """The demo population exactly as the default config makes it (20,000 SNPs, demo seed) through
    QC, kinship and every trait's LMM with the default gwas settings, two traits at a time."""
    cfg, gwas = copy.deepcopy(CONFIG["demo"]["population"]), CONFIG["gwas"]
    population = simulate_population(PopulationConfig.from_config(cfg), CONFIG["demo"]["seed"])
    out = tmp_path_factory.mktemp("demo_gwas")
    kept, _ = filter_snps(population.genotypes, gwas["maf"], gwas["max_missing"])
    write_plink(out / "qc", kept)
    run = gemma.kinship(out / "qc", kept.n_individuals, out / "kinship", gwas["maf"], gwas["max_missing"])
    pcs = kinship_principal_components(np.loadtxt(run.output("cXX.txt")), gwas["lmm"]["n_pcs"])
    gemma.write_covariates(out / "covariates.txt", np.column_stack([np.ones(kept.n_individuals), pcs]))

    def association(trait: str) -> pd.DataFrame:
        (out / trait).mkdir()
        gemma.write_phenotype(out / trait / "y.txt", population.measured_traits[trait].to_numpy(float))
        fit = gemma.lmm(out / "qc", run.output("cXX.txt"), out / trait / "y.txt", out / trait,
                        gwas["lmm"]["test"], gwas["maf"], gwas["max_missing"], out / "covariates.txt")
        return pd.read_csv(fit.assoc, sep="\t")

    traits = list(population.measured_traits.columns[1:])
    with ThreadPoolExecutor(max_workers=2) as pool:  # GEMMA runs on one BLAS thread
        return population, dict(zip(traits, pool.map(association, traits)))


def bonferroni(assoc: pd.DataFrame) -> float:
    return CONFIG["gwas"]["significance"]["bonferroni_alpha"] / len(assoc)


@pytest.mark.slow
def test_null_trait_lambda_gc_within_0p95_to_1p05(demo_gwas):
    _, results = demo_gwas
    assert 0.95 <= lambda_gc(results[NULL_TRAIT]["p_wald"]) <= 1.05


@pytest.mark.slow
def test_null_trait_has_no_bonferroni_hit(demo_gwas):
    _, results = demo_gwas
    assoc = results[NULL_TRAIT]
    assert (assoc["p_wald"] < bonferroni(assoc)).sum() == 0


@pytest.mark.slow
def test_every_planted_qtl_of_20_percent_or_more_found_at_bonferroni_level(demo_gwas):
    population, results = demo_gwas
    window_bp = 1000 * CONFIG["gwas"]["clump"]["window_kb"]
    # the field-measured traits' QTLs; the grain traits' are scanned first (test_grain_qtl_loop.py)
    field = population.qtl["trait"].isin(results)
    big = population.qtl[field & (population.qtl["variance_fraction"] >= 0.2)]
    assert len(big) >= 7 and set(population.qtl["trait"][~field]) == {"grain_l_mm", "grain_w_mm"}
    for qtl in big.itertuples():
        assoc = results[qtl.trait]
        near = assoc[(assoc["chr"] == qtl.chrom) & ((assoc["ps"] - qtl.pos).abs() <= window_bp)]
        assert near["p_wald"].min() < bonferroni(assoc), (qtl.qtl_id, near["p_wald"].min())


@pytest.mark.slow
@pytest.mark.workflow
def test_workflow_reports_the_same_lambda_gc_in_summary_log_and_plot_input(tmp_path):
    """A small population through the gwas rules: per-trait outputs, summary, and one lambda_GC."""
    work = copy_workflow(tmp_path / "wf")
    snakefile = work / "Snakefile"
    if 'include: "rules/gwas.smk"' not in snakefile.read_text():  # until the integrator adds it
        snakefile.write_text(snakefile.read_text() + '\ninclude: "rules/gwas.smk"\n')
    override = write_yaml(work / "test.yaml", {
        "demo": {"population": {"n_snps": 3000}},
        "gwas": {"phenotypes": {"measured": False}, "traits": ["panicle_length_cm", NULL_TRAIT]},
    })
    done = snakemake(work, "--cores", "2", "--configfile", "config/config.yaml", str(override),
                     "--", "results/tables/gwas_summary.tsv", "results/gwas/panicle_length_cm/qq.png")
    assert done.returncode == 0, done.stderr[-3000:]
    summary = pd.read_csv(work / "results/tables/gwas_summary.tsv", sep="\t")
    assert summary["trait"].tolist() == ["panicle_length_cm", NULL_TRAIT]
    for row in summary.itertuples():
        fit = yaml.safe_load((work / f"results/gwas/{row.trait}/lmm.json").read_text())
        log = (work / f"logs/gwas/results_{row.trait}.log").read_text()
        assert fit["lambda_gc"] == row.lambda_gc  # what the QQ plot prints
        assert f"lambda_GC = {row.lambda_gc:.3f}" in log
        assert (work / f"results/gwas/{row.trait}/manhattan.png").stat().st_size > 10_000
    panicle = summary.set_index("trait").loc["panicle_length_cm"]
    assert panicle["loci"] >= 1 and "qpanicle_length_cm_1" in panicle["known_genes"]
    leads = pd.read_csv(work / "results/gwas/panicle_length_cm/leads.tsv", sep="\t")
    candidates = pd.read_csv(work / "results/gwas/panicle_length_cm/candidates.tsv", sep="\t")
    assert set(candidates["locus"]) <= set(leads["locus"])
    assert (candidates["distance_to_lead_bp"] <= 1000 * CONFIG["gwas"]["clump"]["window_kb"]).all()
