"""Automatic mode on MVS-like clouds of the simulator's scenes, landmarks mode on the true picks,
their combination per trait, and the traits table."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from cereal3d.io import write_tsv
from cereal3d.tiller.landmarks import TRAITS, read_picked_points, traits_from_landmarks
from cereal3d.tiller import measure_auto, measure_landmarks, measure_sample
from cereal3d.tiller.export import traits_table, write_traits_json
from fixtures.tiller_clouds import CloudNoise, simulated_scene_cloud
from conftest import small_capture_config
from fixtures.tiller_hand_built import CONFIG_AUTO, first_look_flags, tiller_params

LENGTHS = ("flag_leaf_length_cm", "panicle_length_cm", "first_internode_length_cm", "stem_length_cm")
ANGLES = ("flag_leaf_angle_deg", "second_leaf_angle_deg", "third_leaf_angle_deg")


@pytest.fixture(scope="module")
def simulated_clouds():
    """The small capture's tiller, rig and wall as thickened, holed, noisy clouds in random frames
    (three draws: the targets are RMS errors over samples, not per-sample maxima)."""
    settings = small_capture_config()
    return [simulated_scene_cloud(np.random.default_rng(seed), settings["traits"], settings["capture"])
            for seed in (2, 3, 4)]


@pytest.fixture(scope="module")
def simulated_cloud(simulated_clouds):
    return simulated_clouds[0]


@pytest.fixture(scope="module")
def simulated_results(simulated_clouds):
    # the demo rig holds 12 mm of stem in the clamp; the config's check against the slicing
    params = tiller_params(clamp_grip_mm=12.0, slicing_check_phases_mm=tuple(CONFIG_AUTO["slicing_check"]["slicing_check_phases_mm"]))
    return [measure_auto(c.points_mm, c.colors / 255.0, params, "simulated") for c in simulated_clouds]


@pytest.fixture(scope="module")
def simulated_result(simulated_results):
    return simulated_results[0]


def _errors(clouds, results, trait: str) -> np.ndarray:
    truth = np.array([traits_from_landmarks(c.landmarks)[trait] for c in clouds])
    measured = np.array([r.traits[trait].value for r in results], float)
    return measured - truth, truth


@pytest.mark.slow
def test_auto_tiller_length_rrmse_within_2p4_percent(simulated_clouds, simulated_results):
    err, truth = _errors(simulated_clouds, simulated_results, "tiller_length_cm")
    assert 100 * np.sqrt(np.mean(err**2)) / truth.mean() <= 2.4


@pytest.mark.slow
@pytest.mark.parametrize("trait", LENGTHS)
def test_auto_length_rrmse_within_3_percent(simulated_clouds, simulated_results, trait):
    err, truth = _errors(simulated_clouds, simulated_results, trait)
    assert 100 * np.sqrt(np.mean(err**2)) / truth.mean() <= 3.0


@pytest.mark.slow
@pytest.mark.parametrize("trait", ANGLES)
def test_auto_leaf_angle_mae_within_5_degrees(simulated_clouds, simulated_results, trait):
    err, _ = _errors(simulated_clouds, simulated_results, trait)
    assert np.mean(np.abs(err)) <= 5.0


def test_the_traits_do_not_hang_on_where_the_level_sets_are_cut(simulated_results):
    """measure_auto builds the skeleton with its 3 mm slices cut at 0 and at each of
    slicing_check_phases_mm, keeps every slicing's values in traits.json's qc and reports their
    consensus with its spread. On the simulated clouds every slicing's length stays within 1 % of
    the reported value and every angle within 1.5 degrees, so no trait is flagged
    slicing_unstable; and they are other skeletons: some values move, and the spread says by how
    much."""
    for result in simulated_results:
        readings = result.qc["values_per_slicing_phase_mm"]
        assert set(readings) == {"0", *(f"{p:g}" for p in CONFIG_AUTO["slicing_check"]["slicing_check_phases_mm"])}
        for name in LENGTHS + ("tiller_length_cm",):
            values = [reading[name] for reading in readings.values()]
            assert values == pytest.approx([result.traits[name].value] * len(values), rel=0.01), name
            assert result.traits[name].spread == pytest.approx(max(values) - min(values))
        for name in ANGLES:
            values = [reading[name] for reading in readings.values()]
            assert values == pytest.approx([result.traits[name].value] * len(values), abs=1.5), name
        assert any(trait.spread > 0 for trait in result.traits.values())
        assert not [name for name, trait in result.traits.items() if "slicing_unstable" in trait.flags]


def test_a_degraded_cloud_gives_flags_or_values_never_a_crash():
    """Sparse, very noisy, many holes, many outliers: every trait is a number or None with a flag."""
    settings = small_capture_config()
    noise = CloudNoise(density_per_mm2=0.3, noise_mm=0.8, thickening_mm=2.0, n_holes=40, hole_radius_mm=6.0,
                       outlier_fraction=0.05)
    cloud = simulated_scene_cloud(np.random.default_rng(9), settings["traits"], settings["capture"], noise)
    result = measure_auto(cloud.points_mm, cloud.colors / 255.0, tiller_params(clamp_grip_mm=12.0), "degraded")
    for name, trait in result.traits.items():
        assert trait.value is not None or trait.flags, name
        assert trait.value is None or np.isfinite(trait.value)


def test_a_cloud_cropped_to_the_tiller_is_measured_with_its_stem_base_from_shape(simulated_cloud):
    """A user may crop the model to the tiller in CloudCompare: no wall, clamp, frame or strays.
    The wall and the clamp are not found (qc), the stem base is the sparse end of the tiller,
    and the traits stay within 2 % and 2 degrees of the truth (within 1.0 % and 0.8 degrees on
    this draw and two others, as close as with the rig in the cloud); only the stem and tiller
    lengths, which start at the stem base, carry clamp_not_found."""
    rig = np.isin(simulated_cloud.organ, ["marker_wall", "floor", "clamp", "frame_bar", "frame_pole", "outlier"])
    result = measure_auto(simulated_cloud.points_mm[~rig], simulated_cloud.colors[~rig] / 255.0,
                          tiller_params(clamp_grip_mm=12.0), "cropped")
    assert {"wall_not_found", "clamp_not_found"} <= set(result.qc["isolation_flags"])
    truth = traits_from_landmarks(simulated_cloud.landmarks)
    for name in LENGTHS + ("tiller_length_cm",):
        assert result.traits[name].value == pytest.approx(truth[name], rel=0.02), name
    for name in ANGLES:
        assert result.traits[name].value == pytest.approx(truth[name], abs=2.0), name
    flagged = {name: trait.flags for name, trait in result.traits.items() if trait.flags}
    assert flagged == {"stem_length_cm": ("clamp_not_found",), "tiller_length_cm": ("clamp_not_found",)}


@pytest.mark.parametrize("lost", ["flag_leaf", "leaf2"])
def test_a_lost_blade_leaves_its_sheath_so_the_other_leaves_keep_their_numbers(simulated_cloud, lost):
    """Without the flag leaf's or leaf 2's blade (broken off, or not reconstructed), its sheath is
    still on the stem: it counts as that leaf, whose traits are None, flagged blade_lost. The leaves
    below keep their numbers (flagged renumbered_past_lost_blade) and every other trait stays within
    the must-tolerances. Before, leaf 2's angle came out as leaf 3's (12 degrees off, unflagged),
    and without the flag blade the first internode 78 % long (leaf 2's node)."""
    keep = simulated_cloud.organ != f"{lost}_blade"
    result = measure_auto(simulated_cloud.points_mm[keep], simulated_cloud.colors[keep] / 255.0,
                          tiller_params(clamp_grip_mm=12.0), f"no {lost} blade")
    truth = traits_from_landmarks(simulated_cloud.landmarks)
    lost_traits = {"flag_leaf": ("flag_leaf_length_cm", "flag_leaf_angle_deg"), "leaf2": ("second_leaf_angle_deg",)}[lost]
    renumbered = ANGLES[ANGLES.index(lost_traits[-1]) + 1:]
    for name in lost_traits:
        assert result.traits[name].value is None and result.traits[name].flags == ("blade_lost",), name
    for name in set(LENGTHS + ANGLES + ("tiller_length_cm",)) - set(lost_traits):
        tolerance = {"abs": 2.0} if name in ANGLES else {"rel": 0.03}
        assert result.traits[name].value == pytest.approx(truth[name], **tolerance), name
        assert result.traits[name].flags == (("renumbered_past_lost_blade",) if name in renumbered else ()), name


@pytest.mark.parametrize("cast, flagged", [((0.94, 1.0, 1.06), False), ((1.15, 1.0, 0.8), True)])
def test_a_colour_cast_is_balanced_on_the_wall_and_a_strong_one_flagged(simulated_cloud, cast, flagged):
    """Photos with a colour cast: a cool one of 6 % (without the wall's white balance this cloud's
    bluish grey frame bar is taken for stem already at 3 %, the tiller 33 % long) and a warm one
    of 15 / 20 %, clipped at white. With white_balance "wall", balanced so that the wall averages
    grey, every trait stays within the must-tolerances; a gain more than white_balance_flag_above
    from 1 flags the stem and tiller lengths colour_cast, which hang on telling the grey support
    from the stem."""
    colors = np.clip(simulated_cloud.colors / 255.0 * np.array(cast), 0.0, 1.0)
    params = tiller_params(clamp_grip_mm=12.0, white_balance="wall")
    result = measure_auto(simulated_cloud.points_mm, colors, params, "colour cast")
    truth = traits_from_landmarks(simulated_cloud.landmarks)
    for name in LENGTHS + ANGLES + ("tiller_length_cm",):
        tolerance = {"abs": 2.0} if name in ANGLES else {"rel": 0.03}
        assert result.traits[name].value == pytest.approx(truth[name], **tolerance), name
        expected = ("colour_cast",) if flagged and name in ("stem_length_cm", "tiller_length_cm") else ()
        assert result.traits[name].flags == expected, name
    gains = np.array(result.qc["colour_gains"])
    assert gains / gains[1] == pytest.approx(1.0 / np.array(cast), rel=0.05)


ERECT_FLAG_LEAF = {"flag_leaf_length_cm": 31.0, "panicle_length_cm": 19.9, "first_internode_length_cm": 33.9,
                   "stem_length_cm": 110.9, "flag_leaf_angle_deg": 10.0, "second_leaf_angle_deg": 42.8,
                   "third_leaf_angle_deg": 46.1}


@pytest.mark.parametrize("seed", [4, 9])
def test_an_erect_flag_leaf_the_axis_first_follows_is_found_again_on_a_second_look(seed):
    """The demo's D01 tiller: a 31 cm flag leaf at 10 degrees, which runs into the panicle. In
    these two draws the skeleton's first axis follows the blade instead of the peduncle
    (axis_along_blade); the second look, preferring round branches, finds the peduncle, and the
    blade followed along its course (its skeleton branch holds part of the panicle) ends where
    the blade does: stem, first internode, flag leaf, panicle and tiller length within 3 % of the
    truth (the panicle was 5.4 % long in the first draw before the blade was followed), and every
    value more than 3 % (or 5 degrees) off carries a flag."""
    settings = small_capture_config()
    cloud = simulated_scene_cloud(np.random.default_rng(seed), ERECT_FLAG_LEAF, settings["capture"])
    assert "axis_along_blade" in first_look_flags(cloud.points_mm, cloud.colors / 255.0)["panicle"]
    result = measure_auto(cloud.points_mm, cloud.colors / 255.0, tiller_params(), "erect flag leaf")
    truth = traits_from_landmarks(cloud.landmarks)
    for name in ("stem_length_cm", "first_internode_length_cm", "flag_leaf_length_cm", "panicle_length_cm",
                 "tiller_length_cm"):
        assert result.traits[name].value == pytest.approx(truth[name], rel=0.03), name
    for name, trait in result.traits.items():
        off = abs(trait.value - truth[name]) > (5.0 if name.endswith("_deg") else 0.03 * truth[name])
        assert trait.flags or not off, name


def test_landmarks_mode_on_the_true_picks_reproduces_the_truth(small_capture):
    picks = read_picked_points(small_capture / "truth" / "landmarks.pp")
    truth = json.loads((small_capture / "truth" / "truth.json").read_text())["traits"]
    traits = measure_landmarks(picks)
    assert {name: traits[name].value for name in TRAITS} == pytest.approx(truth, abs=1e-4)
    assert all(t.method == "landmarks" and not t.flags for t in traits.values())


def test_missing_picks_leave_the_trait_empty_and_say_which(small_capture):
    picks = read_picked_points(small_capture / "truth" / "landmarks.pp")
    del picks["flag_leaf_tip"]
    traits = measure_landmarks(picks)
    assert traits["flag_leaf_length_cm"].value is None
    assert traits["flag_leaf_length_cm"].flags == ("landmark_missing:flag_leaf_tip",)


def test_picks_switch_only_the_configured_traits(simulated_cloud):
    picks = {name: xyz for name, xyz in simulated_cloud.landmarks.items()}
    result = measure_sample(simulated_cloud.points_mm, simulated_cloud.colors / 255.0, picks,
                            {"panicle_length_cm"}, tiller_params(clamp_grip_mm=12.0), "mixed")
    methods = {name: t.method for name, t in result.traits.items()}
    assert methods.pop("panicle_length_cm") == "landmarks"
    assert set(methods.values()) == {"auto"}
    assert result.traits["panicle_length_cm"].value == pytest.approx(
        traits_from_landmarks(picks)["panicle_length_cm"])


def test_traits_table_has_one_row_per_sample_units_in_names_and_flag_columns(tmp_path, simulated_result):
    files = []
    for sample in ("S1", "S2"):
        path = tmp_path / sample / "traits.json"
        write_traits_json(path, sample, "L001", simulated_result.traits, simulated_result.landmarks, {})
        files.append(path)
    table = traits_table(files)
    assert list(table.columns) == ["sample", "landrace", *TRAITS, *(f"{t}_flags" for t in TRAITS),
                                   *(f"{t}_spread" for t in TRAITS)]
    assert all(c.endswith(("_cm", "_deg", "_flags", "_spread")) for c in table.columns[2:])
    assert table["stem_length_cm_spread"].iloc[0] == simulated_result.traits["stem_length_cm"].spread >= 0
    assert table["sample"].tolist() == ["S1", "S2"]
    write_tsv(tmp_path / "table.tsv", table)
    round_trip = pd.read_csv(tmp_path / "table.tsv", sep="\t")
    assert round_trip["tiller_length_cm"].iloc[0] == pytest.approx(simulated_result.traits["tiller_length_cm"].value)
