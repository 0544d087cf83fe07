"""A synthetic rice landrace panel: genotypes with structure and LD, traits with planted QTLs.

Why this shape: rice landraces are inbred (nearly homozygous), fall into a few strongly
differentiated subpopulations (indica, aus, temperate and tropical japonica) with some admixed
lines, and show LD over ~100-500 kb. The simulator reproduces that with a haplotype mosaic:
every chromosome is cut into LD blocks (exponential lengths); in each block every subpopulation has
a few founder haplotypes whose alleles follow Balding-Nichols frequencies around an ancestral one
(F_ST = `fst`); a landrace copies one founder per block (two for the occasional heterozygous block),
from its own subpopulation or, if admixed, from one of its two parents' subpopulations. SNPs are
then filtered at MAF > `maf_min` and thinned to exactly `n_snps`.

Each trait is mean + SD x a standardised sum of planted QTLs (each with its fraction of variance),
a polygenic background of many small effects and environmental noise; the field-measured table adds
measurement noise. `null_trait` has the background and noise but no QTL.

Grain traits (`grain_<column>`, e.g. `grain_l_mm`: a landrace's mean filled-grain length) are
simulated the same way but are not field-measured: the demo scans the landrace's grains instead
(cereal3d/simulate/grain_panel.py), each grain drawn around the landrace's value with the trait's
`measurement_sd` as the spread between grains. They come from a random stream of their own, after
everything else, so that adding or changing them leaves the field traits, their QTLs and the genes
as they were.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from cereal3d.gwas.plink import FAM_COLUMNS, MISSING, Genotypes, minor_allele_frequency
from cereal3d.tiller.landmarks import TRAITS
from cereal3d.simulate.genome import IRGSP1_CHROMOSOME_LENGTHS_BP, add_anchored_genes, synthetic_genes

#: The seven GWAS traits (tiller length is derived, stem + panicle, and not simulated on its own).
GWAS_TRAITS: tuple[str, ...] = tuple(t for t in TRAITS if t != "tiller_length_cm")
NULL_TRAIT = "null_trait"
#: Prefix of the grain traits: `grain_` + a column of the grain traits table (`grain_l_mm`).
GRAIN_TRAIT_PREFIX = "grain_"
QTL_GENE_DESCRIPTION = "synthetic gene under a planted QTL"
#: Key of the grain traits' own random stream (beside the demo seed).
GRAIN_STREAM = 1


def is_grain_trait(name: str) -> bool:
    return name.startswith(GRAIN_TRAIT_PREFIX)


@dataclass(frozen=True)
class TraitModel:
    """How one trait is distributed and which QTLs it carries (fractions of its variance)."""

    name: str
    mean: float
    sd: float
    min: float
    max: float
    measurement_sd: float
    qtl_variance_fractions: tuple[float, ...]


@dataclass(frozen=True)
class PopulationConfig:
    """The `demo.population` section of the config, checked once."""

    n_landraces: int
    n_snps: int
    subpopulation_fractions: dict[str, float]
    admixed_fraction: float
    fst: float
    ld_block_kb: float
    founders_per_block: int
    patterns_per_block: int
    ld_shared_fraction: float
    clusters_per_subpopulation: int
    cluster_concentration: float
    heterozygous_block_rate: float
    genotype_error_rate: float
    missing_rate: float
    maf_min: float
    qtl_min_maf: float
    qtl_max_structure_r2: float
    qtl_min_distance_mb: float
    polygenic_n_snps: int
    polygenic_variance_fraction: float
    phenotype_missing_fraction: float
    intergenic_gap_kb: float
    gene_length_kb: tuple[float, float]
    n_known_genes_elsewhere: int
    traits: tuple[TraitModel, ...]

    @classmethod
    def from_config(cls, cfg: dict[str, Any]) -> "PopulationConfig":
        traits = tuple(
            TraitModel(name=name, mean=t["mean"], sd=t["sd"], min=t["min"], max=t["max"],
                       measurement_sd=t["measurement_sd"],
                       qtl_variance_fractions=tuple(t["qtl_variance_fractions"]))
            for name, t in cfg["traits"].items()
        )
        fields = {k: v for k, v in cfg.items() if k not in ("traits", "gene_length_kb")}
        config = cls(traits=traits, gene_length_kb=tuple(cfg["gene_length_kb"]), **fields)
        config.check()
        return config

    @property
    def field_traits(self) -> tuple[TraitModel, ...]:
        return tuple(t for t in self.traits if not is_grain_trait(t.name))

    @property
    def grain_traits(self) -> tuple[TraitModel, ...]:
        return tuple(t for t in self.traits if is_grain_trait(t.name))

    def check(self) -> None:
        names = [t.name for t in self.traits]
        missing = [t for t in (*GWAS_TRAITS, NULL_TRAIT) if t not in names]
        if missing:
            raise ValueError(f"demo.population.traits lacks {', '.join(missing)}")
        if self.traits[names.index(NULL_TRAIT)].qtl_variance_fractions:
            raise ValueError("demo.population.traits.null_trait must have no QTL")
        for t in self.traits:
            noise = 1 - sum(t.qtl_variance_fractions) - self.polygenic_variance_fraction
            if noise <= 0:
                raise ValueError(
                    f"demo.population.traits.{t.name}: QTL fractions plus the polygenic fraction "
                    f"reach {1 - noise:.2f}; they must sum to less than 1 to leave room for noise"
                )


@dataclass(frozen=True)
class Population:
    """Everything `simulate_population` produces; files are written by the rule's script."""

    genotypes: Genotypes
    subpopulation: pd.DataFrame  # landrace, subpopulation (or "admixed"), ancestry proportions
    true_traits: pd.DataFrame  # landrace + every simulated trait, true values
    measured_traits: pd.DataFrame  # landrace + every field trait, field-measured (noise, missing)
    qtl: pd.DataFrame  # one row per planted QTL
    genes: pd.DataFrame  # gene_id, chrom, start, end, strand, name
    known_genes: pd.DataFrame  # gene_id, symbol, trait, description


