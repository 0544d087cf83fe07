"""Genotype QC before GEMMA: SNP filters on minor-allele frequency and missingness."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from cereal3d.errors import InputError
from cereal3d.gwas.plink import Genotypes, allele_frequencies, has_position


@dataclass(frozen=True)
class GenotypeQc:
    n_individuals: int
    n_snps_in: int
    n_dropped_missing: int  # missing fraction above max_missing
    n_dropped_maf: int  # MAF below maf (among SNPs passing missingness)
    n_snps_kept: int
    n_kept_without_position: int  # chromosome 0 or position <= 0: kept out of loci and plots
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
        n_snps_kept=int(keep.sum()),
        n_kept_without_position=int((~has_position(kept.bim["chrom"], kept.bim["pos"])).sum()), maf=maf, max_missing=max_missing,
    )
    return kept, report


def snp_chunks(snps: pd.Series, n_chunks: int, source: str) -> list[list[str]]:
    """The SNP IDs cut into `n_chunks` contiguous runs of near-equal length, in .bim order.

    GEMMA's -snps selects by ID, so splitting needs every ID to be unique (else a SNP would be
    tested in two chunks).
    """
    if n_chunks > 1 and snps.duplicated().any():
        repeated = snps[snps.duplicated()].unique().tolist()
        raise InputError(
            source, f"{len(repeated)} SNP ID(s) appear more than once ({', '.join(repeated[:5])}"
            + (", ..." if len(repeated) > 5 else "") + ")",
            "give each SNP a unique ID (e.g. plink --set-missing-var-ids @:#), or set "
            "gwas.lmm.snp_chunks to 1",
        )
    bounds = np.linspace(0, len(snps), n_chunks + 1).round().astype(int)
    ids = snps.tolist()
    return [ids[a:b] for a, b in zip(bounds[:-1], bounds[1:])]
