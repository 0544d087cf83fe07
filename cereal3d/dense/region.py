"""The region worth reconstructing: the tiller in front of the marker wall, plus the wall behind it.

The marker wall carries most sparse points and is the dominant plane; the tiller (and its clamp)
is the sparse structure on the cameras' side of it, once large planes that meet the wall (the
floor) are set aside. The region is a box in the wall's frame, along the tiller, that spans the
foreground points and, along the tiller, the points the views aim at (its thin lower stem often
gives no sparse point), with a lateral margin so that later stages see enough wall to fit its
plane, from just behind the wall to just in front of the nearest foreground point. Plane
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
    min_view_fraction: float  # foreground points must be in the image of this share of views
    foreground_percentile: float  # trims stray sparse points at both ends of each axis
    lateral_margin: float  # fraction of the foreground's largest extent, added on each side
    front_margin: float  # fraction of the foreground height above the wall
    behind_wall: float  # fraction of the foreground height, behind the wall
    max_floor_planes: int  # further planes that meet the wall (floor, side walls) to drop
    min_floor_fraction: float  # ... when they hold at least this share of the foreground points
    depth_percentile: float  # per view: depth range from these percentiles of its sparse points
    depth_margin: float  # ... widened by this fraction
    foreground_depth_percentile: float  # ... and no nearer than this percentile of the foreground
    wall_far_factor: float  # rays reaching the wall outside the box: sweep on to it, up to this x


@dataclass(frozen=True)
class Region:
    """A box: points X with lo <= axes @ (X - origin) <= hi."""

    origin: np.ndarray
    axes: np.ndarray  # 3x3, rows are unit axes; with a wall, row 2 is its normal (towards cameras)
    lo: np.ndarray
    hi: np.ndarray
    wall_found: bool
    foreground: np.ndarray  # the sparse points the box was drawn around (N x 3)

    @property
    def n_foreground_points(self) -> int:
        return len(self.foreground)

    def contains(self, points: np.ndarray) -> np.ndarray:
        coords = (points - self.origin) @ self.axes.T
        return np.all((coords >= self.lo) & (coords <= self.hi), axis=1)

    def plane_depths(self, view: View, z: float) -> np.ndarray:
        """Per pixel of `view`, the camera depth where its ray meets the plane at box coordinate
        `z` (the wall side of the box at `lo[2]`); NaN where the ray never meets it."""
        direction = self._ray_directions(view)[..., 2]
        start = (self.axes @ (view.center - self.origin))[2]
        with np.errstate(divide="ignore", invalid="ignore"):
            depth = (z - start) / direction
        return np.where(depth > 0, depth, np.nan).astype(np.float32)

    def _ray_directions(self, view: View) -> np.ndarray:
        """Per pixel, the ray's direction in box coordinates per unit of camera depth."""
        v, u = np.mgrid[0 : view.height, 0 : view.width].astype(np.float64)
        rays_cam = np.stack(
            [(u - view.K[0, 2]) / view.K[0, 0], (v - view.K[1, 2]) / view.K[1, 1], np.ones_like(u)],
            axis=-1,
        )
        return rays_cam @ view.R @ self.axes.T

    def ray_depths(self, view: View) -> tuple[np.ndarray, np.ndarray]:
        """Per pixel of `view`, the camera depths where its ray enters and leaves the box (NaN
        where it misses), by the slab method."""
        direction = self._ray_directions(view)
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


def view_depth_limits(
    view: View, region: Region, xyz_by_id: dict[int, np.ndarray], p: RegionParams
) -> tuple[np.ndarray, np.ndarray]:
    """Per-pixel entry and exit depths of `view`'s rays in the region, further limited to the depth
    range of the sparse points in it (percentiles, widened by a margin).

    The box alone is not enough: close-up views sit inside it, and a sweep from the camera centre
    would spend its planes on empty space. The near limit comes from the points this view observed
    and from the region's foreground points that fall in its image, observed or not: a thin,
    feature-poor stem yields few sparse points, and a view that matched none of them must still
    sweep the depths where the tiller is. Conversely, a ray that leaves the box sideways still
    meets the wall beyond it; were the wall outside the swept range, its texture would be matched
    at a wrong depth inside the box (a phantom sheet in front of the wall, consistent across
    neighbouring views). So the range reaches on to the wall for those rays, up to
    `wall_far_factor` x the farthest sparse depth."""
    near, far = region.ray_depths(view)
    seen = np.array([xyz_by_id[i] for i in sorted(view.point3D_ids) if i in xyz_by_id]).reshape(-1, 3)
    depth = _depths_in_image(view, seen[region.contains(seen)])
    if len(depth) == 0:
        return near, far
    low, high = np.percentile(depth, [p.depth_percentile, 100 - p.depth_percentile])
    foreground = _depths_in_image(view, region.foreground)
    if len(foreground):
        low = min(low, float(np.percentile(foreground, p.foreground_depth_percentile)))
    near = np.maximum(near, np.float32(low * (1 - p.depth_margin)))
    far = np.minimum(far, np.float32(high * (1 + p.depth_margin)))
    if region.wall_found:
        wall = region.plane_depths(view, float(region.lo[2]))
        far = np.fmax(far, np.minimum(wall, np.float32(high * p.wall_far_factor)))
    empty = ~(far > near)
    near[empty] = np.nan
    far[empty] = np.nan
    return near, far


