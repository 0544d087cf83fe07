"""Multi-view NCC plane sweep: one depth map per reference view.

For each fronto-parallel plane of the reference camera every source image is warped onto the
reference by the plane's homography (OpenCV, which is fast on few cores) and compared with it by
normalised cross-correlation over a small square window, computed with box filters. Per pixel the
best `top_k_sources` NCCs are averaged, so a source view in which the point is occluded (the wall
behind a stem, say) does not spoil the score. Planes are spaced evenly in inverse depth, so that
consecutive planes move the image by at most `plane_step_px` in the widest-baseline source, and
the winning plane is refined by a parabola through its neighbours' scores.

Thin structures: the window is small (5 x 5 by default), so a stem is fattened by at most the
window radius, and that band is removed by the geometric consistency check at fusion because it
is not consistent between views. (Shiftable windows -- a max filter over the score -- were tried
and fattened the synthetic stem more, since the stem's strong edges then win for every pixel
within a window of them.)
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import cv2
import numpy as np

from cereal3d.dense.views import View


@dataclass(frozen=True)
class SweepParams:
    window_radius_px: int
    plane_step_px: float
    max_planes: int
    top_k_sources: int
    min_ncc: float
    min_texture_std: float
    refine_steps: int


@dataclass(frozen=True)
class DepthMap:
    """Depth per pixel of the reference view (camera z, SfM units; 0 = not estimated)."""

    depth: np.ndarray
    score: np.ndarray
    n_planes: int
    roi_px: tuple[int, int, int, int]  # x0, y0, x1, y1 (exclusive)
    seconds: float


def roi_of(near: np.ndarray, pad: int) -> tuple[int, int, int, int] | None:
    """Bounding box of the pixels whose rays cross the region, padded by `pad`."""
    ys, xs = np.nonzero(np.isfinite(near))
    if len(xs) == 0:
        return None
    h, w = near.shape
    return (
        max(int(xs.min()) - pad, 0),
        max(int(ys.min()) - pad, 0),
        min(int(xs.max()) + pad + 1, w),
        min(int(ys.max()) + pad + 1, h),
    )


def relative_pose(ref: View, src: View) -> tuple[np.ndarray, np.ndarray]:
    """x_src = R x_ref + t for camera coordinates."""
    R = src.R @ ref.R.T
    return R, src.t - R @ ref.t


def plane_homography(
    ref: View, src: View, depth: float, roi_origin: tuple[int, int]
) -> np.ndarray:
    """Homography from reference-ROI pixels to source pixels for the plane z_ref = depth."""
    R, t = relative_pose(ref, src)
    shift = np.array([[1.0, 0, roi_origin[0]], [0, 1.0, roi_origin[1]], [0, 0, 1]])
    H = src.K @ (R + np.outer(t, [0.0, 0.0, 1.0 / depth])) @ np.linalg.inv(ref.K) @ shift
    return H / H[2, 2]


def inverse_depth_planes(
    ref: View, sources: list[View], roi: tuple[int, int, int, int], depth_min: float,
    depth_max: float, p: SweepParams,
) -> np.ndarray:
    """Inverse depths of the planes, evenly spaced so that the largest image motion between
    consecutive planes, over the ROI corners and every source, is `plane_step_px`."""
    x0, y0, x1, y1 = roi
    corners = np.array([[x0, y0], [x1, y0], [x0, y1], [x1, y1], [(x0 + x1) / 2, (y0 + y1) / 2]])
    motion = 0.0
    for src in sources:
        near_uv, _ = src.project(ref.backproject(corners, np.full(5, depth_min)))
        far_uv, _ = src.project(ref.backproject(corners, np.full(5, depth_max)))
        motion = max(motion, float(np.nanmax(np.linalg.norm(near_uv - far_uv, axis=1))))
    n = int(np.clip(np.ceil(motion / p.plane_step_px) + 1, 3, p.max_planes))
    return np.linspace(1.0 / depth_max, 1.0 / depth_min, n)


def source_coverage(H: np.ndarray, src: View, size: tuple[int, int], margin_px: int) -> np.ndarray:
    """Mask (uint8) of the ROI pixels whose window lies inside the source image under `H`.

    The source rectangle, shrunk by the window radius, is mapped into the ROI by the inverse
    homography and filled as a convex polygon, which is exact while the whole rectangle lies in
    front of the plane's horizon; otherwise a warped all-ones image is used. (Warping NaN borders
    instead would be simpler, but box filters run on sliding sums, so NaN spreads far beyond the
    windows that touch it.)
    """
    w, h = size
    m = margin_px
    corners = np.array(
        [[m, m, 1], [src.width - 1 - m, m, 1], [src.width - 1 - m, src.height - 1 - m, 1],
         [m, src.height - 1 - m, 1]], float,
    )
    mapped = corners @ np.linalg.inv(H).T
    mask = np.zeros((h, w), np.uint8)
    if np.all(mapped[:, 2] > 0) or np.all(mapped[:, 2] < 0):
        polygon = np.clip(mapped[:, :2] / mapped[:, 2:], -4 * (w + h), 4 * (w + h))
        cv2.fillConvexPoly(mask, np.round(polygon * 16).astype(np.int32), 1, cv2.LINE_8, 4)
        return mask
    ones = np.ones((src.height, src.width), np.uint8)
    warped = cv2.warpPerspective(ones, H, (w, h), flags=cv2.INTER_NEAREST | cv2.WARP_INVERSE_MAP)
    return cv2.erode(warped, np.ones((2 * m + 1, 2 * m + 1), np.uint8))


def box(image: np.ndarray, size: int) -> np.ndarray:
    return cv2.boxFilter(image, -1, (size, size), borderType=cv2.BORDER_REFLECT)


@dataclass
class ReferenceWindows:
    """Window statistics of the reference ROI, computed once per view."""

    gray: np.ndarray
    mean: np.ndarray
    inv_std: np.ndarray
    textured: np.ndarray
    var_floor: np.float32
    size: int

    @classmethod
    def of(cls, gray: np.ndarray, p: SweepParams) -> ReferenceWindows:
        size = 2 * p.window_radius_px + 1
        mean = box(gray, size)
        var = box(gray * gray, size) - mean * mean
        floor = np.float32(p.min_texture_std**2)
        return cls(gray, mean, 1.0 / np.sqrt(np.maximum(var, floor)), var >= floor, floor, size)

    def ncc(self, warped: np.ndarray, covered: np.ndarray) -> np.ndarray:
        """NCC of each reference window with the same window of a warped source (-1 where the
        source does not cover it)."""
        mean_s = box(warped, self.size)
        spread = box(warped * warped, self.size)
        spread -= mean_s * mean_s
        np.maximum(spread, self.var_floor, out=spread)
        np.sqrt(spread, out=spread)
        ncc = box(warped * self.gray, self.size)
        ncc -= mean_s * self.mean
        ncc *= self.inv_std
        ncc /= spread
        np.copyto(ncc, np.float32(-1.0), where=~covered)
        return ncc


def top_k_mean(nccs, k: int, shape: tuple[int, int]) -> np.ndarray:
    """Per pixel, the mean of the k best of the NCC maps (the others may be occluded). The maps
    are consumed (overwritten), so no new megapixel array is made per comparison."""
    top = [np.full(shape, -1.0, np.float32) for _ in range(k)]
    lower = np.empty(shape, np.float32)
    for ncc in nccs:
        for best in top:  # keep the k best per pixel, in descending order
            np.minimum(best, ncc, out=lower)
            np.maximum(best, ncc, out=best)
            ncc, lower = lower, ncc
    return sum(top) / np.float32(k)


class RunningBest:
    """Winner-take-all over a sequence of hypotheses, keeping the neighbours' scores of the
    winner for a parabolic sub-step fit, without storing the whole cost volume."""

    def __init__(self, shape: tuple[int, int]) -> None:
        self.best = np.full(shape, -np.inf, np.float32)
        self.index = np.full(shape, -1, np.int32)
        self.left = np.full(shape, -1.0, np.float32)
        self.right = np.full(shape, -1.0, np.float32)
        self.previous = np.full(shape, -1.0, np.float32)
        self.count = 0

    def update(self, score: np.ndarray) -> None:
        i = self.count
        np.copyto(self.right, score, where=self.index == i - 1)
        better = score > self.best
        np.copyto(self.left, self.previous, where=better)
        np.copyto(self.index, i, where=better)
        np.copyto(self.best, score, where=better)
        self.previous = score
        self.count += 1

    def position(self) -> np.ndarray:
        """Winning index plus the parabola's offset, in [-0.5, 0.5]."""
        curvature = self.left - 2 * self.best + self.right
        with np.errstate(divide="ignore", invalid="ignore"):
            offset = np.where(curvature < 0, 0.5 * (self.left - self.right) / curvature, 0.0)
        return self.index + np.clip(np.nan_to_num(offset), -0.5, 0.5)

    def interior(self) -> np.ndarray:
        return (self.index > 0) & (self.index < self.count - 1)


