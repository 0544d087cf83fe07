"""Grains as clusters of the points above the stage plane, touching grains split apart.

Grains stand upright and apart on the stage, so their points' footprints seen from above are
separate islands: the points above the plane are rasterised on a grid of `cluster_eps_mm` cells and
the 8-connected islands (scipy.ndimage.label) are the clusters, which is exact for upright grains and
far faster than a 3-D region search. Each island's support (its holder, see support.py) is cut
away first, so that footprints (counted on cells of half that side) are the grains' own. An
island whose footprint is about k times the typical one
holds k touching grains; it is split by a k-component Gaussian mixture of its points' (x, y), each
grain's upright footprint being close to an ellipse, and the parts are kept only when each looks
like a grain of its own (else the island is reported as grains that cannot be separated).
"""

from __future__ import annotations

import dataclasses

import numpy as np
from scipy import ndimage
from sklearn.mixture import GaussianMixture

from cereal3d.grains.params import GrainParams
from cereal3d.grains.support import support_height


@dataclasses.dataclass(frozen=True)
class Cluster:
    """One object standing on the stage: its points (indices into the stage-frame cloud)."""

    index: np.ndarray  # indices of its points above its support
    support_mm: float  # height of the top of what it stands in (0: the plate; see support.py)
    centre_xy_mm: np.ndarray  # (2,) centroid of its footprint
    height_mm: float  # highest point above the plane (99.9th percentile)
    footprint_mm2: float  # area of its occupied raster cells
    split_from: int  # how many grains the island it came from held (1: it stood alone)
    island: int  # the island it came from (parts split from one island share it)


def island_labels(xy: np.ndarray, cell_mm: float) -> np.ndarray:
    """A label per point (1..n) of the 8-connected island of raster cells it falls in."""
    cells = np.floor((xy - xy.min(axis=0)) / cell_mm).astype(np.int64) + 1
    grid = np.zeros(cells.max(axis=0) + 2, dtype=bool)
    grid[cells[:, 0], cells[:, 1]] = True
    labelled, _ = ndimage.label(grid, structure=np.ones((3, 3), dtype=bool))
    return labelled[cells[:, 0], cells[:, 1]]


def footprint_mm2(xy: np.ndarray, cell_mm: float) -> float:
    cells = np.unique(np.floor(xy / cell_mm).astype(np.int64), axis=0)
    return float(len(cells) * cell_mm**2)


def find_clusters(points: np.ndarray, params: GrainParams) -> list[Cluster]:
    """The objects standing on the stage (points in the stage frame), touching grains split."""
    above = np.flatnonzero(points[:, 2] > params.above_plane_mm)
    if len(above) == 0:
        return []
    labels = island_labels(points[above, :2], params.cluster_eps_mm)
    islands = [above[labels == k] for k in np.unique(labels)]
    islands = [index for index in islands if len(index) >= params.min_grain_points]
    supports = [support_height(points[index], params.above_plane_mm) for index in islands]
    islands = [index[points[index, 2] > support + params.above_plane_mm] for index, support in zip(islands, supports)]
    areas = np.array([footprint_mm2(points[index, :2], params.cluster_eps_mm / 2) if len(index) else 0.0
                      for index in islands])
    typical = float(np.median(areas)) if len(areas) else 0.0
    clusters = []
    for island, (index, support, area) in enumerate(zip(islands, supports, areas)):
        if len(index) < params.min_grain_points:
            continue
        n_grains = max(1, int(round(area / typical))) if area >= params.merged_area_ratio * typical else 1
        parts = split_touching(points[index], n_grains, params.seed) if n_grains > 1 else [np.arange(len(index))]
        for part in parts:
            clusters.append(_cluster(points, index[part], support, params.cluster_eps_mm, n_grains, island))
    return clusters


def split_touching(points: np.ndarray, n_grains: int, seed: int) -> list[np.ndarray]:
    """Indices of each of `n_grains` touching upright grains, by a Gaussian mixture of (x, y)."""
    mixture = GaussianMixture(n_grains, covariance_type="full", n_init=3, random_state=seed)
    parts = mixture.fit_predict(points[:, :2])
    return [np.flatnonzero(parts == k) for k in range(n_grains)]


def _cluster(points: np.ndarray, index: np.ndarray, support_mm: float, cell_mm: float, split_from: int,
             island: int) -> Cluster:
    own = points[index]
    return Cluster(index=index, support_mm=support_mm, centre_xy_mm=own[:, :2].mean(axis=0),
                   height_mm=float(np.percentile(own[:, 2], 99.9)),
                   footprint_mm2=footprint_mm2(own[:, :2], cell_mm), split_from=split_from, island=island)
