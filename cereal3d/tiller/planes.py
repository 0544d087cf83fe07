"""The wall behind the tiller and other large planes in the scene (the floor, a table): RANSAC
planes that are wide and filled, unlike a plane through a flat tiller's thin organs."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import open3d as o3d

from cereal3d.tiller.params import TillerParams


_FILL_TRIM_PERCENT = 2.0  # the plane's extent is taken between these percentiles of its points


@dataclass(frozen=True)
class WallPlane:
    normal: np.ndarray  # unit, pointing to the side the tiller is on
    offset_mm: float  # signed distance of a point x: normal @ x + offset_mm
    n_inliers: int


def fit_wall(points: np.ndarray, params: TillerParams) -> WallPlane | None:
    """The dominant plane (RANSAC, then least squares on its inliers), or None if it is too small."""
    o3d.utility.random.seed(params.seed)
    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
    _, inliers = cloud.segment_plane(params.wall_distance_mm, 3, params.wall_iterations)
    if len(inliers) < params.wall_min_fraction * len(points):
        return None
    inlier_pts = points[inliers]
    centre = inlier_pts.mean(axis=0)
    extents = np.sqrt(12.0 * np.clip(np.linalg.eigvalsh(np.cov((inlier_pts - centre).T)), 0, None))
    if (extents[1] < params.plane_min_extent_mm
            or _plane_fill(inlier_pts - centre, params.plane_fill_cell_mm) < params.plane_min_fill):
        return None  # a strip or a sparse plane through the plant, not a wall
    normal = np.linalg.svd(inlier_pts - centre, full_matrices=False)[2][-1]
    signed = (points - centre) @ normal
    band = (np.abs(signed) > params.front_min_mm) & (np.abs(signed) < params.front_max_mm)
    if np.sum(signed[band] > 0) < np.sum(signed[band] < 0):
        normal = -normal
    return WallPlane(normal, float(-normal @ centre), len(inliers))


def drop_large_plane(points: np.ndarray, params: TillerParams) -> np.ndarray | None:
    """Keep-mask without another large plane (the floor, a table) and what lies beyond it, or None
    when the dominant remaining plane is small (a leaf blade is never `plane_min_extent_mm` wide)."""
    if len(points) < 3 * params.min_component_points:
        return None
    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
    o3d.utility.random.seed(params.seed)
    (a, b, c, d), inliers = cloud.segment_plane(params.wall_distance_mm, 3, params.wall_iterations)
    on_plane = points[inliers]
    centre = on_plane.mean(axis=0)
    extents = np.sqrt(12.0 * np.clip(np.linalg.eigvalsh(np.cov((on_plane - centre).T)), 0, None))
    if len(inliers) < params.min_component_points or extents[1] < params.plane_min_extent_mm:
        return None
    if _plane_fill(on_plane - centre, params.plane_fill_cell_mm) < params.plane_min_fill:
        return None  # a sparse plane through thin organs (the leaves of a flat tiller), not a surface
    signed = points @ np.array([a, b, c]) + d
    far_side = np.sign(np.median(signed[np.abs(signed) > params.front_min_mm])) * -1 if np.any(
        np.abs(signed) > params.front_min_mm) else 0
    keep = np.abs(signed) > params.wall_distance_mm
    if far_side:
        keep &= np.sign(signed) != far_side
    return keep


def _plane_fill(offsets: np.ndarray, cell_mm: float) -> float:
    """Share of the plane's extent (in its own axes) that its points cover, on a grid.

    A real wall is reconstructed in patches (only its textured markers match), so the cells are
    coarse, and the extent is taken between the 2nd and 98th percentiles so that a few stray
    inliers far out do not inflate it; a plane through the thin organs of a flat tiller covers
    little of its extent either way.
    """
    axes = np.linalg.svd(offsets, full_matrices=False)[2][:2]
    uv = offsets @ axes.T
    lo, hi = np.percentile(uv, [_FILL_TRIM_PERCENT, 100 - _FILL_TRIM_PERCENT], axis=0)
    uv = uv[np.all((uv >= lo) & (uv <= hi), axis=1)]
    cells = np.floor((uv - lo) / cell_mm).astype(np.int64)
    shape = cells.max(axis=0) + 1
    return len(np.unique(cells[:, 0] * shape[1] + cells[:, 1])) / float(shape[0] * shape[1])