def landrace_ids(n: int) -> list[str]:
    return [f"L{i:03d}" for i in range(1, n + 1)]


def simulate_population(cfg: PopulationConfig, seed: int) -> Population:
    """Simulate the panel deterministically from `seed`."""
    rng = np.random.default_rng(seed)
    ancestry, labels = _ancestry(rng, cfg)
    dosages, bim = _genotypes(rng, cfg, ancestry)
    ids = landrace_ids(cfg.n_landraces)
    fam = pd.DataFrame({"fid": ids, "iid": ids, "father": "0", "mother": "0", "sex": "0",
                        "phenotype": "-9"})[FAM_COLUMNS]
    genotypes = Genotypes(dosages=dosages, bim=bim, fam=fam)
    qtl = _place_qtls(rng, cfg, genotypes, ancestry)
    field = qtl["trait"].isin([t.name for t in cfg.field_traits])
    true_traits, field_qtl = _traits(rng, cfg.field_traits, cfg, genotypes, qtl[field])
    measured = _measure(rng, cfg, true_traits)
    genes = synthetic_genes(rng, cfg.intergenic_gap_kb, cfg.gene_length_kb, _anchors(field_qtl))
    field_qtl = _with_gene_ids(field_qtl, genes)
    known = _known_genes(rng, cfg, genes, field_qtl)
    grain_rng = np.random.default_rng([seed, GRAIN_STREAM])
    grain_traits, grain_qtl = _traits(grain_rng, cfg.grain_traits, cfg, genotypes, qtl[~field])
    genes = add_anchored_genes(grain_rng, genes, cfg.gene_length_kb, _anchors(grain_qtl))
    grain_qtl = _with_gene_ids(grain_qtl, genes)
    known = _with_qtl_genes(known, genes, grain_qtl)
    true_traits = true_traits.merge(grain_traits, on="landrace")
    qtl = pd.concat([field_qtl, grain_qtl], ignore_index=True)
    subpop = pd.DataFrame({"landrace": ids, "subpopulation": labels})
    for k, name in enumerate(cfg.subpopulation_fractions):
        subpop[f"ancestry_{name}"] = ancestry[:, k].round(3)
    return Population(genotypes, subpop, true_traits, measured, qtl, genes, known)


