"""Choosing the reference views: the views that get a depth map of their own.

A capture of a few hundred photos sees every part of the tiller from many nearly identical
viewpoints; one depth map per photo repeats the same surface many times over. The reference views
are chosen so that every part of the tiller is still seen, from every side it was photographed
from, by at least `views_per_direction` of them, at close to the finest resolution any photo gives
there; the other photos serve only as source views for the references' sweeps.

What "every part" means: the coverage points are the region's foreground sparse points plus
`axis_samples` points along the region's long axis (its thin lower stem often gives no sparse
point). "Every side": the direction from a coverage point to a camera, turned about the region's
long axis (the tiller; without a wall, the box's first axis), falls into one of 360 /
`direction_bin_deg` bins. A view serves a (point, bin) pair when the point is in its image, its
direction is in that bin, and its pixel footprint there is within `max_footprint_ratio` of the
finest footprint of the views in that bin (so distant overviews do not stand in for close-ups,
whose points fusion prefers). Views are then taken greedily, each time the one that serves the
most pairs still short of views, until no pair is: a set multicover, which the greedy choice
solves to within a logarithmic factor of the fewest views.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cereal3d.dense.region import Region
from cereal3d.dense.views import View


@dataclass(frozen=True)
class ReferenceParams:
    enabled: bool
    views_per_direction: int
    direction_bin_deg: float
    max_footprint_ratio: float
    axis_samples: int
    max_coverage_points: int


def coverage_points(region: Region, p: ReferenceParams) -> np.ndarray:
    """The points every side of which must be seen (N x 3): foreground sparse points (at most
    `max_coverage_points`, evenly subsampled) and points along the region's long axis through the
    foreground's median cross-section."""
    foreground = region.foreground
    if len(foreground) > p.max_coverage_points:
        foreground = foreground[np.linspace(0, len(foreground) - 1, p.max_coverage_points).astype(int)]
    coords = (region.foreground - region.origin) @ region.axes.T
    across = np.median(coords, axis=0) if len(coords) else (region.lo + region.hi) / 2
    along = np.linspace(region.lo[0], region.hi[0], p.axis_samples)
    samples = np.column_stack([along, np.full(len(along), across[1]), np.full(len(along), across[2])])
    return np.vstack([foreground, region.origin + samples @ region.axes]).reshape(-1, 3)


def serving_matrix(views: list[View], points: np.ndarray, axes: np.ndarray,
                   p: ReferenceParams) -> np.ndarray:
    """Boolean (views x pairs): which views serve which (point, direction bin) pairs, the pairs
    being all combinations of `points` and direction bins (point-major)."""
    n_bins = int(np.ceil(360.0 / p.direction_bin_deg))
    serves = np.zeros((len(views), len(points) * n_bins), bool)
    footprint = np.full((len(views), len(points)), np.inf)
    bins = np.zeros((len(views), len(points)), np.int64)
    for i, view in enumerate(views):
        uv, depth = view.project(points)
        inside = (depth > 0) & np.all((uv >= -0.5) & (uv <= [view.width - 0.5, view.height - 0.5]), axis=1)
        footprint[i, inside] = depth[inside] / view.K[0, 0]
        towards = view.center - points
        azimuth = np.degrees(np.arctan2(towards @ axes[2], towards @ axes[1])) % 360.0
        bins[i] = np.minimum((azimuth // p.direction_bin_deg).astype(np.int64), n_bins - 1)
    for b in range(n_bins):
        in_bin = np.where(bins == b, footprint, np.inf)
        finest = in_bin.min(axis=0)
        ok = np.isfinite(in_bin) & (in_bin <= p.max_footprint_ratio * finest)
        serves[:, np.arange(len(points)) * n_bins + b] = ok
    return serves


def greedy_multicover(serves: np.ndarray, k: int) -> list[int]:
    """Rows of `serves` such that every column is covered min(k, its column sum) times, taken
    greedily by the number of columns still short that a row covers (ties: the lower index)."""
    need = np.minimum(serves.sum(axis=0), k)
    chosen: list[int] = []
    free = np.ones(len(serves), bool)
    while need.any():
        gain = (serves[:, need > 0].sum(axis=1)) * free
        best = int(np.argmax(gain))
        if gain[best] == 0:
            break
        chosen.append(best)
        free[best] = False
        need = np.maximum(need - serves[best], 0)
    return sorted(chosen)


def select_reference_views(views: list[View], region: Region, p: ReferenceParams) -> list[int]:
    """Indices (sorted) of the views that get a depth map; all views when disabled, or where
    fewer than two would be chosen (nothing to cover: no stereo to do)."""
    if not p.enabled:
        return list(range(len(views)))
    serves = serving_matrix(views, coverage_points(region, p), region.axes, p)
    chosen = greedy_multicover(serves, p.views_per_direction)
    return chosen if len(chosen) >= 2 else list(range(len(views)))
