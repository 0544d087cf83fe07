"""The full chain on the small synthetic capture: photos -> SfM -> CPU dense -> scale -> traits.

The shared `small_sfm` run (ingest and SfM with config/config.yaml) goes on through the CPU dense
backend, the depth-frame scale and the automatic tiller measurement, each with the default config,
as the workflow's rules run them; only the checks read the truth. The traits this chain measures
within issue 6's must-tolerances are asserted; those it does not yet reach on this small capture
(panicle and first internode lengths: +14 % and -7 % on this release) are measured and reported
in the issues' notes, not asserted here.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial import cKDTree

from cereal3d.dense.cpu import CpuParams, run_cpu_mvs
from cereal3d.dense.views import load_views
from cereal3d.io import read_json
from cereal3d.tiller.landmarks import traits_from_landmarks
from cereal3d.scale.outputs import measure_scale, scale_summary
from cereal3d.tiller import TillerParams, measure_sample
from cereal3d.evaluation.dense import (
    DenseAccuracy, capture_dense_accuracy, sample_polyline, stem_centreline_mm, to_truth_frame,
)
from fixtures.defaults import default_config

ROOT = Path(__file__).resolve().parents[2]
CONFIG = default_config()


@dataclasses.dataclass(frozen=True)
class ChainRun:
    accuracy: DenseAccuracy
    tiller_mm: np.ndarray  # the isolated tiller's points, in the truth frame
    stem_axis_mm: np.ndarray  # the true stem axis, sampled every mm
    traits: dict[str, float | None]  # measured
    flags: dict[str, list[str]]  # each measured trait's QC flags
    true_traits: dict[str, float]


@pytest.fixture(scope="module")
def chain(small_sfm, small_capture: Path) -> ChainRun:
    reconstruction = small_sfm.result.reconstruction
    params = CpuParams.from_config(CONFIG["dense"]["cpu"])
    views = load_views(reconstruction, small_sfm.staging, params.max_image_size_px)
    cloud = run_cpu_mvs(reconstruction, views, params, threads=2).cloud
    mm_per_unit = scale_summary(measure_scale(reconstruction, small_sfm.manifest["depth_frames"],
                                              CONFIG["scale"], "T01"))["mm_per_sfm_unit"]
    result = measure_sample(cloud.xyz * mm_per_unit, cloud.rgb / 255.0, None, set(),
                            TillerParams.from_config(CONFIG["tiller"]["auto"]), "sample T01")
    truth = small_capture / "truth"
    landmarks = read_json(truth / "landmarks.json")
    return ChainRun(
        accuracy=capture_dense_accuracy(cloud.xyz, reconstruction, truth),
        tiller_mm=to_truth_frame(result.auto.points_mm / mm_per_unit, reconstruction, truth),
        stem_axis_mm=sample_polyline(stem_centreline_mm(landmarks), 1.0),
        traits={name: trait.value for name, trait in result.traits.items()},
        flags={name: list(trait.flags) for name, trait in result.traits.items()},
        true_traits=traits_from_landmarks({k: np.asarray(v) for k, v in landmarks.items()}),
    )


@pytest.mark.slow
def test_chain_dense_cloud_covers_the_whole_stem_within_2mm(chain):
    """Issue 4's coverage target, on the stem's surface (cereal3d.evaluation.dense says why)."""
    assert chain.accuracy.surface_fraction_within >= 0.95, chain.accuracy


@pytest.mark.slow
def test_chain_isolates_the_tiller_as_one_structure_holding_the_whole_stem(chain):
    """Issue 6: the wall, the clamp and pole and the strays go, the tiller stays whole."""
    gap, _ = cKDTree(chain.tiller_mm).query(chain.stem_axis_mm)
    assert np.mean(gap <= 5.0) >= 0.95


@pytest.mark.slow
@pytest.mark.parametrize("trait, tolerance", [("tiller_length_cm", 0.024), ("flag_leaf_length_cm", 0.03),
                                              ("stem_length_cm", 0.03)])
def test_chain_measures_tiller_flag_leaf_and_stem_length_within_issue_6s_tolerance(chain, trait, tolerance):
    assert chain.traits[trait] == pytest.approx(chain.true_traits[trait], rel=tolerance)


@pytest.mark.slow
@pytest.mark.parametrize("trait", ["flag_leaf_angle_deg", "second_leaf_angle_deg", "third_leaf_angle_deg"])
def test_chain_measures_the_leaf_angles_within_5_degrees(chain, trait):
    """Within 5 degrees, or left empty with the reason flagged: on this small capture the third
    leaf is not found on every run (the CPU dense cloud varies with thread timing), and a leaf not
    found must never give a value."""
    if chain.traits[trait] is None:
        assert chain.flags[trait], f"{trait} empty without a flag"
    else:
        assert chain.traits[trait] == pytest.approx(chain.true_traits[trait], abs=5.0)
