"""Automatic tiller traits on whole hand-built tillers whose answers are known by construction."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from cereal3d.tiller.landmarks import LENGTH_TRAITS, traits_from_landmarks
from cereal3d.tiller import measure_auto
from cereal3d.tiller.leaves import clear_of_junction
from cereal3d.tiller.measure import implausible
from cereal3d.tiller.organs import ORGANS
from cereal3d.tiller.panicle import touches
from cereal3d.tiller.polyline import points_near_axis, project_on_polyline
from fixtures.tiller_clouds import LeafSpec, SceneSpec, TillerSpec, make_scene
from fixtures.tiller_hand_built import BENT, distance_to_segment, tiller_params


@pytest.fixture(scope="module")
def bent_tiller():
    scene = make_scene(np.random.default_rng(11), SceneSpec(tiller=BENT))
    return measure_auto(scene.points_mm, scene.colors / 255.0, tiller_params(), "bent tiller")


def test_bent_stem_length_is_the_sum_of_its_internodes(bent_tiller):
    assert bent_tiller.traits["stem_length_cm"].value == pytest.approx(sum(BENT.internodes_mm) / 10, rel=0.01)
    assert bent_tiller.traits["first_internode_length_cm"].value == pytest.approx(30.0, rel=0.03)


def test_straight_leaves_at_known_angles_are_measured_within_1_degree(bent_tiller):
    """The stem's direction at the collar is the axis's line across it (stem_direction_at); with
    the chord to the axis one arm on, these came out up to 1.9 degrees wide."""
    for trait, leaf in zip(("flag_leaf_angle_deg", "second_leaf_angle_deg", "third_leaf_angle_deg"), BENT.leaves):
        assert bent_tiller.traits[trait].value == pytest.approx(leaf.angle_deg, abs=1.0), trait


def test_straight_flag_leaf_length_is_its_blade_length(bent_tiller):
    assert bent_tiller.traits["flag_leaf_length_cm"].value == pytest.approx(30.0, rel=0.03)


def test_a_clean_hand_built_tiller_has_no_flags(bent_tiller):
    """Its long apical branches reach past the rachis apex: that is the panicle's ordinary shape,
    not a doubt."""
    assert {f for t in bent_tiller.traits.values() for f in t.flags} == set()


def test_a_fourth_leaf_near_the_clamp_changes_no_trait_and_is_labelled_other_leaf():
    """Rice main culms carry four leaves or more, and the traits number them from the panicle down.
    The bent tiller with a fourth leaf on its lowest node, 150 mm from the clamp (sheath 70 mm,
    blade 300 mm at 55 degrees): the stem is followed past it, every trait is within the bent
    tiller's tolerances of the truth (angles within 2 degrees), nothing is flagged, and the
    fourth blade's points are labelled other_leaf."""
    fourth = LeafSpec(sheath_mm=70.0, blade_mm=300.0, width_mm=11.0, angle_deg=55.0, azimuth_deg=30.0,
                      droop_deg_per_100mm=0.0, twist_deg=0.0)
    scene = make_scene(np.random.default_rng(11), SceneSpec(tiller=replace(BENT, leaves=(*BENT.leaves, fourth))))
    result = measure_auto(scene.points_mm, scene.colors / 255.0, tiller_params(), "four leaves")
    truth = traits_from_landmarks(scene.landmarks)
    for name, rel in (("stem_length_cm", 0.01), ("tiller_length_cm", 0.01), ("first_internode_length_cm", 0.03),
                      ("flag_leaf_length_cm", 0.03)):
        assert result.traits[name].value == pytest.approx(truth[name], rel=rel), name
    for name in ("flag_leaf_angle_deg", "second_leaf_angle_deg", "third_leaf_angle_deg"):
        assert result.traits[name].value == pytest.approx(truth[name], abs=2.0), name
    assert {f for t in result.traits.values() for f in t.flags} == set()
    marks = scene.landmarks
    labelled = result.points_mm[result.point_organ == ORGANS["other_leaf"][0]]
    on_fourth = distance_to_segment(labelled, marks["leaf4_collar"], marks["leaf4_tip"]) <= 15.0
    assert len(labelled) >= 500 and on_fourth.mean() >= 0.9


