"""Physical scale of an SfM model from depth-sensor ratios: the peak of a Gaussian KDE.

Each usable sparse point seen by the depth camera gives a ratio k_i = s_i / d_i (SfM units per mm:
its depth in the SfM camera frame over the sensor depth at its pixel). Good points cluster tightly
around the true k; bad ones (mismatched depth, edges, wrong matches) scatter widely, and often to
one side. The mode of the ratio distribution follows the good points alone, where a mean follows
the outliers and a median is pulled by lopsided ones: we take the peak
of a Gaussian kernel density estimate whose bandwidth is chosen by likelihood cross-validation over
a grid relative to the data's robust spread, locate that peak with a bounded scalar optimisation,
and bootstrap it for a confidence interval. The model is scaled by mm_per_sfm_unit = 1 / k.

Functions here take arrays and a settings object and return frozen dataclasses; they know nothing
of files or Snakemake.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.optimize import minimize_scalar
from scipy.signal import fftconvolve, find_peaks

from cereal3d.errors import InputError

# Grid spacing of the binned density, in bandwidths: fine enough that the best grid point is
# within an eighth of a bandwidth of the true peak before the exact refinement.
_GRID_STEPS_PER_BANDWIDTH = 8
# The Gaussian kernel is sampled to this many bandwidths either side (beyond: < 1e-7 of its peak).
_KERNEL_HALF_WIDTH_BANDWIDTHS = 6
# The binned grid ignores this share of the ratios at either end, and has at most this many points.
_TAIL_QUANTILE = 0.001
_MAX_GRID = 2**16
# Bootstrap resamples are binned this many at a time (memory: chunk x grid points).
_BOOTSTRAP_CHUNK = 50
# Normalises the median absolute deviation to a standard deviation for Gaussian data.
_MAD_TO_SIGMA = 1.4826


@dataclass(frozen=True)
class KdeSettings:
    """How the KDE peak, its bandwidth and its CI are found (built from config `scale`)."""

    min_points: int
    bandwidth_factors: tuple[float, ...]  # bandwidth grid, in multiples of the robust spread
    cv_folds: int
    cv_background_weight: float  # weight of the uniform background in the CV likelihood
    n_bootstrap: int
    ci_level: float
    seed: int
    max_ci_width_rel: float  # flag when (CI high - CI low) / scale exceeds this
    bimodal_min_prominence_rel: float  # a second KDE peak this prominent (vs the main) flags
    max_frame_disagreement_rel: float  # flag when a frame's scale differs from the pooled by more

    @classmethod
    def from_config(cls, cfg: Mapping[str, Any]) -> KdeSettings:
        grid = cfg["bandwidth_grid"]
        factors = np.geomspace(grid["min_factor"], grid["max_factor"], grid["n"])
        return cls(
            min_points=int(cfg["min_points"]),
            bandwidth_factors=tuple(float(f) for f in factors),
            cv_folds=int(cfg["cv_folds"]),
            cv_background_weight=float(cfg["cv_background_weight"]),
            n_bootstrap=int(cfg["bootstrap"]["n"]),
            ci_level=float(cfg["bootstrap"]["ci_level"]),
            seed=int(cfg["bootstrap"]["seed"]),
            max_ci_width_rel=float(cfg["flags"]["max_ci_width_rel"]),
            bimodal_min_prominence_rel=float(cfg["flags"]["bimodal_min_prominence_rel"]),
            max_frame_disagreement_rel=float(cfg["flags"]["max_frame_disagreement_rel"]),
        )


@dataclass(frozen=True)
class ScaleEstimate:
    """The scale of one set of ratios: the KDE peak, its bootstrap CI and quality flags.

    `sfm_units_per_mm` is the ratio peak k; `mm_per_sfm_unit` = 1 / k is what scales the model.
    The CI bounds are of mm_per_sfm_unit (the bootstrap percentiles of k, inverted).
    """

    sfm_units_per_mm: float
    mm_per_sfm_unit: float
    ci_low_mm_per_sfm_unit: float
    ci_high_mm_per_sfm_unit: float
    ci_level: float
    bandwidth_sfm_units_per_mm: float
    bandwidth_at_grid_edge: bool
    n_used: int
    flags: tuple[str, ...]

    @property
    def ci_width_rel(self) -> float:
        return (self.ci_high_mm_per_sfm_unit - self.ci_low_mm_per_sfm_unit) / self.mm_per_sfm_unit


@dataclass(frozen=True)
class FrameScale:
    """One depth frame's own estimate (None when it has too few usable points)."""

    frame: str
    n_used: int
    estimate: ScaleEstimate | None
    note: str  # why there is no estimate, or ""