def warp_by_depth(
    ref: View, src: View, src_gray: np.ndarray, rays: np.ndarray, depth: np.ndarray, margin_px: int
) -> tuple[np.ndarray, np.ndarray]:
    """The source image resampled at the projections of the reference pixels at per-pixel
    `depth` (rays: reference camera rays with unit z), and where it covers the window."""
    R, t = relative_pose(ref, src)
    cam = np.einsum("ij,hwj->hwi", R, rays * depth[..., None]) + t
    z = np.maximum(cam[..., 2], 1e-12)
    map_x = (src.K[0, 0] * cam[..., 0] / z + src.K[0, 2]).astype(np.float32)
    map_y = (src.K[1, 1] * cam[..., 1] / z + src.K[1, 2]).astype(np.float32)
    warped = cv2.remap(src_gray, map_x, map_y, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT,
                       borderValue=0.0)
    covered = (
        (cam[..., 2] > 0) & (map_x >= margin_px) & (map_x <= src.width - 1 - margin_px)
        & (map_y >= margin_px) & (map_y <= src.height - 1 - margin_px)
    )
    return warped, covered


def sweep_depth_map(
    ref: View, sources: list[View], near: np.ndarray, far: np.ndarray, p: SweepParams
) -> DepthMap:
    """Depth map of `ref` from `sources` over the pixels whose rays cross the region, at depths
    between the nearest and farthest depth at which any ray is inside it (`near`/`far`: per-pixel
    entry and exit depths, NaN where a ray misses). A per-pixel range would be tighter but would
    force a wrong depth on pixels whose ray leaves the region sideways before it meets a surface.

    Then `refine_steps` hypotheses on each side of every pixel's depth, down to a quarter plane
    apart, are scored with the source sampled at per-pixel depths (so windows follow the coarse
    surface rather than a fronto-parallel plane), and a parabola refines the best of them."""
    start = time.perf_counter()
    depth_full = np.zeros((ref.height, ref.width), np.float32)
    score_full = np.full((ref.height, ref.width), -1.0, np.float32)
    roi = roi_of(near, p.window_radius_px)
    if roi is None or not sources:
        return DepthMap(depth_full, score_full, 0, (0, 0, 0, 0), time.perf_counter() - start)
    x0, y0, x1, y1 = roi
    w, h = x1 - x0, y1 - y0
    inv_depths = inverse_depth_planes(
        ref, sources, roi, float(np.nanmin(near)), float(np.nanmax(far)), p
    )
    windows = ReferenceWindows.of(ref.gray()[y0:y1, x0:x1], p)
    src_grays = [s.gray() for s in sources]
    k = min(p.top_k_sources, len(sources))

    sweep = RunningBest((h, w))
    for inv_depth in inv_depths:
        nccs = []
        for src, src_gray in zip(sources, src_grays):
            H = plane_homography(ref, src, 1.0 / inv_depth, (x0, y0))
            warped = cv2.warpPerspective(
                src_gray, H, (w, h), flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP,
                borderMode=cv2.BORDER_CONSTANT, borderValue=0.0,
            )
            nccs.append(windows.ncc(warped, source_coverage(H, src, (w, h), p.window_radius_px) > 0))
        sweep.update(top_k_mean(nccs, k, (h, w)))
    step = inv_depths[1] - inv_depths[0]
    inv = inv_depths[0] + sweep.position() * step
    valid = (sweep.best >= p.min_ncc) & sweep.interior() & windows.textured
    best = sweep.best

    if p.refine_steps > 0:
        v, u = np.mgrid[y0:y1, x0:x1].astype(np.float64)
        rays = np.stack([(u - ref.K[0, 2]) / ref.K[0, 0], (v - ref.K[1, 2]) / ref.K[1, 1],
                         np.ones_like(u)], axis=-1)
        refine = RunningBest((h, w))
        offsets = np.linspace(-1.0, 1.0, 2 * p.refine_steps + 1) * step
        centre = np.where(valid, inv, inv_depths[len(inv_depths) // 2])
        for offset in offsets:
            depth = 1.0 / np.maximum(centre + offset, 1e-12)
            nccs = [windows.ncc(*warp_by_depth(ref, src, g, rays, depth, p.window_radius_px))
                    for src, g in zip(sources, src_grays)]
            refine.update(top_k_mean(nccs, k, (h, w)))
        inv = centre + offsets[0] + refine.position() * (offsets[1] - offsets[0])
        best = refine.best
        valid &= best >= p.min_ncc

    depth_full[y0:y1, x0:x1] = np.where(valid, 1.0 / inv, 0.0)
    score_full[y0:y1, x0:x1] = np.where(valid, best, -1.0)
    return DepthMap(depth_full, score_full, len(inv_depths), roi, time.perf_counter() - start)
