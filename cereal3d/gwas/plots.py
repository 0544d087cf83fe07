"""Manhattan and QQ plots of one trait's association results."""

from __future__ import annotations

import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from cereal3d.gwas.clump import normalise_chroms  # noqa: E402
from cereal3d.gwas.plink import has_position  # noqa: E402
from cereal3d.gwas.stats import LAMBDA_DECIMALS, qq_band  # noqa: E402
from cereal3d.plotting import save_figure  # noqa: E402

CHROM_COLOURS = ("#1f4e79", "#7f9fbf")
SUGGESTIVE_COLOUR, SIGNIFICANT_COLOUR = "#e69f00", "#d62728"
DPI = 110
#: points closer than this many pixels are drawn once: far below a marker's width (s=3-4 is about
#: 2.5 px at DPI), so the figure looks the same while 165k SNPs become a few thousand markers
THINNING_PX = 0.5


def one_per_cell(x: np.ndarray, y: np.ndarray, x_lim: tuple[float, float],
                 y_lim: tuple[float, float], cells: tuple[int, int]) -> np.ndarray:
    """Indices (ascending) of the first finite point in each cell of a cells[0] x cells[1] grid
    over the axis limits."""
    finite = np.flatnonzero(np.isfinite(x) & np.isfinite(y))
    ix = ((x[finite] - x_lim[0]) / (x_lim[1] - x_lim[0]) * cells[0]).astype(np.int64)
    iy = ((y[finite] - y_lim[0]) / (y_lim[1] - y_lim[0]) * cells[1]).astype(np.int64)
    ix, iy = np.clip(ix, 0, cells[0] - 1), np.clip(iy, 0, cells[1] - 1)
    _, first = np.unique(ix * cells[1] + iy, return_index=True)
    return finite[np.sort(first)]


def _cells(fig: plt.Figure) -> tuple[int, int]:
    """A grid of THINNING_PX cells over the whole figure (finer than over its axes alone)."""
    width, height = fig.get_size_inches() * DPI / THINNING_PX
    return int(width), int(height)


def _chrom_order(names: pd.Series) -> list[str]:
    unique = names.unique().tolist()
    return sorted(unique, key=lambda c: (0, int(c)) if c.isdigit() else (1, c))


def manhattan(
    path: str | os.PathLike, assoc: pd.DataFrame, p_column: str, trait: str,
    suggestive_log10p: float, bonferroni_p: float, leads: pd.DataFrame, labels: dict[int, str],
) -> None:
    """Chromosomes in alternating colours, suggestive and Bonferroni lines, hits highlighted,
    lead SNPs labelled with their candidate genes.

    SNPs without a position have no place on the genome axis: they are left out, and the title
    says how many (the Bonferroni line still counts them as tests).
    """
    placed = has_position(assoc["chr"], assoc["ps"])
    n_unplaced = int((~placed).sum())
    assoc = assoc[placed]
    chrom = normalise_chroms(assoc["chr"])
    order = _chrom_order(chrom)
    sizes = assoc.groupby(chrom)["ps"].max().reindex(order)
    offsets = pd.Series(np.concatenate([[0], np.cumsum(sizes.to_numpy())[:-1]]), index=order)
    x = assoc["ps"].to_numpy() + chrom.map(offsets).to_numpy()
    y = -np.log10(assoc[p_column].to_numpy())
    bonferroni = -np.log10(bonferroni_p)
    x_lim = (0.0, float(offsets.iloc[-1] + sizes.iloc[-1]))
    y_lim = (0.0, max(float(np.nanmax(y)), bonferroni) * 1.12 + 0.5)
    fig, ax = plt.subplots(figsize=(12, 4.5))
    for i, name in enumerate(order):
        on = np.flatnonzero((chrom == name).to_numpy())
        shown = on[one_per_cell(x[on], y[on], x_lim, y_lim, _cells(fig))]
        ax.scatter(x[shown], y[shown], s=3, color=CHROM_COLOURS[i % 2], linewidths=0, rasterized=True)
    suggestive = (y >= suggestive_log10p) & (y < bonferroni)
    significant = y >= bonferroni
    ax.scatter(x[suggestive], y[suggestive], s=10, color=SUGGESTIVE_COLOUR, linewidths=0,
               label=f"suggestive (-log10 p >= {suggestive_log10p:g})")
    ax.scatter(x[significant], y[significant], s=12, color=SIGNIFICANT_COLOUR, linewidths=0,
               label=f"Bonferroni (p < {bonferroni_p:.2g})")
    ax.axhline(suggestive_log10p, color=SUGGESTIVE_COLOUR, linestyle="--", linewidth=1)
    ax.axhline(bonferroni, color=SIGNIFICANT_COLOUR, linestyle="--", linewidth=1)
    for lead in leads.itertuples():
        lx = lead.pos + offsets[str(lead.chrom)]
        ly = -np.log10(lead.p)
        ax.annotate(labels.get(lead.locus) or lead.snp, (lx, ly), xytext=(0, 6),
                    textcoords="offset points", ha="center", fontsize=8)
    ax.set_xticks((offsets + sizes / 2).to_numpy(), order)
    ax.set_xlim(*x_lim)
    ax.set_ylim(*y_lim)
    ax.set_xlabel("chromosome")
    ax.set_ylabel("-log10 p")
    ax.set_title(f"{trait}: {len(assoc):,} SNPs"
                 + (f" ({n_unplaced:,} without position, not drawn)" if n_unplaced else ""))
    ax.legend(loc="upper right", fontsize=8, frameon=False)
    save_figure(fig, path, DPI)


def qq(path: str | os.PathLike, p_values: np.ndarray, trait: str, lambda_gc: float) -> None:
    """Observed vs expected -log10 p with the 95 % band of uniform order statistics, and lambda_GC.

    The band is evaluated at the ranks of the points drawn (`one_per_cell`), which are at most
    THINNING_PX apart along the curve.
    """
    p = np.asarray(p_values, float)
    observed = np.sort(-np.log10(p[np.isfinite(p)]))[::-1]
    n = len(observed)
    all_expected = -np.log10(np.arange(1, n + 1) / (n + 1))
    fig, ax = plt.subplots(figsize=(4.8, 4.8))
    limits = (0.0, float(all_expected[0])), (0.0, float(max(observed[0], all_expected[0])))
    shown = one_per_cell(all_expected, observed, *limits, _cells(fig))
    expected, lower, upper = qq_band(n, ranks=shown + 1)
    ax.fill_between(expected, lower, upper, color="0.85", label="95 % band (null)")
    ax.plot(expected, expected, color="0.4", linewidth=1)
    ax.scatter(expected, observed[shown], s=4, color=CHROM_COLOURS[0], linewidths=0, rasterized=True)
    ax.text(0.04, 0.94, f"λGC = {lambda_gc:.{LAMBDA_DECIMALS}f}", transform=ax.transAxes, fontsize=11)
    ax.set_xlabel("expected -log10 p")
    ax.set_ylabel("observed -log10 p")
    ax.set_title(trait)
    ax.legend(loc="lower right", fontsize=8, frameon=False)
    save_figure(fig, path, DPI)