def test_a_hole_in_the_peduncle_beside_a_blade_touching_the_panicle_changes_no_trait():
    """The erect flag leaf above touches the panicle, and a hole (4 mm around a point 70 % of the
    way from its collar to the panicle base) cuts the peduncle: the cloud is still one piece
    through the blade. The axis must cross the hole, not follow the blade: every length along the
    axis within 1 % of the whole cloud's, stem and first internode within 3 % of the truth. The
    flag leaf's own length is flagged on both, and not compared: at 6 degrees a millimetre in the
    blade's line moves its collar a centimetre along the stem."""
    base = TillerSpec()
    flag = LeafSpec(sheath_mm=200.0, blade_mm=290.0, width_mm=16.0, angle_deg=6.0, azimuth_deg=0.0,
                    droop_deg_per_100mm=0.0, twist_deg=0.0)
    scene = make_scene(np.random.default_rng(5), SceneSpec(tiller=replace(base, leaves=(flag, *base.leaves[1:]))))
    marks = scene.landmarks
    centre = marks["flag_leaf_collar"] + 0.7 * (marks["panicle_base"] - marks["flag_leaf_collar"])
    holed = np.linalg.norm(scene.points_mm - centre, axis=1) > 4.0
    whole = measure_auto(scene.points_mm, scene.colors / 255.0, tiller_params(), "whole").traits
    cut = measure_auto(scene.points_mm[holed], scene.colors[holed] / 255.0, tiller_params(), "holed").traits
    truth = traits_from_landmarks(marks)
    for name in LENGTH_TRAITS:
        if name == "flag_leaf_length_cm":
            assert "leaf_touches_panicle" in cut[name].flags and "leaf_touches_panicle" in whole[name].flags
        else:
            assert cut[name].value == pytest.approx(whole[name].value, rel=0.01), name
    for name in ("stem_length_cm", "first_internode_length_cm"):
        assert cut[name].value == pytest.approx(truth[name], rel=0.03) and not cut[name].flags, name


@pytest.mark.parametrize("angle, seed", [(9.0, 4), (12.0, 3), (18.0, 4)])
def test_an_erect_straight_flag_leaf_is_measured_from_its_collar_on_the_sheath(angle, seed):
    """A straight flag blade at 9 to 18 degrees, clear of the panicle, leaves its collar on the
    sheath's surface: its line crosses the axis a sheath radius over tan(angle) before the collar
    (1.9 cm at 9 degrees) and its level sets part about as far past it, and the collar is placed
    between the two. Length within 2 % of the truth, angle within 2 degrees, neither flagged (at
    9 degrees the first slice past the junction, 5 mm off the blade's line, had put the collar
    12 mm late: the length 5.4 % short)."""
    base = TillerSpec()
    flag = LeafSpec(sheath_mm=200.0, blade_mm=290.0, width_mm=16.0, angle_deg=angle, azimuth_deg=0.0,
                    droop_deg_per_100mm=0.0, twist_deg=0.0)
    scene = make_scene(np.random.default_rng(seed), SceneSpec(tiller=replace(base, leaves=(flag, *base.leaves[1:]))))
    traits = measure_auto(scene.points_mm, scene.colors / 255.0, tiller_params(), "erect flag leaf").traits
    truth = traits_from_landmarks(scene.landmarks)
    assert traits["flag_leaf_length_cm"].value == pytest.approx(truth["flag_leaf_length_cm"], rel=0.02)
    assert traits["flag_leaf_angle_deg"].value == pytest.approx(truth["flag_leaf_angle_deg"], abs=2.0)
    assert not traits["flag_leaf_length_cm"].flags and not traits["flag_leaf_angle_deg"].flags


def test_the_collar_line_leaves_out_slices_past_the_junction_off_the_line_through_the_rest():
    """The first `junction_slices_mm` (two slices of 3 mm) may hold part of the blade's section
    only: one more than `junction_offline_mm` off the line through the rest goes, with those
    before it; a centroid 1 mm off stays."""
    params = tiller_params()
    line = np.c_[np.zeros(11), np.zeros(11), np.arange(11) * params.slice_mm]
    for index, offset, kept_from in ((0, 5.0, 1), (1, 5.0, 2), (0, 1.0, 0)):
        fit = line.copy()
        fit[index, 0] += offset
        assert np.array_equal(clear_of_junction(fit, params), fit[kept_from:]), (index, offset)


def test_organs_touch_where_a_point_of_one_is_within_a_graph_edge_of_the_other():
    rng = np.random.default_rng(0)
    organ = rng.uniform(0.0, 10.0, (200, 3))
    other = organ[:50] + [100.0, 0.0, 0.0]
    assert not touches(organ, other, reach_mm=4.0)
    nearest_gap = np.vstack([other, organ[np.argmax(organ[:, 0])] + [3.9, 0.0, 0.0]])  # 3.9 mm from the organ
    assert touches(organ, nearest_gap, reach_mm=4.0) and not touches(organ, nearest_gap, reach_mm=1.0)
    assert not touches(organ, np.empty((0, 3)), reach_mm=4.0)


