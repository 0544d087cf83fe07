"""Scale from the depth frame: the KDE-peak estimator, the depth pairs, the outputs and the demo."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pycolmap
import pytest
import yaml
from scipy.stats import norm

from cereal3d.errors import InputError
from cereal3d.scale import KdeSettings, estimate_scale, pool_frames
from cereal3d.scale_samples import SampleSettings, collect_depth_points

ROOT = Path(__file__).resolve().parents[1]
SCALE_CONFIG = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())["scale"]
KDE = KdeSettings.from_config(SCALE_CONFIG)
SAMPLING = SampleSettings.from_config(SCALE_CONFIG)
TRUE_K = 0.0123  # SfM units per mm in the synthetic sets


def gaussian_ratios(n: int, noise_rel: float, k: float = TRUE_K) -> np.ndarray:
    """n ratios whose relative noise has exactly a Gaussian shape (normal quantiles), so that a
    test measures the estimator, not the luck of one random draw."""
    return k * (1 + noise_rel * norm.ppf((np.arange(n) + 0.5) / n))


def with_gross_outliers(inliers: np.ndarray, share: float, seed: int) -> np.ndarray:
    """Add gross outliers (uniform over 0.3-3x the true ratio) so they are `share` of the set."""
    rng = np.random.default_rng(seed)
    n_out = round(len(inliers) * share / (1 - share))
    return rng.permutation(np.concatenate([inliers, TRUE_K * rng.uniform(0.3, 3.0, n_out)]))


# ---------------------------------------------------------------- estimator on synthetic ratios
def test_peak_within_0p1_percent_with_30_percent_outliers_and_2_percent_noise():
    ratios = with_gross_outliers(gaussian_ratios(2100, 0.02), 0.30, seed=1)
    estimate = estimate_scale(ratios, KDE, "synthetic")
    assert abs(estimate.sfm_units_per_mm / TRUE_K - 1) <= 0.001
    assert estimate.mm_per_sfm_unit == pytest.approx(1 / estimate.sfm_units_per_mm)
    assert "bimodal" not in estimate.flags


def test_bootstrap_ci_is_deterministic_and_brackets_the_peak():
    rng = np.random.default_rng(7)
    ratios = with_gross_outliers(TRUE_K * (1 + 0.005 * rng.standard_normal(800)), 0.2, seed=2)
    first, second = (estimate_scale(ratios, KDE, "synthetic") for _ in range(2))
    assert first == second
    assert first.ci_low_mm_per_sfm_unit < first.mm_per_sfm_unit < first.ci_high_mm_per_sfm_unit


def test_bootstrap_ci_covers_the_true_scale_in_most_draws():
    covered = 0
    for seed in range(20):
        rng = np.random.default_rng(100 + seed)
        inliers = TRUE_K * (1 + 0.005 * rng.standard_normal(300))
        estimate = estimate_scale(with_gross_outliers(inliers, 0.2, seed), KDE, "synthetic")
        covered += estimate.ci_low_mm_per_sfm_unit < 1 / TRUE_K < estimate.ci_high_mm_per_sfm_unit
    assert covered >= 16  # nominal 95 %: fewer than 16 of 20 has probability 0.3 %


def test_bandwidth_grid_follows_the_spread_of_the_data():
    ratios = with_gross_outliers(gaussian_ratios(1000, 0.01), 0.2, seed=3)
    small, large = estimate_scale(ratios, KDE, "a"), estimate_scale(1000 * ratios, KDE, "b")
    assert large.bandwidth_sfm_units_per_mm == pytest.approx(1000 * small.bandwidth_sfm_units_per_mm)
    assert large.sfm_units_per_mm == pytest.approx(1000 * small.sfm_units_per_mm, rel=1e-6)
    assert not small.bandwidth_at_grid_edge


def test_bimodal_ratio_set_is_flagged():
    near, far = gaussian_ratios(600, 0.005), gaussian_ratios(300, 0.01, k=1.5 * TRUE_K)
    estimate = estimate_scale(with_gross_outliers(np.concatenate([near, far]), 0.1, 4), KDE, "x")
    assert "bimodal" in estimate.flags


def test_wide_ci_is_flagged():
    rng = np.random.default_rng(5)
    estimate = estimate_scale(TRUE_K * (1 + 0.08 * rng.standard_normal(60)), KDE, "synthetic")
    assert estimate.ci_width_rel > KDE.max_ci_width_rel
    assert "ci_too_wide" in estimate.flags


def test_too_few_points_is_a_clear_error():
    with pytest.raises(InputError, match=r"sample D09.*only 12 sparse points.*min_points"):
        estimate_scale(gaussian_ratios(12, 0.01), KDE, "sample D09")


def test_frames_that_disagree_are_flagged_and_pooled():
    agree = {"frame_000": gaussian_ratios(400, 0.005), "frame_001": gaussian_ratios(300, 0.005)}
    pooled = pool_frames(agree, KDE, "D01")
    assert "frames_disagree" not in pooled.flags
    assert [f.frame for f in pooled.frames] == ["frame_000", "frame_001"]
    assert abs(pooled.pooled.sfm_units_per_mm / TRUE_K - 1) < 0.001

    disagree = {**agree, "frame_001": gaussian_ratios(300, 0.005, k=1.03 * TRUE_K)}
    pooled = pool_frames(disagree, KDE, "D01")
    assert "frames_disagree" in pooled.flags
    assert pooled.max_frame_deviation_rel > KDE.max_frame_disagreement_rel