def _ancestry(rng: np.random.Generator, cfg: PopulationConfig) -> tuple[np.ndarray, list[str]]:
    """Ancestry proportions (n x K): pure lines by the configured fractions, admixed lines of two."""
    names = list(cfg.subpopulation_fractions)
    fractions = np.array(list(cfg.subpopulation_fractions.values()), float)
    n, k = cfg.n_landraces, len(names)
    n_admixed = int(round(cfg.admixed_fraction * n))
    counts = np.floor(fractions / fractions.sum() * (n - n_admixed)).astype(int)
    counts[: (n - n_admixed) - counts.sum()] += 1
    ancestry = np.zeros((n, k))
    labels = [name for name, c in zip(names, counts) for _ in range(c)]
    ancestry[np.arange(n - n_admixed), np.repeat(np.arange(k), counts)] = 1.0
    for i in range(n - n_admixed, n):
        a, b = rng.choice(k, 2, replace=False)
        q = rng.uniform(0.25, 0.75)
        ancestry[i, a], ancestry[i, b] = q, 1 - q
        labels.append("admixed")
    order = rng.permutation(n)  # so that L001.. are not sorted by subpopulation
    return ancestry[order], [labels[i] for i in order]


def _genotypes(
    rng: np.random.Generator, cfg: PopulationConfig, ancestry: np.ndarray
) -> tuple[np.ndarray, pd.DataFrame]:
    """Simulate, filter at MAF > maf_min and thin to exactly n_snps (dosages m x n, .bim)."""
    total_bp = sum(IRGSP1_CHROMOSOME_LENGTHS_BP.values())
    n_draw = int(cfg.n_snps * 1.6)
    # every landrace's cluster within each subpopulation it descends from
    clusters = rng.integers(0, cfg.clusters_per_subpopulation, ancestry.shape)
    while True:
        parts = [
            _chromosome(rng, cfg, ancestry, clusters, chrom, int(round(n_draw * length / total_bp)))
            for chrom, length in IRGSP1_CHROMOSOME_LENGTHS_BP.items()
        ]
        dosages = np.concatenate([d for d, _ in parts])
        bim = pd.concat([b for _, b in parts], ignore_index=True)
        passing = np.flatnonzero(minor_allele_frequency(dosages) > cfg.maf_min)
        if len(passing) >= cfg.n_snps:
            break
        n_draw *= 2
    keep = np.sort(rng.choice(passing, cfg.n_snps, replace=False))
    return dosages[keep], bim.iloc[keep].reset_index(drop=True)


