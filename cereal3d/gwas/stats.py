"""Genomic inflation and significance thresholds.

Distributions come from scipy.special (chi-square inverse survival, inverse regularised incomplete
beta): the same numbers as scipy.stats' chi2.isf and beta.ppf, at a third of the import time that
each small GWAS job pays.
"""

from __future__ import annotations

import numpy as np
from scipy import special

#: The median of a chi-square with one degree of freedom, as the GWAS literature rounds it
#: (lambda_GC = median(chi2) / 0.456).
CHI2_1DF_MEDIAN = 0.456
#: lambda_GC is reported with this many decimals, and the rounded number is the one everyone shows.
LAMBDA_DECIMALS = 3


def lambda_gc(p_values: np.ndarray) -> float:
    """Genomic inflation factor: median of the 1-df chi-square statistics of `p_values` / 0.456."""
    p = np.asarray(p_values, dtype=float)
    p = p[np.isfinite(p)]
    if p.size == 0:
        raise ValueError("lambda_GC needs at least one finite p-value")
    chi2 = special.chdtri(1, p)
    return round(float(np.median(chi2) / CHI2_1DF_MEDIAN), LAMBDA_DECIMALS)


def bonferroni_threshold(alpha: float, n_tests: int) -> float:
    """The per-SNP p-value threshold alpha / n."""
    return alpha / n_tests


def qq_band(n: int, ranks: np.ndarray | None = None, level: float = 0.95
            ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Expected -log10 p of the n order statistics of uniform p-values, and its pointwise band,
    at `ranks` (1 = smallest p; all n by default).

    The i-th smallest of n uniform p-values follows Beta(i, n - i + 1).
    """
    i = np.arange(1, n + 1) if ranks is None else np.asarray(ranks)
    tail = (1 - level) / 2
    expected = -np.log10(i / (n + 1))
    upper = -np.log10(special.betaincinv(i, n - i + 1, tail))
    lower = -np.log10(special.betaincinv(i, n - i + 1, 1 - tail))
    return expected, lower, upper


def kinship_principal_components(kinship: np.ndarray, n_components: int) -> np.ndarray:
    """The top eigenvectors of a kinship matrix (n x n_components), signs fixed for reproducibility.

    They serve as covariates for population structure; each is flipped so its largest-magnitude
    entry is positive, so that reruns give the same file.
    """
    values, vectors = np.linalg.eigh(np.asarray(kinship, dtype=float))
    top = vectors[:, np.argsort(values)[::-1][:n_components]]
    signs = np.sign(top[np.abs(top).argmax(axis=0), np.arange(top.shape[1])])
    return top * signs
