"""One sample's scale from its SfM model and depth frames, and what the scale rule writes about it:
the scale.json summary and the kde.png figure."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pycolmap  # noqa: E402

from cereal3d.plotting import save_figure  # noqa: E402
from cereal3d.scale.estimate import (
    KdeSettings,
    PooledScale,
    ScaleEstimate,
    kde_density,
    pool_frames,
)  # noqa: E402
from cereal3d.scale.plausibility import SceneSize, scene_extent  # noqa: E402
from cereal3d.scale.samples import (  # noqa: E402
    REJECTION_REASONS,
    DepthFramePoints,
    SampleSettings,
    collect_depth_points,
)

METHOD = (
    "peak of a Gaussian KDE of k_i = SfM depth / sensor depth over the sparse points seen by the "
    "depth frames; bandwidth by likelihood cross-validation; CI by bootstrap (percentile, fixed "
    "bandwidth); mm_per_sfm_unit = 1 / k"
)


@dataclass(frozen=True, eq=False)
class SampleScale:
    """Everything measured for one sample's scale."""

    sample: str
    frames: tuple[DepthFramePoints, ...]
    unregistered: tuple[str, ...]
    scale: PooledScale
    scene_extent_mm: float  # the scaled sparse model's size, checked for plausibility
    size_flags: tuple[str, ...]

    @property
    def flags(self) -> tuple[str, ...]:
        """Every flag of the sample's scale: the estimate's and the model-size check's."""
        return (*self.scale.flags, *self.size_flags)


def measure_scale(
    reconstruction: pycolmap.Reconstruction,
    depth_frames: Sequence[Mapping[str, Any]],
    cfg: Mapping[str, Any],
    sample: str,
) -> SampleScale:
    """Depth pairs of every registered depth frame -> per-frame and pooled KDE-peak scales, and
    the scaled model's size against the range plausible for a tiller scene."""
    frames, unregistered = collect_depth_points(
        reconstruction, depth_frames, SampleSettings.from_config(cfg), sample
    )
    ratios = {f.frame: f.sfm_units_per_mm for f in frames}
    pooled = pool_frames(ratios, KdeSettings.from_config(cfg), sample)
    xyz = np.array([point.xyz for point in reconstruction.points3D.values()])
    extent_mm = scene_extent(xyz) * pooled.pooled.mm_per_sfm_unit
    size = SceneSize.from_config(cfg)
    return SampleScale(sample, tuple(frames), tuple(unregistered), pooled, extent_mm,
                       size.flags(extent_mm))


def _estimate_entry(estimate: ScaleEstimate | None) -> dict[str, Any]:
    if estimate is None:
        return {
            "mm_per_sfm_unit": None,
            "ci_low_mm_per_sfm_unit": None,
            "ci_high_mm_per_sfm_unit": None,
            "bandwidth_sfm_units_per_mm": None,
            "flags": [],
        }
    return {
        "mm_per_sfm_unit": estimate.mm_per_sfm_unit,
        "ci_low_mm_per_sfm_unit": estimate.ci_low_mm_per_sfm_unit,
        "ci_high_mm_per_sfm_unit": estimate.ci_high_mm_per_sfm_unit,
        "bandwidth_sfm_units_per_mm": estimate.bandwidth_sfm_units_per_mm,
        "flags": list(estimate.flags),
    }


def scale_summary(result: SampleScale) -> dict[str, Any]:
    """The scale.json content: the pooled scale with its CI and flags, counts, and each frame."""
    pooled = result.scale.pooled
    by_frame = {f.frame: f for f in result.scale.frames}
    rejected = {r: sum(f.rejected[r] for f in result.frames) for r in REJECTION_REASONS}
    return {
        "sample": result.sample,
        "mm_per_sfm_unit": pooled.mm_per_sfm_unit,
        "sfm_units_per_mm": pooled.sfm_units_per_mm,
        "ci": {
            "level": pooled.ci_level,
            "low_mm_per_sfm_unit": pooled.ci_low_mm_per_sfm_unit,
            "high_mm_per_sfm_unit": pooled.ci_high_mm_per_sfm_unit,
            "width_rel": pooled.ci_width_rel,
        },
        "bandwidth_sfm_units_per_mm": pooled.bandwidth_sfm_units_per_mm,
        "bandwidth_at_grid_edge": pooled.bandwidth_at_grid_edge,
        "n_observed": sum(f.n_observed for f in result.frames),
        "n_used": pooled.n_used,
        "n_rejected": rejected,
        "flags": list(result.flags),
        "scene_extent_mm": result.scene_extent_mm,
        "max_frame_deviation_rel": result.scale.max_frame_deviation_rel,
        "frames": [
            {
                "frame": f.frame,
                "image_name": f.image_name,
                "depth": f.depth_path,
                "n_observed": f.n_observed,
                "n_used": len(f.sfm_depth),
                "n_rejected": dict(f.rejected),
                **_estimate_entry(by_frame[f.frame].estimate),
                "note": by_frame[f.frame].note,
            }
            for f in result.frames
        ],
        "unregistered_depth_frames": list(result.unregistered),
        "method": METHOD,
    }