def _chromosome(
    rng: np.random.Generator, cfg: PopulationConfig, ancestry: np.ndarray, clusters: np.ndarray,
    chrom: int, m: int,
) -> tuple[np.ndarray, pd.DataFrame]:
    length = IRGSP1_CHROMOSOME_LENGTHS_BP[chrom]
    pos = np.unique(rng.integers(1, length + 1, int(m * 1.01) + 5))[:m]
    m = len(pos)
    n, k = ancestry.shape
    h = cfg.founders_per_block
    n_edges = int(length / (1000 * cfg.ld_block_kb) * 3) + 10
    edges = np.cumsum(rng.exponential(1000 * cfg.ld_block_kb, n_edges))  # LD block ends
    block = np.searchsorted(edges, pos)
    n_blocks = int(block.max()) + 1
    # Balding-Nichols subpopulation frequencies around an ancestral one
    p_anc = rng.beta(0.7, 0.7, m).clip(0.01, 0.99)
    shape = (1 - cfg.fst) / cfg.fst
    p_sub = rng.beta(p_anc * shape, (1 - p_anc) * shape, (k, m))
    founders = (rng.random((k, h, m)) < p_sub[:, None, :]).astype(np.int8)  # A1 alleles
    # haplotype patterns: a share of each block's SNPs carry one of a few allele patterns over
    # the founders (the same in every subpopulation: old variants on the shared haplotypes), which
    # is what gives neighbouring SNPs their high r2
    n_patterns = cfg.patterns_per_block
    draws = rng.random((n_blocks, n_patterns, h))
    patterns = (draws < rng.beta(1, 1, (n_blocks, n_patterns, 1))).astype(np.int8)
    shared = np.flatnonzero(rng.random(m) < cfg.ld_shared_fraction)
    chosen = patterns[block[shared], rng.integers(0, n_patterns, len(shared))]  # shared x h
    founders[:, :, shared] = chosen.T[None, :, :]
    # founder frequencies per subpopulation and block, and per cluster (local groups of landraces
    # within a subpopulation, which share founders more often: the hierarchical relatedness that
    # gives a kinship matrix its information within subpopulations)
    c = cfg.clusters_per_subpopulation
    base = rng.dirichlet(np.ones(h), (k, n_blocks))  # k x blocks x h
    weights = np.stack([
        # (+1e-3 keeps every Dirichlet parameter positive)
        [[rng.dirichlet(cfg.cluster_concentration * h * base[s, b] + 1e-3) for b in range(n_blocks)]
         for _ in range(c)] for s in range(k)
    ])  # k x clusters x blocks x h
    # each landrace: per block a source subpopulation (its own, or one of its two if admixed) and a
    # founder drawn from its cluster's frequencies in that subpopulation
    source = np.array([rng.choice(k, n_blocks, p=q) for q in ancestry])  # n x blocks
    cluster = clusters[np.arange(n)[:, None], source]  # n x blocks
    cumulative = weights.cumsum(axis=3)[source, cluster, np.arange(n_blocks)]  # n x blocks x h

    def draw_founder() -> np.ndarray:
        return (rng.random((n, n_blocks, 1)) > cumulative).sum(axis=2).clip(max=h - 1)

    first, second = draw_founder(), draw_founder()
    het = rng.random((n, n_blocks)) < cfg.heterozygous_block_rate
    second = np.where(het, second, first)
    snp = np.arange(m)
    src = source[:, block]
    dosage = founders[src, first[:, block], snp] + founders[src, second[:, block], snp]
    error = rng.random(dosage.shape) < cfg.genotype_error_rate
    dosage = np.where(error, rng.integers(0, 3, dosage.shape), dosage)
    dosage = np.where(rng.random(dosage.shape) < cfg.missing_rate, MISSING, dosage)
    alleles = rng.choice(np.array(["AG", "CT", "AC", "GT", "AT", "CG"]), m)
    bim = pd.DataFrame({
        "chrom": str(chrom), "snp": [f"S{chrom}_{p}" for p in pos], "cm": 0, "pos": pos,
        "a1": [a[0] for a in alleles], "a2": [a[1] for a in alleles],
    })
    return dosage.T.astype(np.int8), bim


def _standardised(dosage: np.ndarray) -> np.ndarray:
    """Dosage rows centred and scaled, missing set to the mean (0 after centring)."""
    x = dosage.astype(float)
    x[dosage == MISSING] = np.nan
    mean, sd = np.nanmean(x, axis=-1, keepdims=True), np.nanstd(x, axis=-1, keepdims=True)
    return np.nan_to_num((x - mean) / sd)


def _residual(values: np.ndarray, covariates: np.ndarray) -> np.ndarray:
    """`values` minus their least-squares fit on the rows of `covariates` (and an intercept)."""
    design = np.column_stack([np.ones(len(values)), covariates.T])
    coef, *_ = np.linalg.lstsq(design, values, rcond=None)
    return values - design @ coef