@dataclass(frozen=True)
class PooledScale:
    """The sample's scale: pooled over all depth frames, with each frame's own value beside it."""

    pooled: ScaleEstimate
    frames: tuple[FrameScale, ...]
    max_frame_deviation_rel: float  # largest |frame - pooled| / pooled over frames with estimates
    flags: tuple[str, ...]  # the pooled estimate's flags plus frame disagreement


def robust_spread(ratios: np.ndarray) -> float:
    """The normalised MAD of the ratios (a standard deviation for the inliers, despite outliers)."""
    median = float(np.median(ratios))
    spread = _MAD_TO_SIGMA * float(np.median(np.abs(ratios - median)))
    if spread > 0:
        return spread
    # More than half the ratios identical: fall back to a tiny spread relative to the value.
    return 1e-6 * abs(median)


def cv_bandwidth(ratios: np.ndarray, settings: KdeSettings) -> tuple[float, bool]:
    """Bandwidth by likelihood cross-validation: the one that maximises the held-out
    log-likelihood over K folds.

    The grid is `settings.bandwidth_factors` times the robust spread, so it follows the data
    whatever its units. Each held-out ratio is scored under the training KDE mixed with a small
    uniform background over the data's range (weight `settings.cv_background_weight`), so that a
    few isolated gross outliers, which no bandwidth explains, cannot drag the bandwidth up. The
    KDEs are binned (O(G log G) per fold), which keeps this fast for thousands of ratios where an
    exact O(n^2) search (scikit-learn's GridSearchCV over KernelDensity) takes seconds to minutes.
    Returns the bandwidth and whether it sits at an end of the grid (the grid did not bracket
    the optimum).
    """
    grid = robust_spread(ratios) * np.asarray(settings.bandwidth_factors)
    fold = np.random.default_rng(settings.seed).permutation(len(ratios)) % settings.cv_folds
    training = (fold[None, :] != np.arange(settings.cv_folds)[:, None]).astype(float)
    background = settings.cv_background_weight / max(float(np.ptp(ratios)), grid[0])
    scores = []
    for bandwidth in grid:
        binned = _BinnedKde.build(ratios, bandwidth)
        at_ratios = binned.interpolate(binned.density(training))  # (folds, n)
        held_out = at_ratios[fold, np.arange(len(ratios))]  # each ratio under its own fold's KDE
        mixed = (1 - settings.cv_background_weight) * np.maximum(held_out, 0) + background
        scores.append(float(np.log(mixed).sum()))
    best = int(np.argmax(scores))
    return float(grid[best]), best in (0, len(grid) - 1)