def plot_scale(result: SampleScale, path: str | Path) -> None:
    """Left: SfM depth against sensor depth with the fitted ratio; right: the KDE of the ratios
    with its peak and CI."""
    pooled = result.scale.pooled
    ratios = np.concatenate([f.sfm_units_per_mm for f in result.frames])
    figure, (left, right) = plt.subplots(1, 2, figsize=(11, 4.5), constrained_layout=True)
    for frame in result.frames:
        left.scatter(frame.sensor_depth_mm, frame.sfm_depth, s=4, alpha=0.5, label=frame.frame)
    sensor = np.concatenate([f.sensor_depth_mm for f in result.frames])
    margin = 0.05 * max(float(np.ptp(sensor)), float(sensor.mean()) * 0.01)
    line = np.array([sensor.min() - margin, sensor.max() + margin])
    left.plot(
        line,
        pooled.sfm_units_per_mm * line,
        "k-",
        lw=1,
        label=f"SfM = sensor / {pooled.mm_per_sfm_unit:.4g} mm per unit",
    )
    left.set_xlabel("sensor depth d (mm)")
    left.set_ylabel("SfM depth s (SfM units)")
    left.set_title(f"sample {result.sample}: {pooled.n_used} sparse points used")
    left.legend(loc="upper left", fontsize=8)

    k = pooled.sfm_units_per_mm
    half_width = max(
        12 * pooled.bandwidth_sfm_units_per_mm, 2 * float(np.ptp(np.percentile(ratios, [25, 75])))
    )
    xs = np.linspace(k - half_width, k + half_width, 600)
    shown = ratios[(ratios > xs[0]) & (ratios < xs[-1])]
    right.hist(shown, bins=60, density=True, color="0.85", label="ratios k = s / d")
    right.plot(
        xs,
        kde_density(ratios, pooled.bandwidth_sfm_units_per_mm, xs)
        * len(ratios)
        / max(len(shown), 1),
        "C0-",
        label=f"KDE, CV bandwidth {pooled.bandwidth_sfm_units_per_mm:.3g}",
    )
    ci = (1 / pooled.ci_high_mm_per_sfm_unit, 1 / pooled.ci_low_mm_per_sfm_unit)
    right.axvspan(*ci, color="C1", alpha=0.3, label=f"{pooled.ci_level:.0%} bootstrap CI")
    right.axvline(k, color="C1", lw=1.5, label=f"peak k = {k:.5g} SfM units / mm")
    right.set_xlabel("k = SfM depth / sensor depth (SfM units per mm)")
    right.set_ylabel("density (ratios shown)")
    flags = ", ".join(result.flags) or "none"
    right.set_title(
        f"{pooled.mm_per_sfm_unit:.4g} mm per SfM unit "
        f"(CI width {pooled.ci_width_rel:.2%}); flags: {flags}",
        fontsize=9,
    )
    right.legend(fontsize=8)
    save_figure(figure, path, fit="none")


NO_DEPTH_NOTE = "no depth frame: model left in SfM units"


def unscaled_summary(sample: str) -> dict[str, Any]:
    """The scale.json of a capture without depth frames: no scale, and a note saying so.

    Without a depth frame nothing in the capture fixes the size: the SfM model's unit is
    arbitrary, so no mm figure may be derived from it (the model rule refuses such a sample).
    """
    return {
        "sample": sample,
        "mm_per_sfm_unit": None,
        "sfm_units_per_mm": None,
        "ci": None,
        "model_units": "sfm",
        "skipped": True,
        "note": NO_DEPTH_NOTE,
        "flags": ["no_depth_frame"],
        "frames": [],
        "method": METHOD,
    }


def plot_unscaled(sample: str, path: str | Path) -> None:
    """The kde.png of a sample without depth frames: the note instead of a KDE."""
    figure = plt.figure(figsize=(6, 2))
    figure.text(0.5, 0.5, f"sample {sample}: {NO_DEPTH_NOTE}", ha="center", va="center")
    save_figure(figure, path, fit="none")