def _structure_r2(dosages: np.ndarray, ancestry: np.ndarray) -> np.ndarray:
    """Per SNP, the share of its dosage variance that the landraces' ancestry proportions explain."""
    z = _standardised(dosages)
    design = np.column_stack([np.ones(len(ancestry)), ancestry[:, :-1]])
    coef, *_ = np.linalg.lstsq(design, z.T, rcond=None)
    fitted = design @ coef
    return fitted.var(axis=0) / z.var(axis=1).clip(min=1e-12)


def _place_qtls(
    rng: np.random.Generator, cfg: PopulationConfig, genotypes: Genotypes, ancestry: np.ndarray
) -> pd.DataFrame:
    """One SNP per planted QTL: MAF >= qtl_min_maf, at most qtl_max_structure_r2 of its variance
    explained by subpopulation, every pair >= qtl_min_distance_mb apart.

    A QTL allele confined to one subpopulation is absorbed by the kinship (real panels miss such
    loci too); the demo plants segregating ones so that its closed loop can check they come back.
    """
    planted = [(t.name, i + 1, f) for t in (*cfg.field_traits, *cfg.grain_traits)
               for i, f in enumerate(t.qtl_variance_fractions)]
    maf = minor_allele_frequency(genotypes.dosages)
    bim = genotypes.bim
    eligible = np.flatnonzero(maf >= cfg.qtl_min_maf)
    eligible = eligible[_structure_r2(genotypes.dosages[eligible], ancestry) <= cfg.qtl_max_structure_r2]
    chosen: list[int] = []
    for index in rng.permutation(eligible):
        if len(chosen) == len(planted):
            break
        same = bim["chrom"].to_numpy()[chosen] == bim.at[index, "chrom"]
        far = np.abs(bim["pos"].to_numpy()[chosen] - bim.at[index, "pos"]) >= 1e6 * cfg.qtl_min_distance_mb
        if np.all(~same | far):
            chosen.append(int(index))
    if len(chosen) < len(planted):
        raise ValueError(
            f"demo.population: only {len(chosen)} of {len(planted)} QTLs fit with MAF >= "
            f"{cfg.qtl_min_maf}, structure r2 <= {cfg.qtl_max_structure_r2} and "
            f"{cfg.qtl_min_distance_mb} Mb apart; relax those or plant fewer QTLs"
        )
    return pd.DataFrame({
        "trait": [p[0] for p in planted],
        "qtl_id": [f"q{p[0]}_{p[1]}" for p in planted],
        "chrom": bim["chrom"].to_numpy()[chosen].astype(int),
        "pos": bim["pos"].to_numpy()[chosen],
        "snp": bim["snp"].to_numpy()[chosen],
        "snp_index": chosen,
        "variance_fraction": [p[2] for p in planted],
        "maf": maf[chosen].round(4),
    })


