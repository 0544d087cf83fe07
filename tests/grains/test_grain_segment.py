"""Segmentation: the stage plane, every grain found and matched to its position whatever the scan's
pose, touching grains split, and missing, extra, cut or unplaceable grains reported, not renumbered."""

import numpy as np
import pytest

from cereal3d.errors import InputError
from cereal3d.grains.match import match_layout
from cereal3d.grains.measure import measure_scan
from fixtures.grain_scenes import default_params, grain_mesh, rice_like, small_layout, stage_scan, tilt

LAYOUT = small_layout()
PARAMS = default_params(mesh_azimuth=48, mesh_polar=32)


def _scene(positions, seed=0, **kwargs):
    rng = np.random.default_rng(seed)
    grains = {p: rice_like(rng) for p in positions}
    return stage_scan(grains, LAYOUT, depth_mm=1.0, seed=seed, **kwargs)


@pytest.fixture(scope="module")
def full_scan():
    points, truth = _scene(LAYOUT["position"])
    return tilt(points), truth


def test_every_grain_found_and_matched_on_a_turned_scan(full_scan):
    points, truth = full_scan
    result = measure_scan(points, LAYOUT, PARAMS, "S", fixture_depth_mm=1.0)
    assert (result.traits["flags"] == "").all(), result.traits["flags"].tolist()
    assert result.qc["n_clusters"] == len(LAYOUT) and result.qc["extra_objects"] == []
    merged = result.traits.merge(truth, on="position", suffixes=("", "_true"))
    error = (merged["l_mm"] / merged["l_mm_true"] - 1).abs()
    assert error.max() < 0.02  # each position holds its own grain (lengths differ by > 5 %)
    assert result.qc["plane_rms_mm"] < 0.05
    assert set(np.unique(result.point_labels)) == {0, *LAYOUT["position"]}


def test_layout_matching_recovers_turn_mirror_and_offset():
    sites = LAYOUT[["x_mm", "y_mm"]].to_numpy()
    angle = np.radians(127.0)
    turn = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    centres = (sites * [1, -1]) @ turn.T + [31.0, -7.0]
    order = np.random.default_rng(1).permutation(len(sites))
    match = match_layout(centres[order], LAYOUT, 6.0, "scan S")
    assert match.mirrored
    np.testing.assert_array_equal(match.position_of, LAYOUT["position"].to_numpy()[order])


def test_ambiguous_orientation_without_the_lone_grain_is_refused():
    sites = LAYOUT[["x_mm", "y_mm"]].to_numpy()[:-1]  # the lone grain missing
    with pytest.raises(InputError, match="orientation is ambiguous"):
        match_layout(sites + 3.0, LAYOUT, 6.0, "scan S")


def test_missing_grain_and_extra_object_are_reported_not_renumbered():
    points, _ = _scene([p for p in LAYOUT["position"] if p != 5], seed=2)
    stray = grain_mesh((1.5, 1.0, 3.0))
    extra, _ = stage_scan({1: stray}, LAYOUT, depth_mm=1.0, offsets={1: (10.0, 10.0)}, seed=3)
    points = np.vstack([points, extra[extra[:, 2] > 0.3]])
    result = measure_scan(points, LAYOUT, PARAMS, "S", fixture_depth_mm=1.0)
    flags = dict(zip(result.traits["position"], result.traits["flags"]))
    assert flags[5] == "missing" and np.isnan(result.traits.set_index("position").loc[5, "l_mm"])
    assert all(f == "" for p, f in flags.items() if p != 5)
    assert len(result.qc["extra_objects"]) == 1
    extra = result.qc["extra_objects"][0]
    assert extra["nearest_position"] in (1, 2, 7) and extra["distance_mm"] == pytest.approx(14.1, abs=1.0)


def test_touching_pair_is_split_into_its_two_grains():
    rng = np.random.default_rng(4)
    grains = {p: rice_like(rng) for p in LAYOUT["position"]}
    # positions 2 and 3 are 20 mm apart; moved 8.6 mm towards each other their sides touch
    points, truth = stage_scan(grains, LAYOUT, depth_mm=1.0, seed=4, offsets={2: (8.6, 0.0), 3: (-8.6, 0.0)})
    result = measure_scan(points, LAYOUT, PARAMS, "S", fixture_depth_mm=1.0)
    traits = result.traits.set_index("position")
    assert traits.loc[2, "flags"] == traits.loc[3, "flags"] == "split_from_touching"
    merged = traits.join(truth.set_index("position").add_suffix("_true"))
    # each part is one whole grain: its length within 8 % (the mixture's boundary shaves the contact)
    assert ((merged["l_mm"] / merged["l_mm_true"] - 1).abs() < 0.08).all()


def test_grain_cut_by_the_scan_edge_is_flagged_and_left_empty(full_scan):
    points, _ = _scene(LAYOUT["position"], seed=5)
    x_cut = LAYOUT.set_index("position").loc[3, "x_mm"] + 0.5  # through position 3 (right column)
    points = points[points[:, 0] < x_cut]
    result = measure_scan(points, LAYOUT, PARAMS, "S", fixture_depth_mm=1.0)
    traits = result.traits.set_index("position")
    assert "cut_by_edge" in traits.loc[3, "flags"] and np.isnan(traits.loc[3, "V_mm3"])
    assert "cut_by_edge" in traits.loc[6, "flags"]
    assert traits.drop([3, 6])["flags"].eq("").all()


def test_cloud_without_a_stage_plane_is_refused():
    rng = np.random.default_rng(6)
    points, _ = _scene(LAYOUT["position"], seed=6)
    grains_only = points[points[:, 2] > 0.3]
    blob = rng.normal(0, 20, (len(grains_only), 3))
    with pytest.raises(InputError, match="no stage plane"):
        measure_scan(np.vstack([grains_only, blob]), LAYOUT, PARAMS, "S", fixture_depth_mm=1.0)