@dataclass(frozen=True, eq=False)
class _BinnedKde:
    """The KDE on a regular grid by linear binning and FFT convolution (O(G log G)).

    The grid spans the ratios bar the extreme 0.1 % tails on either side (too sparse to hold the
    peak; they still count in the normalisation), so that a few wild outliers cannot blow up its
    size; it is coarsened beyond _MAX_GRID points.
    """

    origin: float
    step: float
    inside: np.ndarray  # per ratio: binned (within the grid)
    left_bin: np.ndarray  # per ratio: index of the grid point at or left of it (0 if outside)
    right_weight: np.ndarray  # per ratio: share of its mass given to the right neighbour
    kernel: np.ndarray
    n_grid: int

    @classmethod
    def build(cls, ratios: np.ndarray, bandwidth: float) -> _BinnedKde:
        pad = _KERNEL_HALF_WIDTH_BANDWIDTHS * bandwidth
        low, high = np.quantile(ratios, [_TAIL_QUANTILE, 1 - _TAIL_QUANTILE])
        low, high = float(low) - pad, float(high) + pad
        step = max(bandwidth / _GRID_STEPS_PER_BANDWIDTH, (high - low) / _MAX_GRID)
        n_grid = int(np.ceil((high - low) / step)) + 2
        position = (ratios - low) / step
        inside = (position >= 0) & (position < n_grid - 1)
        left = np.where(inside, np.floor(position), 0).astype(np.int64)
        half = int(np.ceil(pad / step))
        kernel = np.exp(-0.5 * (np.arange(-half, half + 1) * step / bandwidth) ** 2)
        kernel /= np.sqrt(2 * np.pi) * bandwidth
        right = np.where(inside, position - left, 0.0)
        return cls(low, step, inside, left, right, kernel, n_grid)

    def density(self, weights: np.ndarray) -> np.ndarray:
        """Densities on the grid (m, G) for rows of per-ratio weights (m, n): ones for the
        sample, fold masks for cross-validation, counts for bootstrap resamples."""
        weights = np.atleast_2d(weights)
        rows = np.arange(len(weights))[:, None] * self.n_grid
        binned = weights * self.inside
        mass = np.bincount(
            np.concatenate([(rows + self.left_bin).ravel(), (rows + self.left_bin + 1).ravel()]),
            np.concatenate(
                [(binned * (1 - self.right_weight)).ravel(), (binned * self.right_weight).ravel()]
            ),
            len(weights) * self.n_grid,
        ).reshape(len(weights), self.n_grid)
        mass /= weights.sum(axis=1, keepdims=True)
        return fftconvolve(mass, self.kernel[None, :], mode="same", axes=1)

    def interpolate(self, density: np.ndarray) -> np.ndarray:
        """The gridded densities (m, G) read back at each ratio (m, n); 0 outside the grid."""
        left = density[:, self.left_bin]
        right = density[:, self.left_bin + 1]
        return np.where(
            self.inside, (1 - self.right_weight) * left + self.right_weight * right, 0.0
        )

    def x(self, index: np.ndarray | float) -> np.ndarray | float:
        return self.origin + self.step * index


def _parabolic_peaks(density: np.ndarray, binned: _BinnedKde) -> np.ndarray:
    """Per row of densities (m, G): the grid maximum refined by a parabola through it and its
    neighbours."""
    i = np.clip(np.argmax(density, axis=1), 1, density.shape[1] - 2)
    rows = np.arange(len(density))
    left, mid, right = density[rows, i - 1], density[rows, i], density[rows, i + 1]
    curvature = left - 2 * mid + right
    with np.errstate(divide="ignore", invalid="ignore"):
        shift = np.where(curvature < 0, 0.5 * (left - right) / curvature, 0.0)
    return binned.x(i + shift)


def bootstrap_peaks(ratios: np.ndarray, binned: _BinnedKde, settings: KdeSettings) -> np.ndarray:
    """KDE peaks of `settings.n_bootstrap` resamples (seeded), bandwidth fixed at the sample's."""
    rng = np.random.default_rng(settings.seed)
    n = len(ratios)
    peaks = []
    for start in range(0, settings.n_bootstrap, _BOOTSTRAP_CHUNK):
        m = min(_BOOTSTRAP_CHUNK, settings.n_bootstrap - start)
        draws = rng.integers(0, n, (m, n)) + np.arange(m)[:, None] * n
        counts = np.bincount(draws.ravel(), minlength=m * n).reshape(m, n).astype(float)
        peaks.append(_parabolic_peaks(binned.density(counts), binned))
    return np.concatenate(peaks)


def kde_density(ratios: np.ndarray, bandwidth: float, x: np.ndarray) -> np.ndarray:
    """The exact Gaussian KDE of the ratios at points x."""
    x = np.atleast_1d(np.asarray(x, dtype=float))
    z = (x[:, None] - ratios[None, :]) / bandwidth
    return np.exp(-0.5 * z**2).sum(axis=1) / (len(ratios) * bandwidth * np.sqrt(2 * np.pi))


def kde_peak(ratios: np.ndarray, bandwidth: float, start: float) -> float:
    """Exact KDE maximum near `start` by bounded scalar optimisation within one bandwidth."""
    result = minimize_scalar(
        lambda x: -kde_density(ratios, bandwidth, x)[0],
        bounds=(start - bandwidth, start + bandwidth),
        method="bounded",
        options={"xatol": 1e-6 * bandwidth},
    )
    return float(result.x)


