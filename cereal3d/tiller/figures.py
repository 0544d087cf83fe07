"""Figures of the tiller stage for the batch report: what was measured on each model (a snapshot of
the cloud, its organs and skeleton), and how the traits spread and correlate across the batch.

Snapshots are orthographic views along the model's third principal axis, with the tiller's long
axis (the first principal axis) upright, so the tiller is seen broadside whatever the SfM frame
was; points are drawn far to near, so the nearest surface covers what lies behind it.
"""

from __future__ import annotations

import os

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from cereal3d.plotting import save_figure
from cereal3d.tiller.organs import ORGANS

#: At most this many points are drawn per panel (a random, seeded subset): enough to see every organ.
MAX_DRAWN_POINTS = 150_000


def broadside_frame(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Centre and axes (rows: long axis, second axis, viewing direction) of `points`' principal frame."""
    centre = points.mean(axis=0)
    _, _, axes = np.linalg.svd(points - centre, full_matrices=False)
    return centre, axes


def project(points: np.ndarray, frame: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
    """(horizontal, vertical, depth) of each point in `frame`: second axis across, long axis up."""
    centre, axes = frame
    local = (points - centre) @ axes.T
    return local[:, [1, 0, 2]]


def _drawn(n: int, seed: int = 0) -> np.ndarray:
    if n <= MAX_DRAWN_POINTS:
        return np.arange(n)
    return np.sort(np.random.default_rng(seed).choice(n, MAX_DRAWN_POINTS, replace=False))


def draw_points(ax: plt.Axes, view: np.ndarray, rgb: np.ndarray, size: float) -> None:
    """Scatter projected points far to near (painter's order), in their own colours (0-255)."""
    order = np.argsort(view[:, 2])
    ax.scatter(view[order, 0], view[order, 1], c=rgb[order] / 255.0, s=size, marker=".",
               linewidths=0, rasterized=True)
    ax.set_aspect("equal")
    ax.set_xlabel("mm")
    ax.set_ylabel("mm (along the tiller)")


def snapshot_figure(path: str | os.PathLike, sample: str, model: tuple[np.ndarray, np.ndarray],
                    organs: tuple[np.ndarray, np.ndarray], skeleton: tuple[np.ndarray, np.ndarray]) -> None:
    """Two panels: the actual-size model in its colours, and its points coloured by organ with the
    measured skeleton on top; each argument is (points in mm, RGB 0-255)."""
    frame = broadside_frame(organs[0] if len(organs[0]) else model[0])
    fig, (left, right) = plt.subplots(1, 2, figsize=(9, 8), sharex=True, sharey=True)
    keep = _drawn(len(model[0]))
    draw_points(left, project(model[0][keep], frame), model[1][keep], 0.6)
    left.set_title(f"{sample}: model ({len(model[0]):,} points)")
    keep = _drawn(len(organs[0]))
    draw_points(right, project(organs[0][keep], frame), organs[1][keep], 0.6)
    if len(skeleton[0]):
        draw_points(right, project(skeleton[0], frame), skeleton[1], 4.0)  # drawn last: on top
    right.set_title(f"{sample}: organs and skeleton")
    handles = [plt.Line2D([], [], marker="o", ls="", color=np.array(colour) / 255.0, label=name)
               for name, (_, colour) in ORGANS.items()]
    right.legend(handles=handles, loc="lower right", fontsize=7, framealpha=0.8)
    save_figure(fig, path)


def trait_columns(table: pd.DataFrame) -> list[str]:
    """The trait columns of a tiller traits table (units in their names), those with a value."""
    names = [c for c in table.columns if c.endswith(("_cm", "_deg")) and not c.endswith("_flags")]
    return [c for c in names if pd.to_numeric(table[c], errors="coerce").notna().any()]


def distributions_figure(path: str | os.PathLike, table: pd.DataFrame) -> None:
    """One panel per trait: a box over the batch's samples and every sample as a point (flagged
    values hollow), so a user sees the spread and the outliers at a glance."""
    names = trait_columns(table)
    columns = 4
    rows = max(1, -(-len(names) // columns))
    fig, axes = plt.subplots(rows, columns, figsize=(3 * columns, 2.6 * rows), squeeze=False)
    rng = np.random.default_rng(0)
    for ax, name in zip(axes.flat, names):
        values = pd.to_numeric(table[name], errors="coerce")
        flagged = table.get(f"{name}_flags", pd.Series("", index=table.index)).fillna("").astype(bool)
        ok = values.notna()
        ax.boxplot(values[ok], vert=False, widths=0.5, showfliers=False)
        jitter = 1 + rng.uniform(-0.15, 0.15, ok.sum())
        clean = ~flagged[ok].to_numpy()
        ax.scatter(values[ok][clean], jitter[clean], s=14, color="tab:blue", zorder=3)
        ax.scatter(values[ok][~clean], jitter[~clean], s=14, facecolors="none", edgecolors="tab:red",
                   zorder=3, label="flagged")
        ax.set_yticks([])
        ax.set_title(f"{name} (n = {ok.sum()})", fontsize=9)
    for ax in list(axes.flat)[len(names):]:
        ax.axis("off")
    if not names:
        axes.flat[0].text(0.5, 0.5, "no trait has a value", ha="center", va="center")
    save_figure(fig, path)


def correlation_figure(path: str | os.PathLike, table: pd.DataFrame) -> None:
    """Pearson correlations between the traits over the batch's samples, with the values printed."""
    names = trait_columns(table)
    values = table[names].apply(pd.to_numeric, errors="coerce")
    corr = values.corr(min_periods=3)
    fig, ax = plt.subplots(figsize=(1.2 + 0.8 * max(len(names), 1), 1 + 0.7 * max(len(names), 1)))
    image = ax.imshow(corr.to_numpy(dtype=float), vmin=-1, vmax=1, cmap="RdBu_r")
    ax.set_xticks(range(len(names)), names, rotation=45, ha="right", fontsize=8)
    ax.set_yticks(range(len(names)), names, fontsize=8)
    for (i, j), r in np.ndenumerate(corr.to_numpy(dtype=float)):
        ax.text(j, i, "" if np.isnan(r) else f"{r:.2f}", ha="center", va="center", fontsize=7)
    fig.colorbar(image, ax=ax, label="Pearson r")
    ax.set_title(f"trait correlations over {len(table)} samples")
    save_figure(fig, path)