def _traits(
    rng: np.random.Generator, traits: tuple[TraitModel, ...], cfg: PopulationConfig,
    genotypes: Genotypes, qtl: pd.DataFrame,
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """True values of `traits`, and their QTLs' table with each QTL's effect and realised
    variance share."""
    table = pd.DataFrame({"landrace": genotypes.fam["iid"].to_numpy()})
    qtl = qtl.assign(effect_sign=0, effect_per_allele=0.0, variance_explained=0.0)
    n = genotypes.n_individuals
    for t in traits:
        rows = qtl.index[qtl["trait"] == t.name]
        signs = rng.choice([-1, 1], len(rows))
        z = _standardised(genotypes.dosages[qtl.loc[rows, "snp_index"].to_numpy()]).reshape(len(rows), n)
        background = rng.choice(genotypes.n_snps, cfg.polygenic_n_snps, replace=False)
        polygenic = rng.normal(size=cfg.polygenic_n_snps) @ _standardised(genotypes.dosages[background])
        noise_fraction = 1 - sum(t.qtl_variance_fractions) - cfg.polygenic_variance_fraction
        # background and noise made orthogonal to the QTL genotypes, so that each QTL's share of
        # the variance is close to the planted one even where it is stratified
        polygenic, noise = _residual(polygenic, z), _residual(rng.normal(size=n), z)
        score = (np.sqrt(cfg.polygenic_variance_fraction) * polygenic / polygenic.std()
                 + np.sqrt(noise_fraction) * noise / noise.std()
                 + (signs * np.sqrt(qtl.loc[rows, "variance_fraction"].to_numpy())) @ z)
        qtl.loc[rows, "effect_sign"] = signs
        value = t.mean + t.sd * (score - score.mean()) / score.std()
        table[t.name] = value.clip(t.min, t.max).round(3)
        for row in rows:
            d = genotypes.dosages[qtl.at[row, "snp_index"]]
            called = d != MISSING
            slope, _ = np.polyfit(d[called], table[t.name].to_numpy()[called], 1)
            r = np.corrcoef(d[called], table[t.name].to_numpy()[called])[0, 1]
            qtl.at[row, "effect_per_allele"] = round(float(slope), 4)
            qtl.at[row, "variance_explained"] = round(float(r**2), 4)
    return table, qtl.drop(columns="snp_index")


def _measure(rng: np.random.Generator, cfg: PopulationConfig, true: pd.DataFrame) -> pd.DataFrame:
    """Field measurements: true value + measurement noise, one decimal, a few values missing."""
    measured = true[["landrace"]].copy()
    for t in cfg.field_traits:
        value = (true[t.name] + rng.normal(0, t.measurement_sd, len(true))).round(1)
        missing = rng.random(len(true)) < cfg.phenotype_missing_fraction
        measured[t.name] = value.mask(missing)
    return measured


def _anchors(qtl: pd.DataFrame) -> pd.DataFrame:
    """The QTLs as gene anchors (chrom, pos, name)."""
    return qtl.rename(columns={"qtl_id": "name"})[["chrom", "pos", "name"]]


def _with_gene_ids(qtl: pd.DataFrame, genes: pd.DataFrame) -> pd.DataFrame:
    """The QTL table with the ID of the gene placed on each QTL."""
    return qtl.merge(genes[["name", "gene_id"]].rename(columns={"name": "qtl_id"}), on="qtl_id")


def _with_qtl_genes(known: pd.DataFrame, genes: pd.DataFrame, qtl: pd.DataFrame) -> pd.DataFrame:
    """The known-genes table with the genes under `qtl` after those of the other QTLs, less any
    gene that an anchored gene has replaced."""
    added = pd.DataFrame({"gene_id": qtl["gene_id"], "symbol": qtl["qtl_id"], "trait": qtl["trait"],
                          "description": QTL_GENE_DESCRIPTION})
    kept = known[known["gene_id"].isin(genes["gene_id"])]
    at_qtl = kept["description"] == QTL_GENE_DESCRIPTION
    return pd.concat([kept[at_qtl], added, kept[~at_qtl]], ignore_index=True)


def _known_genes(
    rng: np.random.Generator, cfg: PopulationConfig, genes: pd.DataFrame, qtl: pd.DataFrame
) -> pd.DataFrame:
    """The genes under the QTLs plus a few elsewhere, as a literature-style known-genes table."""
    at_qtl = pd.DataFrame({
        "gene_id": qtl["gene_id"], "symbol": qtl["qtl_id"], "trait": qtl["trait"],
        "description": QTL_GENE_DESCRIPTION,
    })
    others = genes.loc[~genes["gene_id"].isin(qtl["gene_id"]), "gene_id"]
    elsewhere = np.sort(rng.choice(others.to_numpy(), cfg.n_known_genes_elsewhere, replace=False))
    decoys = pd.DataFrame({
        "gene_id": elsewhere, "symbol": [f"kg{i + 1}" for i in range(len(elsewhere))],
        "trait": "", "description": "synthetic known gene with no planted effect",
    })
    return pd.concat([at_qtl, decoys], ignore_index=True)
