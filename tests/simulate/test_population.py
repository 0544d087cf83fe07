"""The synthetic landrace panel: PLINK files, MAF filter, planted QTLs, null trait, determinism."""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest
import statsmodels.api as sm

from cereal3d.gwas.plink import encode_bed, minor_allele_frequency, read_plink, write_plink
from cereal3d.simulate.genome import IRGSP1_CHROMOSOME_LENGTHS_BP
from cereal3d.simulate.population import (
    GWAS_TRAITS, NULL_TRAIT, PopulationConfig, is_grain_trait, simulate_population,
)
from fixtures.defaults import default_config

ROOT = Path(__file__).resolve().parents[2]
N_SNPS = 6000
SEED = 20261214


def population_config(**overrides) -> PopulationConfig:
    cfg = copy.deepcopy(default_config()["demo"]["population"])
    cfg.update(n_snps=N_SNPS, **overrides)
    return PopulationConfig.from_config(cfg)


@pytest.fixture(scope="module")
def population():
    return simulate_population(population_config(), SEED)


def regression_p(dosage: np.ndarray, y: np.ndarray, covariates: np.ndarray | None = None) -> float:
    """p-value of the dosage in an ordinary regression of y (with optional covariates)."""
    called = (dosage >= 0) & np.isfinite(y)
    columns = [np.ones(called.sum()), dosage[called]]
    if covariates is not None:
        columns += list(covariates[called].T)
    return float(sm.OLS(y[called], np.column_stack(columns)).fit().pvalues[1])


def ancestry(population) -> np.ndarray:
    """Ancestry proportions (all but one subpopulation) as regression covariates for structure."""
    columns = [c for c in population.subpopulation.columns if c.startswith("ancestry_")]
    return population.subpopulation[columns[:-1]].to_numpy(float)


def test_bed_bytes_follow_plink_snp_major_layout():
    # 5 individuals: A1/A1, het, A2/A2, missing, A1/A1 -> codes 00 10 11 01 | 00 (low bits first)
    data = encode_bed(np.array([[2, 1, 0, -1, 2]], dtype=np.int8))
    assert data == bytes([0x6C, 0x1B, 0x01, 0b01111000, 0b00000000])


def test_plink_round_trip_preserves_genotypes(population, tmp_path):
    write_plink(tmp_path / "g", population.genotypes)
    back = read_plink(tmp_path / "g")
    assert np.array_equal(back.dosages, population.genotypes.dosages)
    assert back.bim["snp"].tolist() == population.genotypes.bim["snp"].tolist()
    assert back.bim["pos"].tolist() == population.genotypes.bim["pos"].tolist()
    assert back.fam["iid"].tolist() == population.genotypes.fam["iid"].tolist()
    assert (tmp_path / "g.bed").read_bytes()[:3] == bytes([0x6C, 0x1B, 0x01])


def test_panel_has_231_landraces_fid_equal_iid_and_configured_snp_count(population):
    fam = population.genotypes.fam
    assert fam["iid"].tolist() == [f"L{i:03d}" for i in range(1, 232)]
    assert (fam["fid"] == fam["iid"]).all()
    assert population.genotypes.n_snps == N_SNPS


def test_snps_lie_on_the_12_irgsp_chromosomes_in_order(population):
    bim = population.genotypes.bim
    lengths = bim["chrom"].astype(int).map(IRGSP1_CHROMOSOME_LENGTHS_BP)
    assert set(bim["chrom"].astype(int)) == set(range(1, 13))
    assert ((bim["pos"] >= 1) & (bim["pos"] <= lengths)).all()
    for _, chrom in bim.groupby("chrom"):
        assert chrom["pos"].is_monotonic_increasing


def test_maf_filter_holds(population):
    assert minor_allele_frequency(population.genotypes.dosages).min() > 0.05


