"""The grain closed loop: genotype -> grain size -> scan -> grain stage -> landrace means -> GEMMA.

A small panel (24 landraces, 3,000 SNPs) carries one strong grain-length and one grain-width QTL;
each landrace's two grains are drawn from its genetic size, scanned alone (layout single) and
measured by the grain stage as shipped; their means per landrace go to GEMMA. Grain thickness has
no QTL: the null trait of the loop.
"""

from __future__ import annotations

import copy
from dataclasses import replace

import numpy as np
import pandas as pd
import pytest

from cereal3d.grains.landraces import LandraceMeanRules, landrace_means
from cereal3d.grains.measure import measure_scan
from cereal3d.grains.params import GrainParams
from cereal3d.grains.stage import SINGLE, StageLayout
from cereal3d.gwas import gemma
from cereal3d.gwas.plink import write_plink
from cereal3d.simulate.grain_batch import GrainDemoConfig, scan_rng
from cereal3d.simulate.grain_scans import simulate_grain_scan
from cereal3d.simulate.population import PopulationConfig, simulate_population
from fixtures.defaults import default_config

CONFIG = default_config()
N_LANDRACES, N_SNPS, GRAINS_PER_LANDRACE, SEED = 24, 3000, 2, 5
#: the planted QTLs' share of their trait's variance (the loop's signal), and the test's threshold
QTL_FRACTION = 0.8
P_THRESHOLD = 0.05 / N_SNPS  # Bonferroni


def _population_config() -> PopulationConfig:
    cfg = copy.deepcopy(CONFIG["demo"]["population"])
    cfg.update(n_landraces=N_LANDRACES, n_snps=N_SNPS, polygenic_variance_fraction=0.1,
               qtl_min_distance_mb=20, n_known_genes_elsewhere=0)
    for name, model in cfg["traits"].items():
        model["qtl_variance_fractions"] = [QTL_FRACTION] if name.startswith("grain_") else []
    return PopulationConfig.from_config(cfg)


@pytest.fixture(scope="module")
def loop(tmp_path_factory):
    """Population, grain table, landrace means and GEMMA's association per grain trait."""
    population_cfg = _population_config()
    population = simulate_population(population_cfg, SEED)
    demo = GrainDemoConfig.from_config(CONFIG["demo"]["grains"], StageLayout.from_config(CONFIG["grains"]["layout"]))
    params = GrainParams.from_config(CONFIG["grains"]["measure"])
    traits = CONFIG["demo"]["population"]["traits"]
    truth = population.true_traits.set_index("landrace")
    rows = []
    for landrace in truth.index:
        panel = demo.panel_spec(landrace, truth.loc[landrace], traits)
        spec = replace(panel, grid=SINGLE, variety=replace(panel.variety, unfilled_fraction=0.0))
        for k in range(GRAINS_PER_LANDRACE):
            scan = f"{landrace}_{k}"
            simulated = simulate_grain_scan(spec, scan_rng(SEED, scan))
            measured = measure_scan(simulated.points_mm.astype(float), spec.layout.positions(SINGLE),
                                    params, scan, spec.fixture.nominal_depth_mm)
            rows.append(measured.traits.assign(landrace=landrace, filled="filled"))
    grains = pd.concat(rows, ignore_index=True)
    rules = LandraceMeanRules(("l_mm", "w_mm", "h_mm"), GRAINS_PER_LANDRACE, "filled")
    means = landrace_means(grains, rules, "the loop's grains")
    out = tmp_path_factory.mktemp("grain_loop")
    write_plink(out / "g", population.genotypes)
    run = gemma.kinship(out / "g", N_LANDRACES, out / "kinship", CONFIG["gwas"]["maf"], CONFIG["gwas"]["max_missing"])
    results = {}
    for trait in rules.gwas_traits:
        (out / trait).mkdir()
        values = means.set_index("landrace")[trait].reindex(population.genotypes.fam["iid"])
        gemma.write_phenotype(out / trait / "y.txt", values.to_numpy(float))
        fit = gemma.lmm(out / "g", run.output("cXX.txt"), out / trait / "y.txt", out / trait,
                        CONFIG["gwas"]["lmm"]["test"], CONFIG["gwas"]["maf"], CONFIG["gwas"]["max_missing"])
        results[trait] = pd.read_csv(fit.assoc, sep="\t")
    return population, grains, means, results


@pytest.mark.parametrize("trait", ["grain_l_mm", "grain_w_mm"])
def test_planted_grain_qtl_is_the_lead_snp_within_the_window_below_bonferroni(loop, trait):
    population, _, _, results = loop
    (qtl,) = population.qtl[population.qtl["trait"] == trait].itertuples()
    assoc = results[trait]
    lead = assoc.loc[assoc["p_wald"].idxmin()]
    window_bp = 1000 * CONFIG["gwas"]["clump"]["window_kb"]
    assert lead["chr"] == qtl.chrom and abs(lead["ps"] - qtl.pos) <= window_bp, (lead["rs"], qtl.snp)
    assert lead["p_wald"] < P_THRESHOLD, lead["p_wald"]


def test_grain_thickness_without_qtl_has_no_hit(loop):
    _, _, _, results = loop
    assert results["grain_h_mm"]["p_wald"].min() > P_THRESHOLD


def test_landrace_means_follow_the_genetic_grain_length(loop):
    population, grains, means, _ = loop
    assert (grains["flags"] == "").all() and (means["n_grains"] == GRAINS_PER_LANDRACE).all()
    truth = population.true_traits.set_index("landrace")["grain_l_mm"]
    r = np.corrcoef(means.set_index("landrace")["grain_l_mm"].reindex(truth.index), truth)[0, 1]
    assert r > 0.9, r