def _depths_in_image(view: View, points: np.ndarray) -> np.ndarray:
    """Camera depths of the points that project into the view's image, in front of it."""
    uv, depth = view.project(points.reshape(-1, 3))
    inside = (depth > 0) & np.all((uv >= -0.5) & (uv <= [view.width - 0.5, view.height - 0.5]), axis=1)
    return depth[inside]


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
    normal = np.linalg.svd(points[best] - centroid, full_matrices=False)[2][2]
    return normal, float(normal @ centroid), best


def floor_points(
    points: np.ndarray, front: np.ndarray, wall_normal: np.ndarray, height: np.ndarray,
    size: float, p: RegionParams,
) -> np.ndarray:
    """Foreground points that lie on a floor (or side wall, ceiling): a plane holding at least
    `min_floor_fraction` of the foreground, steeper than 60 deg to the wall and reaching down to it.

    The tiller hangs clear of the wall, so a large plane that meets the wall is not the tiller,
    however flat the tiller is; without this the floor in front of the wall would inflate the
    region to the whole room."""
    drop = np.zeros(len(points), bool)
    for k in range(p.max_floor_planes):
        candidates = front & ~drop
        if candidates.sum() < 3:
            break
        normal, _, inliers = fit_dominant_plane(  # far from most cameras: a looser tolerance
            points[candidates], 3 * p.wall_inlier_distance * size, p.ransac_iterations, seed=k + 1
        )
        touches_wall = height[candidates][inliers].min() < 2 * p.foreground_min_distance * size
        steep = abs(float(normal @ wall_normal)) < np.cos(np.radians(60.0))
        if inliers.mean() < p.min_floor_fraction or not (steep and touches_wall):
            break
        drop[np.nonzero(candidates)[0][inliers]] = True
    return drop


def robust_size(points: np.ndarray) -> float:
    """Twice the median distance of the points to their median: a scale-free size of the scene."""
    return 2.0 * float(np.median(np.linalg.norm(points - np.median(points, axis=0), axis=1)))


def view_fraction(points: np.ndarray, views: list[View]) -> np.ndarray:
    """Share of the views in whose image (in front of the camera) each point falls."""
    count = np.zeros(len(points))
    for view in views:
        uv, depth = view.project(points)
        count += (depth > 0) & np.all((uv >= -0.5) & (uv <= [view.width - 0.5, view.height - 0.5]), axis=1)
    return count / max(len(views), 1)


def aim_points(views: list[View], normal: np.ndarray, offset: float, height: float) -> np.ndarray:
    """Where each view's optical axis meets the plane `height` in front of the wall (n.x = offset).

    The photographer aims at the tiller, sweeping along it from the clamp to the panicle, so these
    points span it even where its thin stem gave no sparse point (its lower part, seen only by the
    sweep, often has none, and a box drawn round the sparse points alone would cut it off). Views
    looking along or away from the wall aim at no point of it."""
    out = []
    for view in views:
        axis = view.R[2]
        towards_wall = -float(axis @ normal)
        if towards_wall > 1e-6:
            out.append(view.center + (float(view.center @ normal) - offset - height) / towards_wall * axis)
    return np.array(out).reshape(-1, 3)


def tiller_region(points: np.ndarray, views: list[View], p: RegionParams) -> Region:
    """The box to reconstruct, from the sparse points (SfM units) and the views.

    The photographer aims at the tiller, so its points fall in the image of most views; stray
    points in front of the wall (the far floor, a chair) are seen by few, and are left out."""
    camera_centers = np.array([v.center for v in views])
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
        front &= ~floor_points(points, front, normal, height, size, p)
        front[front] = view_fraction(points[front], views) >= p.min_view_fraction
        if inliers.mean() >= p.min_wall_inlier_fraction and front.sum() >= p.min_foreground_points:
            aims = aim_points(views, normal, offset, float(np.median(height[front])))
            on_tiller = np.vstack([points[front], aims])
            flat = on_tiller - np.outer(on_tiller @ normal, normal)  # on the wall
            u = np.linalg.svd(flat - flat.mean(axis=0), full_matrices=False)[2][0]  # the tiller's long direction
            u -= (u @ normal) * normal
            u /= np.linalg.norm(u)
            axes = np.array([u, np.cross(normal, u), normal])
            coords = (points[front] - offset * normal) @ axes.T
            lo, hi = np.percentile(coords, [q, 100 - q], axis=0)
            if len(aims):  # along the tiller, as far as the views aim
                along = (aims - offset * normal) @ u
                lo[0] = min(lo[0], float(np.percentile(along, q)))
                hi[0] = max(hi[0], float(np.percentile(along, 100 - q)))
            margin = np.full(3, p.lateral_margin * float(np.max(hi[:2] - lo[:2])))
            margin[2] = 0.0
            lo, hi = lo - margin, hi + margin
            lo[2] = -p.behind_wall * hi[2]
            hi[2] *= 1 + p.front_margin
            return Region(offset * normal, axes, lo, hi, True, points[front])
    lo, hi = np.percentile(points, [q, 100 - q], axis=0)
    margin = p.lateral_margin * (hi - lo)
    return Region(np.zeros(3), np.eye(3), lo - margin, hi + margin, False, points)