def test_ld_is_higher_between_neighbours_than_between_distant_snps(population):
    d = population.genotypes.dosages.astype(float)
    d[d < 0] = np.nan
    d = np.nan_to_num(d - np.nanmean(d, axis=1, keepdims=True))
    bim = population.genotypes.bim
    same_chrom = (bim["chrom"].to_numpy()[1:] == bim["chrom"].to_numpy()[:-1])
    close = np.flatnonzero(same_chrom & (np.diff(bim["pos"].to_numpy()) < 50_000))
    r2_near = [np.corrcoef(d[i], d[i + 1])[0, 1] ** 2 for i in close]
    r2_far = [np.corrcoef(d[i], d[(i + len(d) // 2) % len(d)])[0, 1] ** 2 for i in close]
    assert len(close) > 100
    assert np.mean(r2_near) > 0.15 and np.mean(r2_near) > 3 * np.mean(r2_far)


def test_subpopulations_are_genetically_structured(population):
    # genotype PC1 separates at least two subpopulations by more than their spread
    d = population.genotypes.dosages.astype(float)
    d[d < 0] = np.nan
    z = np.nan_to_num(d - np.nanmean(d, axis=1, keepdims=True))
    pc1 = np.linalg.svd(z.T, full_matrices=False)[0][:, 0]
    labels = population.subpopulation["subpopulation"].to_numpy()
    means = {s: pc1[labels == s].mean() for s in set(labels) if s != "admixed"}
    sd = max(pc1[labels == s].std() for s in means)
    assert max(means.values()) - min(means.values()) > 4 * sd
    assert 0 < (labels == "admixed").sum() < len(labels) / 4


def test_planted_qtl_association_is_significant_by_simple_regression(population):
    # grain traits are scanned, not field-measured: their true values
    grain = [t for t in population.true_traits.columns if is_grain_trait(t)]
    values = population.measured_traits.merge(population.true_traits[["landrace", *grain]], on="landrace")
    for qtl in population.qtl[population.qtl["variance_fraction"] >= 0.2].itertuples():
        index = population.genotypes.bim.index[population.genotypes.bim["snp"] == qtl.snp][0]
        p = regression_p(population.genotypes.dosages[index], values[qtl.trait].to_numpy(float))
        assert p < 1e-8, (qtl.qtl_id, p)


def test_null_trait_has_no_association_at_any_planted_qtl(population):
    # null_trait has a stratified polygenic background, so the regression adjusts for ancestry
    y = population.measured_traits[NULL_TRAIT].to_numpy(float)
    assert population.qtl["trait"].ne(NULL_TRAIT).all()
    snps = population.genotypes.bim["snp"].tolist()
    p = [regression_p(population.genotypes.dosages[snps.index(s)], y, ancestry(population))
         for s in population.qtl["snp"]]
    assert min(p) > 0.05 / len(p)


def test_trait_values_follow_the_paper_ranges(population):
    true = population.true_traits
    flag, panicle = true["flag_leaf_length_cm"], true["panicle_length_cm"]
    assert 10 <= flag.min() and flag.max() <= 47 and abs(flag.mean() - 29) < 1 and abs(flag.std() - 6.8) < 0.7
    assert 11 <= panicle.min() and panicle.max() <= 30 and abs(panicle.mean() - 20) < 0.5
    plant_height = true["stem_length_cm"] + true["panicle_length_cm"]
    assert 75 <= plant_height.min() and plant_height.max() <= 180
    assert (true["first_internode_length_cm"] < true["stem_length_cm"]).all()
    for angle in ("flag_leaf_angle_deg", "second_leaf_angle_deg", "third_leaf_angle_deg"):
        assert true[angle].between(0, 90).all()
    means = [true[a].mean() for a in ("flag_leaf_angle_deg", "second_leaf_angle_deg", "third_leaf_angle_deg")]
    assert means == sorted(means)  # lower leaves stand out wider


def test_measured_table_is_truth_plus_noise_with_some_missing(population):
    true, measured = population.true_traits, population.measured_traits
    assert list(measured.columns) == ["landrace", *GWAS_TRAITS, NULL_TRAIT]
    diff = (measured["stem_length_cm"] - true["stem_length_cm"]).dropna()
    assert 0.5 < diff.std() < 1.5  # measurement_sd 1.0 cm
    assert 0 < measured[list(GWAS_TRAITS)].isna().to_numpy().sum() < 0.06 * measured[list(GWAS_TRAITS)].size


def test_every_qtl_lies_inside_a_known_gene(population):
    genes = population.genes.set_index("gene_id")
    for qtl in population.qtl.itertuples():
        gene = genes.loc[qtl.gene_id]
        assert gene["chrom"] == qtl.chrom and gene["start"] <= qtl.pos <= gene["end"]
    assert set(population.qtl["gene_id"]) <= set(population.known_genes["gene_id"])
    genes_sorted = population.genes.sort_values(["chrom", "start"])
    for _, chrom in genes_sorted.groupby("chrom"):
        assert (chrom["start"].to_numpy()[1:] > chrom["end"].to_numpy()[:-1]).all()  # no overlaps


def test_generation_is_deterministic_for_a_fixed_seed(population):
    again = simulate_population(population_config(), SEED)
    assert encode_bed(again.genotypes.dosages) == encode_bed(population.genotypes.dosages)
    assert again.measured_traits.equals(population.measured_traits)
    assert again.qtl.equals(population.qtl)
    other = simulate_population(population_config(), SEED + 1)
    assert not np.array_equal(other.genotypes.dosages, population.genotypes.dosages)
