"""The region worth reconstructing: the tiller in front of the marker wall, plus the wall behind it.

The marker wall carries most sparse points and is the dominant plane; the tiller (and its clamp)
is the sparse structure on the cameras' side of it. The region is a box in the wall's frame that
spans the foreground points (with a lateral margin, so that later stages see enough wall to fit
its plane) from just behind the wall to just in front of the nearest foreground point. Plane
sweeping only the pixels whose rays cross the box, and only at depths inside it, saves most of the
work on views that show mostly wall and rejects matches in empty space.

When no dominant plane is found (no wall, or a real capture of another kind) the box is the robust
bounding box of all sparse points, so the region never silently drops the subject.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cereal3d.dense.views import View


@dataclass(frozen=True)
class RegionParams:
    enabled: bool
    ransac_iterations: int
    wall_inlier_distance: float  # fraction of the robust scene size
    min_wall_inlier_fraction: float
    foreground_min_distance: float  # fraction of the robust scene size, from the wall
    min_foreground_points: int
    foreground_percentile: float  # trims stray sparse points at both ends of each axis
    lateral_margin: float  # fraction of the foreground's largest extent, added on each side
    front_margin: float  # fraction of the foreground height above the wall
    behind_wall: float  # fraction of the foreground height, behind the wall


@dataclass(frozen=True)
class Region:
    """A box: points X with lo <= axes @ (X - origin) <= hi."""

    origin: np.ndarray
    axes: np.ndarray  # 3x3, rows are unit axes; with a wall, row 2 is its normal (towards cameras)
    lo: np.ndarray
    hi: np.ndarray
    wall_found: bool
    n_foreground_points: int

    def contains(self, points: np.ndarray) -> np.ndarray:
        coords = (points - self.origin) @ self.axes.T
        return np.all((coords >= self.lo) & (coords <= self.hi), axis=1)

    def ray_depths(self, view: View) -> tuple[np.ndarray, np.ndarray]:
        """Per pixel of `view`, the camera depths where its ray enters and leaves the box (NaN
        where it misses), by the slab method."""
        v, u = np.mgrid[0 : view.height, 0 : view.width].astype(np.float64)
        rays_cam = np.stack(
            [(u - view.K[0, 2]) / view.K[0, 0], (v - view.K[1, 2]) / view.K[1, 1], np.ones_like(u)],
            axis=-1,
        )
        direction = rays_cam @ view.R @ self.axes.T  # box coordinates per unit camera depth
        start = self.axes @ (view.center - self.origin)
        with np.errstate(divide="ignore", invalid="ignore"):
            t0 = (self.lo - start) / direction
            t1 = (self.hi - start) / direction
        near = np.nanmax(np.minimum(t0, t1), axis=-1)
        far = np.nanmin(np.maximum(t0, t1), axis=-1)
        near = np.maximum(near, 1e-9)
        miss = ~(far > near)
        near[miss] = np.nan
        far[miss] = np.nan
        return near.astype(np.float32), far.astype(np.float32)


def fit_dominant_plane(
    points: np.ndarray, inlier_distance: float, iterations: int, seed: int = 0
) -> tuple[np.ndarray, float, np.ndarray]:
    """RANSAC plane n.x = d (unit n) with the most inliers, refined by least squares on them."""
    rng = np.random.default_rng(seed)
    best = np.zeros(len(points), bool)
    for _ in range(iterations):
        a, b, c = points[rng.choice(len(points), 3, replace=False)]
        normal = np.cross(b - a, c - a)
        norm = np.linalg.norm(normal)
        if norm == 0:
            continue
        normal /= norm
        inliers = np.abs(points @ normal - normal @ a) < inlier_distance
        if inliers.sum() > best.sum():
            best = inliers
    centroid = points[best].mean(axis=0)
    normal = np.linalg.svd(points[best] - centroid)[2][2]
    return normal, float(normal @ centroid), best


def robust_size(points: np.ndarray) -> float:
    """Twice the median distance of the points to their median: a scale-free size of the scene."""
    return 2.0 * float(np.median(np.linalg.norm(points - np.median(points, axis=0), axis=1)))


def tiller_region(points: np.ndarray, camera_centers: np.ndarray, p: RegionParams) -> Region:
    """The box to reconstruct, from the sparse points and camera centres (SfM units)."""
    size = robust_size(points)
    q = p.foreground_percentile
    if p.enabled and len(points) >= 3:
        normal, offset, inliers = fit_dominant_plane(
            points, p.wall_inlier_distance * size, p.ransac_iterations
        )
        if np.median(camera_centers @ normal - offset) < 0:
            normal, offset = -normal, -offset
        height = points @ normal - offset
        front = ~inliers & (height > p.foreground_min_distance * size)
        front &= height < np.median(camera_centers @ normal - offset)
        if inliers.mean() >= p.min_wall_inlier_fraction and front.sum() >= p.min_foreground_points:
            u = np.linalg.svd(points[inliers] - points[inliers].mean(axis=0))[2][0]
            axes = np.array([u, np.cross(normal, u), normal])
            coords = (points[front] - offset * normal) @ axes.T
            lo, hi = np.percentile(coords, [q, 100 - q], axis=0)
            margin = np.full(3, p.lateral_margin * float(np.max(hi[:2] - lo[:2])))
            margin[2] = 0.0
            lo, hi = lo - margin, hi + margin
            lo[2] = -p.behind_wall * hi[2]
            hi[2] *= 1 + p.front_margin
            return Region(offset * normal, axes, lo, hi, True, int(front.sum()))
    lo, hi = np.percentile(points, [q, 100 - q], axis=0)
    margin = p.lateral_margin * (hi - lo)
    return Region(np.zeros(3), np.eye(3), lo - margin, hi + margin, False, len(points))
