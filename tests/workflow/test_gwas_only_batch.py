"""A GWAS-only batch: no sample sheet, no captures; a lab's own PLINK set and phenotype table in a
project folder that `snakemake --directory` points at (relative paths resolve against it).

The PLINK set is a small panel (80 landraces x 1,500 SNPs) from the demo's population simulator.
The batch's report holds each trait's Manhattan and QQ plot.
"""

from __future__ import annotations

import copy

import pandas as pd
import pytest

from cereal3d.gwas.plink import write_plink
from cereal3d.io import write_tsv
from cereal3d.simulate.genome import write_gff3
from cereal3d.simulate.population import PopulationConfig, simulate_population
from helpers_browser import check_report
from helpers_workflow import (
    build_report, copy_workflow, dry_run, run_figures, snakemake, write_yaml,
)
from fixtures.defaults import default_config

pytestmark = [pytest.mark.workflow, pytest.mark.slow]

TRAITS = ["stem_length_cm", "null_trait"]


@pytest.fixture(scope="module")
def gwas_batch(tmp_path_factory):
    workflow = copy_workflow(tmp_path_factory.mktemp("cereal3d"))
    project = tmp_path_factory.mktemp("gwas_project")
    cfg = copy.deepcopy(default_config()["demo"]["population"])
    cfg.update(n_landraces=80, n_snps=1500, polygenic_n_snps=50)
    population = simulate_population(PopulationConfig.from_config(cfg), seed=1)
    write_plink(project / "genotypes" / "panel", population.genotypes)
    write_gff3(project / "genotypes" / "genes.gff3", population.genes)
    write_tsv(project / "field_traits.tsv", population.measured_traits[["landrace", *TRAITS]])
    config = write_yaml(project / "gwas_batch.yaml", {
        "samples": None, "grain_scans": None, "demo": {"enabled": False},
        "gwas": {"genotypes": "genotypes/panel", "annotation": "genotypes/genes.gff3",
                 "known_genes": None, "traits": TRAITS,
                 "phenotypes": {"measured": False, "external": "field_traits.tsv"}},
    })
    args = ("--directory", str(project), "--configfile", str(config))
    plan = dry_run(workflow, *args)
    result = snakemake(workflow, *args, "--cores", "2", timeout_s=600)
    return project, plan, result, population, (workflow, args)


def test_without_a_sample_sheet_only_the_gwas_rules_are_planned(gwas_batch):
    _, plan, _, _, _ = gwas_batch
    assert plan.rules() - {"all"} and all(rule.startswith("gwas_") for rule in plan.rules() - {"all"})
    # the per-trait GEMMA jobs are planned once the phenotype checkpoint has screened the traits
    assert plan.counts()["gwas_phenotypes"] == 1


def test_the_gwas_runs_on_the_external_phenotypes_from_the_project_folder(gwas_batch):
    project, _, result, population, _ = gwas_batch
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    phenotypes = pd.read_csv(project / "results" / "tables" / "phenotypes.tsv", sep="\t")
    assert len(phenotypes) == population.genotypes.n_individuals
    summary = pd.read_csv(project / "results" / "tables" / "gwas_summary.tsv", sep="\t")
    assert sorted(summary["trait"]) == sorted(TRAITS)
    assoc = pd.read_csv(project / "results" / "gwas" / "stem_length_cm" / "assoc.tsv", sep="\t")
    assert 1000 <= len(assoc) <= population.genotypes.n_snps  # after MAF / missingness QC
    assert not (project / "results" / "ingest").exists()


def test_the_report_holds_each_traits_manhattan_and_qq_plot(gwas_batch, chromium):
    project, _, result, _, (workflow, args) = gwas_batch
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    figures = run_figures(project)
    plots = {f"results/gwas/{trait}/{plot}.png" for trait in TRAITS for plot in ("manhattan", "qq")}
    assert plots <= set(figures)
    check_report(chromium, build_report(workflow, *args, project=project), figures)