def test_result_does_not_depend_on_the_rigid_frame():
    """The same tiller in two random frames gives the same traits (no hidden 'up' axis)."""
    values = []
    for seed in (3, 4):
        scene = make_scene(np.random.default_rng(seed), SceneSpec(tiller=BENT))
        result = measure_auto(scene.points_mm, scene.colors / 255.0, tiller_params(), "frame")
        truth = traits_from_landmarks(scene.landmarks)
        values.append(result.traits["tiller_length_cm"].value / truth["tiller_length_cm"])
    assert values[0] == pytest.approx(1.0, abs=0.024)
    assert values[1] == pytest.approx(1.0, abs=0.024)


def test_a_cloud_cut_above_the_panicle_flags_what_it_cannot_measure(upright_scene):
    """The lower part missing (panicle and leaf tips): no panicle traits, leaf numbering flagged."""
    scene = upright_scene
    keep = scene.points_mm[:, 1] > -500.0  # y is up; the stem base is at y = 0
    result = measure_auto(scene.points_mm[keep], scene.colors[keep] / 255.0, tiller_params(), "cut")
    for name in ("panicle_length_cm", "stem_length_cm", "tiller_length_cm", "first_internode_length_cm"):
        assert result.traits[name].value is None and "panicle_not_found" in result.traits[name].flags
    assert all(result.traits[name].value is None or result.traits[name].flags
               for name in ("flag_leaf_length_cm", "flag_leaf_angle_deg"))


def test_projection_on_an_axis_of_a_single_node_gives_distances_not_a_crash():
    """A badly broken cloud can leave a main axis of one skeleton node."""
    s, r = project_on_polyline(np.array([[0.0, 0.0, 0.0]]), np.array([[3.0, 4.0, 0.0], [0.0, 0.0, 2.0]]))
    np.testing.assert_allclose(s, [0.0, 0.0])
    np.testing.assert_allclose(r, [5.0, 2.0])


def test_points_near_the_axis_are_taken_from_the_whole_cloud_within_reach():
    """A straight axis along x; points 1 mm and 5 mm off it: only those within 2 mm and between the
    arc lengths asked for, with their arc lengths and distances."""
    axis = np.column_stack([np.linspace(0.0, 100.0, 11), np.zeros(11), np.zeros(11)])
    x = np.arange(0.0, 100.0, 5.0)
    points = np.vstack([np.column_stack([x, np.ones_like(x), np.zeros_like(x)]),
                        np.column_stack([x, 5.0 * np.ones_like(x), np.zeros_like(x)])])
    idx, s, r = points_near_axis(points, axis, 20.0, 60.0, 2.0)
    assert idx.tolist() == list(range(4, 13))
    assert s == pytest.approx(x[4:13]) and r == pytest.approx(np.ones(9))


def test_a_panicle_or_flag_leaf_longer_than_the_stem_or_a_leaf_pointing_back_is_flagged():
    """What a noisy cloud gave when its organs were not told apart (panicle 117.7 cm on a 21.5 cm
    stem; a flag leaf at 171 degrees) is flagged: every length, or that angle alone. An ordinary
    tiller is not."""
    params = tiller_params()
    ordinary = {"stem_length_cm": 110.0, "panicle_length_cm": 20.0, "flag_leaf_length_cm": 31.0,
                "first_internode_length_cm": 34.0, "tiller_length_cm": 130.0, "flag_leaf_angle_deg": 10.0,
                "second_leaf_angle_deg": 43.0, "third_leaf_angle_deg": 46.0}
    assert all(flags == [] for flags in implausible(ordinary, params).values())
    lengths = {name for name in ordinary if name.endswith("_cm")}
    for organ, value in (("panicle_length_cm", 117.7), ("flag_leaf_length_cm", 120.0)):
        flags = implausible({**ordinary, organ: value}, params)
        assert {name for name, f in flags.items() if "implausible_proportions" in f} == lengths
    flags = implausible({**ordinary, "second_leaf_angle_deg": 171.4}, params)
    assert {name for name, f in flags.items() if f} == {"second_leaf_angle_deg"}
    assert flags["second_leaf_angle_deg"] == ["implausible_angle"]
