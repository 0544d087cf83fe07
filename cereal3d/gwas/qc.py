"""Genotype QC before GEMMA: SNP filters on minor-allele frequency and missingness."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cereal3d.gwas.plink import Genotypes, allele_frequencies


@dataclass(frozen=True)
class GenotypeQc:
    n_individuals: int
    n_snps_in: int
    n_dropped_missing: int  # missing fraction above max_missing
    n_dropped_maf: int  # MAF below maf (among SNPs passing missingness)
    n_snps_kept: int
    maf: float
    max_missing: float


def filter_snps(genotypes: Genotypes, maf: float, max_missing: float) -> tuple[Genotypes, GenotypeQc]:
    """Keep SNPs with missing fraction <= max_missing and MAF >= maf (GEMMA's own rule)."""
    freq, missing = allele_frequencies(genotypes.dosages)
    minor = np.fmin(freq, 1 - freq)  # an all-missing SNP has NaN and fails both filters
    ok_missing = missing <= max_missing
    keep = ok_missing & (minor >= maf)
    kept = Genotypes(dosages=genotypes.dosages[keep],
                     bim=genotypes.bim[keep].reset_index(drop=True), fam=genotypes.fam)
    report = GenotypeQc(
        n_individuals=genotypes.n_individuals, n_snps_in=genotypes.n_snps,
        n_dropped_missing=int((~ok_missing).sum()), n_dropped_maf=int((ok_missing & ~keep).sum()),
        n_snps_kept=int(keep.sum()), maf=maf, max_missing=max_missing,
    )
    return kept, report