def is_bimodal(density: np.ndarray, min_prominence_rel: float) -> bool:
    """True when the KDE has a second peak at least `min_prominence_rel` as prominent as the
    main peak is high: two clusters of ratios (two surfaces, or a mis-registered frame)."""
    peaks, _ = find_peaks(density, prominence=min_prominence_rel * density.max())
    return len(peaks) > 1


def estimate_scale(ratios: np.ndarray, settings: KdeSettings, what: str) -> ScaleEstimate:
    """Scale from ratios k_i = SfM depth / sensor depth (SfM units per mm).

    `what` names the sample or frame in errors. Raises InputError when too few ratios remain.
    """
    ratios = np.asarray(ratios, dtype=float)
    ratios = ratios[np.isfinite(ratios) & (ratios > 0)]
    if len(ratios) < settings.min_points:
        raise InputError(
            what,
            f"only {len(ratios)} sparse points have a usable sensor depth, "
            f"{settings.min_points} are needed for a scale",
            "capture the depth frame closer to the marker wall and tiller, with more overlap "
            "with the phone images, or lower scale.min_points",
        )
    bandwidth, at_edge = cv_bandwidth(ratios, settings)
    binned = _BinnedKde.build(ratios, bandwidth)
    density = binned.density(np.ones_like(ratios))
    peak = kde_peak(ratios, bandwidth, float(_parabolic_peaks(density, binned)[0]))
    tail = 50 * (1 - settings.ci_level)
    k_low, k_high = np.percentile(bootstrap_peaks(ratios, binned, settings), [tail, 100 - tail])

    flags = []
    mm_per_sfm_unit = 1 / peak
    ci_low, ci_high = 1 / k_high, 1 / k_low
    if (ci_high - ci_low) / mm_per_sfm_unit > settings.max_ci_width_rel:
        flags.append("ci_too_wide")
    if is_bimodal(density[0], settings.bimodal_min_prominence_rel):
        flags.append("bimodal")
    if at_edge:
        flags.append("bandwidth_at_grid_edge")
    return ScaleEstimate(
        sfm_units_per_mm=peak,
        mm_per_sfm_unit=mm_per_sfm_unit,
        ci_low_mm_per_sfm_unit=float(ci_low),
        ci_high_mm_per_sfm_unit=float(ci_high),
        ci_level=settings.ci_level,
        bandwidth_sfm_units_per_mm=bandwidth,
        bandwidth_at_grid_edge=at_edge,
        n_used=len(ratios),
        flags=tuple(flags),
    )


def pool_frames(
    ratios_by_frame: Mapping[str, np.ndarray], settings: KdeSettings, sample: str
) -> PooledScale:
    """Per-frame scales, their agreement, and the estimate from all frames' ratios pooled.

    A frame with too few usable points gets no estimate of its own (its points still join the
    pool); the pool itself must have enough, or InputError.
    """
    frames: list[FrameScale] = []
    for frame, ratios in ratios_by_frame.items():
        if len(ratios) < settings.min_points:
            note = f"{len(ratios)} usable points (< scale.min_points = {settings.min_points})"
            frames.append(FrameScale(frame, len(ratios), None, note))
            continue
        estimate = estimate_scale(ratios, settings, f"sample {sample}, depth frame {frame}")
        frames.append(FrameScale(frame, len(ratios), estimate, ""))
    if len(frames) == 1 and frames[0].estimate is not None:
        pooled = frames[0].estimate
    else:
        pooled_ratios = np.concatenate([np.asarray(r, float) for r in ratios_by_frame.values()])
        pooled = estimate_scale(
            pooled_ratios, settings, f"sample {sample} (depth frames {', '.join(ratios_by_frame)})"
        )
    deviations = [
        abs(f.estimate.mm_per_sfm_unit - pooled.mm_per_sfm_unit) / pooled.mm_per_sfm_unit
        for f in frames
        if f.estimate is not None
    ]
    max_deviation = max(deviations, default=0.0)
    flags = list(pooled.flags)
    if max_deviation > settings.max_frame_disagreement_rel:
        flags.append("frames_disagree")
    return PooledScale(pooled, tuple(frames), max_deviation, tuple(flags))
