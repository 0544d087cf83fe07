"""Automatic tiller traits on hand-built clouds whose answers are known by construction."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from cereal3d.tiller.landmarks import LENGTH_TRAITS, traits_from_landmarks
from cereal3d.tiller import TillerParams, measure_auto
from cereal3d.tiller.isolate import isolate_tiller
from cereal3d.tiller.leaves import Leaf, clear_of_junction, join_split_blades
from cereal3d.tiller.main_axis import blade_like_run_mm, main_axis, stem_start
from cereal3d.tiller.measure import implausible
from cereal3d.tiller.slicings import skeleton_from_base
from cereal3d.tiller.organs import ORGANS, organs_along_axis, stem_nodes_s
from cereal3d.tiller.panicle import panicle_start_s, panicle_tip, tip_under_leaf, touches
from cereal3d.tiller.polyline import points_near_axis, project_on_polyline
from cereal3d.tiller.profile import (chromaticity, colour_change_s, nodes_at_sheath_starts, panicle_base_s,
                                     radius_step, sheath_start_s)
from cereal3d.tiller.skeleton import Skeleton
from fixtures.tiller_clouds import LeafSpec, SceneSpec, TillerSpec, make_scene
from fixtures.defaults import default_config

ROOT = Path(__file__).resolve().parents[2]


CONFIG_AUTO = default_config()["tiller"]["auto"]


def tiller_params(**overrides) -> TillerParams:
    """The schema defaults of tiller.auto, but the hand-built scenes have no
    clamp grip, and the skeleton is sliced once (no slicing_check_phases_mm): several slicings
    would multiply the time of each measure. Their own tests (test_tiller_slicing, the simulated
    clouds of test_tiller_auto, test_tiller_perturbed) and the workflow's run them."""
    return replace(TillerParams.from_config(CONFIG_AUTO),
                   **{"clamp_grip_mm": 0.0, "slicing_check_phases_mm": (), **overrides})


def first_look_flags(points_mm: np.ndarray, colors: np.ndarray) -> dict[str, list[str]]:
    """The flags of the organs found along the skeleton's first axis, before any second look: for
    tests whose draw must be one where the first look goes wrong."""
    params = tiller_params()
    iso = isolate_tiller(points_mm, colors, params, "first look")
    skel = skeleton_from_base(iso.points_mm, iso.base_mm, params)
    children = skel.children()
    return organs_along_axis(main_axis(skel, children, params), children, iso.points_mm, iso.colors, skel,
                             params).flags


BENT = TillerSpec(
    internodes_mm=(80.0, 120.0, 160.0, 200.0, 300.0),
    bends_deg=(0.0, 8.0, -8.0, 6.0, -5.0),
    leaves=(
        LeafSpec(sheath_mm=200.0, blade_mm=300.0, width_mm=16.0, angle_deg=30.0, azimuth_deg=0.0,
                 droop_deg_per_100mm=0.0, twist_deg=0.0),
        LeafSpec(sheath_mm=160.0, blade_mm=380.0, width_mm=13.0, angle_deg=45.0, azimuth_deg=140.0,
                 droop_deg_per_100mm=0.0, twist_deg=0.0),
        LeafSpec(sheath_mm=120.0, blade_mm=400.0, width_mm=12.0, angle_deg=60.0, azimuth_deg=250.0,
                 droop_deg_per_100mm=0.0, twist_deg=0.0),
    ),
    angle_arm_mm=25.0,
)


@pytest.fixture(scope="module")
def upright_scene():
    """The default hand-built scene, not moved to a random frame (y is up), for tests that cut or
    edit it."""
    return make_scene(np.random.default_rng(1), SceneSpec(rigid_transform=False))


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
    on_fourth = _distance_to_segment(labelled, marks["leaf4_collar"], marks["leaf4_tip"]) <= 15.0
    assert len(labelled) >= 500 and on_fourth.mean() >= 0.9


def test_the_panicle_tip_is_its_far_end_not_a_branch_curving_past_the_apex_nor_a_stray_point():
    """A rachis of 200 mm with branches every 20 mm, shorter towards the apex; the top one curves
    on 12 mm past the apex, and one stray point lies 60 mm beyond. The tip found is within 2 % of
    the 200 mm; the farthest point would be 30 % out."""
    rng = np.random.default_rng(3)
    base = np.zeros(3)
    z = rng.uniform(0.0, 200.0, 3000)
    parts = [np.column_stack([rng.normal(0.0, 0.5, (len(z), 2)), z])]
    for k, z0 in enumerate(np.arange(20.0, 200.0, 20.0)):
        length = 80.0 * (1.0 - z0 / 250.0)
        t = rng.uniform(0.0, length, 300)
        azimuth = 2.4 * k
        out = np.array([np.cos(azimuth), np.sin(azimuth), 0.0])
        parts.append(z0 * np.array([0.0, 0.0, 1.0]) + np.outer(t * np.sin(np.radians(25.0)), out)
                     + np.outer(t * np.cos(np.radians(25.0)), [0.0, 0.0, 1.0]))
    curl = np.linspace(0.0, 1.0, 60)[:, None]
    parts.append(np.hstack([6.0 * curl, np.zeros_like(curl), 190.0 + 22.0 * curl]))  # the top branch, to z = 212
    parts.append(np.array([[0.0, 0.0, 260.0]]))
    panicle = np.vstack(parts)
    tip = panicle_tip(panicle, base, tiller_params())
    assert np.linalg.norm(tip - base) == pytest.approx(200.0, rel=0.02)
    assert tip[2] > 190.0  # towards the apex


def test_a_leaf_hanging_on_past_the_panicle_tip_makes_the_tip_uncertain():
    """The panicle runs from z = 0 to z = 200 mm, 40 mm across; a blade alongside it 15 mm from its
    line that goes on to z = 300 may hide the panicle's end, one 60 mm away or ending before the
    tip does not."""
    params = tiller_params()
    base, tip = np.zeros(3), np.array([0.0, 0.0, 200.0])
    rng = np.random.default_rng(1)
    r, phi = rng.uniform(0.0, 20.0, 2000), rng.uniform(0.0, 2 * np.pi, 2000)
    panicle = np.column_stack([r * np.cos(phi), r * np.sin(phi), rng.uniform(0.0, 200.0, 2000)])
    z = np.linspace(100.0, 300.0, 200)[:, None]
    alongside = np.hstack([np.full_like(z, 15.0), np.zeros_like(z), z])
    assert tip_under_leaf(alongside, panicle, base, tip, params)
    assert not tip_under_leaf(alongside + [45.0, 0.0, 0.0], panicle, base, tip, params)
    assert not tip_under_leaf(alongside[alongside[:, 2] < 195.0], panicle, base, tip, params)


def test_a_flag_leaf_lying_against_the_panicle_flags_the_traits_its_contact_makes_uncertain():
    """A flag leaf at 6 degrees, straight and flat, runs into the panicle's branches: the skeleton
    may hand a part of either to the other, so the flag leaf's traits and the panicle's tip carry
    leaf_touches_panicle; the lower leaves' angles do not (the clean bent tiller has no flag at all)."""
    base = TillerSpec()
    flag = LeafSpec(sheath_mm=200.0, blade_mm=290.0, width_mm=16.0, angle_deg=6.0, azimuth_deg=0.0,
                    droop_deg_per_100mm=0.0, twist_deg=0.0)
    scene = make_scene(np.random.default_rng(5), SceneSpec(tiller=replace(base, leaves=(flag, *base.leaves[1:]))))
    traits = measure_auto(scene.points_mm, scene.colors / 255.0, tiller_params(), "erect flag leaf").traits
    touched = {name for name, trait in traits.items() if "leaf_touches_panicle" in trait.flags}
    assert touched == {"flag_leaf_length_cm", "flag_leaf_angle_deg", "panicle_length_cm", "tiller_length_cm"}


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


def _bent_line(n_mm: int, bend_deg_per_100mm: float) -> np.ndarray:
    """A stem hanging down from (0, 0, 0), bending gently in x, one point a millimetre."""
    s = np.arange(n_mm, dtype=float)
    angle = np.radians(bend_deg_per_100mm) * s / 100.0
    return np.stack([np.cumsum(np.sin(angle)), np.zeros_like(s), -np.cumsum(np.cos(angle))], axis=1)


def test_the_stem_starts_where_the_axis_comes_off_the_clamp():
    """An axis that runs 40 mm along the clamp's edge and 25 mm across its bottom before the stem
    hangs down, gently bent: the stem starts at the bottom corner, not at the root."""
    stem = _bent_line(400, 4.0)
    edge = np.stack([np.full(40, -12.0), np.zeros(40), np.linspace(40.0, 1.0, 40)], axis=1)
    bottom = np.stack([np.linspace(-12.0, -1.0, 12), np.zeros(12), np.zeros(12)], axis=1)
    axis = np.concatenate([edge, bottom, stem])
    params = tiller_params()
    start = stem_start(axis, params)
    assert np.linalg.norm(axis[start]) <= params.base_line_tol_mm
    assert stem_start(stem, tiller_params()) == 0  # a stem rooted at the clamp is left whole


def test_a_wobble_of_the_axis_over_a_hole_does_not_stop_the_stem_short_of_the_clamp():
    """A straight stem whose axis wobbles 5 mm sideways over a hole 150-190 mm along it (where the
    search starts): the stem is still followed back to its root."""
    stem = _bent_line(400, 0.0)
    s = -stem[:, 2]
    stem[:, 0] += np.where((s > 150.0) & (s < 190.0), 5.0 * np.sin(np.pi * (s - 150.0) / 40.0), 0.0)
    assert stem_start(stem, tiller_params()) == 0


def test_a_wobble_wider_than_the_line_tolerance_does_not_stop_the_stem_short_of_the_clamp():
    """As on demo capture D01: the axis swings 9 mm sideways (more than base_line_tol_mm) for
    2 cm just before the search starts, then comes back onto the stem's line. The old rule
    stopped there and cut 15 cm off the stem; the wobble is off the line for less than
    base_wobble_mm, and the stem is followed back to its root."""
    stem = _bent_line(400, 0.0)
    s = -stem[:, 2]
    stem[:, 0] += np.where((s > 140.0) & (s < 160.0), 9.0 * np.sin(np.pi * (s - 140.0) / 20.0), 0.0)
    params = tiller_params()
    assert 9.0 > params.base_line_tol_mm
    assert stem_start(stem, params) == 0
    assert stem_start(stem, tiller_params(base_wobble_mm=0.0)) > 100  # with no wobble allowed, it stops there


def test_the_panicle_starts_at_the_first_close_pair_of_branches():
    params = tiller_params()  # min_panicle_branches 2 within collar_fit_mm 30
    assert panicle_start_s([400.0, 700.0, 1000.0, 1020.0, 1040.0], params) == 1000.0
    assert panicle_start_s([400.0, 700.0], params) == np.inf


def _chain_skeleton(points: np.ndarray) -> Skeleton:
    """A skeleton of one node per point, each the parent of the next (geodesic = arc length)."""
    n = len(points)
    geodesic = np.r_[0, np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))]
    return Skeleton(points, np.r_[-1, np.arange(n - 1)], np.arange(n), geodesic, np.ones(n, int),
                    np.ones((n, 3)), np.arange(n), geodesic)


def test_an_axis_that_looks_like_a_blade_for_long_is_measured_but_a_short_flat_stretch_is_not():
    """An axis of slices every 3 mm: round (5 x 4.5 mm) except from s = 150 to 270 mm, flat and
    wide like a blade (14 x 3 mm). The blade-like run is that stretch (slices are taken over
    collar_fit_mm, by their median); there is none before it starts, and a 30 mm flat stretch (a
    blade not yet split off past its collar) stays well under max_blade_like_axis_mm."""
    points = np.column_stack([np.zeros(150), np.zeros(150), 3.0 * np.arange(150)])
    s = points[:, 2]
    params = tiller_params()
    for lo, hi, expected in [(150.0, 270.0, 120.0), (150.0, 180.0, None)]:
        widths = np.tile([5.0, 4.5, 4.5], (150, 1))
        widths[(s >= lo) & (s < hi)] = [14.0, 3.0, 3.0]
        skel = replace(_chain_skeleton(points), widths_mm=widths)
        run = blade_like_run_mm(skel, list(range(150)), s, 440.0, params)
        if expected is None:
            assert run < params.max_blade_like_axis_mm / 2
        else:
            assert run == pytest.approx(expected, abs=2 * params.slice_mm)
            assert blade_like_run_mm(skel, list(range(150)), s, 120.0, params) == 0.0


def _fork_skeleton(arms: list[tuple[float, int]]) -> Skeleton:
    """A stem hanging 150 mm down from the origin that forks into arms of 150 mm, each leaving at
    (angle in degrees, points per node), nodes every 3 mm."""
    step = np.array([0.0, 0.0, -3.0])
    positions, parent, weight = [np.zeros(3)], [-1], [5]
    for _ in range(50):
        positions.append(positions[-1] + step)
        parent.append(len(positions) - 2)
        weight.append(5)
    fork = len(positions) - 1
    for angle, n_points in arms:
        a = np.radians(angle)
        arm_step = 3.0 * np.array([np.sin(a), 0.0, -np.cos(a)])
        for k in range(50):
            positions.append(positions[fork if k == 0 else -1] + arm_step)
            parent.append(fork if k == 0 else len(positions) - 2)
            weight.append(n_points)
    positions = np.array(positions)
    parent = np.array(parent)
    level = np.zeros(len(parent), int)
    for i in range(1, len(parent)):
        level[i] = level[parent[i]] + 1
    geodesic = 3.0 * level
    n = len(parent)
    return Skeleton(positions, parent, level, geodesic, np.array(weight), np.ones((n, 3)), np.arange(n), geodesic)


def test_of_two_branches_about_as_straight_the_axis_follows_the_one_carrying_more():
    """Past the flag leaf's collar a blade at a small angle and the stem (carrying the panicle)
    leave about as straight as each other: the stem is the one with more points."""
    skel = _fork_skeleton([(8.0, 1), (11.0, 6)])  # a light blade, a heavy stem going on
    heavy_arm_end = len(skel.parent) - 1
    assert main_axis(skel, skel.children(), tiller_params())[-1] == heavy_arm_end
    straightest = main_axis(skel, skel.children(), tiller_params(axis_tie_cos=0.0))
    assert straightest[-1] == 50 + 50  # the light arm's end: straightness alone picks the blade
    far_apart = _fork_skeleton([(5.0, 1), (40.0, 6)])  # a clear bend is not a tie
    assert main_axis(far_apart, far_apart.children(), tiller_params())[-1] == 100


def test_the_second_look_for_a_lost_panicle_prefers_the_round_branch_carrying_most_points():
    """A light round arm straight on and a heavy round arm bending 40 degrees: the first look takes
    the straight one, the second look (`dominant_first`) the one carrying six sevenths of the
    points, but not one carrying two thirds."""
    far_apart = _fork_skeleton([(5.0, 1), (40.0, 6)])
    heavy_arm_end = len(far_apart.parent) - 1
    assert main_axis(far_apart, far_apart.children(), tiller_params(), dominant_first=True)[-1] == heavy_arm_end
    two_thirds = _fork_skeleton([(5.0, 1), (40.0, 2)])
    assert main_axis(two_thirds, two_thirds.children(), tiller_params(), dominant_first=True)[-1] == 100


def test_a_panicle_branch_the_first_look_follows_does_not_lose_the_panicle():
    """The default hand-built tiller with a fourth leaf, drawn from seed 20: the first look's axis
    follows a primary branch off the rachis (it ends 10 cm from the panicle base, at the branch's
    end), the rachis passes for a leaf, and no panicle is found. The second look finds it: panicle,
    first internode, stem and tiller lengths within 3 % of the truth, and no panicle_not_found
    flag. (Seed 1 drew such a case, a branch merged with the rachis for 25 mm, until the scene's
    panicles ended in an apical spikelet.)"""
    base = TillerSpec()
    fourth = LeafSpec(sheath_mm=80.0, blade_mm=300.0, width_mm=11.0, angle_deg=55.0, azimuth_deg=20.0)
    scene = make_scene(np.random.default_rng(20), SceneSpec(tiller=replace(base, leaves=(*base.leaves, fourth))))
    assert "panicle_not_found" in first_look_flags(scene.points_mm, scene.colors / 255.0)["panicle"]
    result = measure_auto(scene.points_mm, scene.colors / 255.0, tiller_params(), "branch followed")
    truth = traits_from_landmarks(scene.landmarks)
    for name in ("panicle_length_cm", "first_internode_length_cm", "stem_length_cm", "tiller_length_cm"):
        assert result.traits[name].value == pytest.approx(truth[name], rel=0.03), name
    assert not any("panicle_not_found" in t.flags for t in result.traits.values())


def _with_spur(skel: Skeleton, at: int, step_mm: np.ndarray, n_nodes: int) -> Skeleton:
    """The skeleton with a spur of `n_nodes` one-point nodes, `step_mm` apart, growing from node `at`."""
    positions, parent, level, geodesic = [list(a) for a in (skel.positions, skel.parent, skel.level, skel.geodesic_mm)]
    for k in range(n_nodes):
        base = at if k == 0 else len(parent) - 1
        positions.append(positions[base] + step_mm)
        parent.append(base)
        level.append(level[base] + 1)
        geodesic.append(geodesic[base] + float(np.linalg.norm(step_mm)))
    n = len(parent)
    return Skeleton(np.array(positions), np.array(parent), np.array(level), np.array(geodesic),
                    np.r_[skel.n_points, np.ones(n_nodes, int)], np.ones((n, 3)), np.arange(n), np.array(geodesic))


def test_a_spur_straight_ahead_on_a_branch_does_not_carry_the_axis_onto_the_branch():
    """Where a panicle branch leaves the rachis, a spur of a node or two may point straight on from
    the branch's first node; the look ahead follows the branch itself, which bends away more than
    the rachis does, so the axis stays on the rachis."""
    skel = _fork_skeleton([(25.0, 6), (35.0, 2)])  # the heavy rachis, a lighter branch
    branch_start, rachis_end = 50 + 50 + 1, 100
    assert main_axis(skel, skel.children(), tiller_params())[-1] == rachis_end
    spurred = _with_spur(skel, branch_start, np.array([0.0, 0.0, -3.0]), n_nodes=2)
    assert main_axis(spurred, spurred.children(), tiller_params())[-1] == rachis_end


def test_a_blade_split_where_it_touches_the_panicle_is_one_leaf_from_its_collar():
    """The upper part runs from the collar to where the blade meets the panicle; the lower part
    was reached through the panicle and joins the axis farther on. A leaf elsewhere stays apart."""
    blade = np.stack([np.zeros(40), np.zeros(40), -5.0 * np.arange(40)], axis=1)  # 195 mm, 5 mm steps
    skel = _chain_skeleton(blade)
    upper = Leaf(np.arange(0, 20), np.arange(0, 20), 100.0, blade[0], np.array([0, 0, -1.0]), 95.0)
    lower = Leaf(np.arange(19, 40), np.arange(19, 40), 160.0, blade[19], np.array([0, 0, -1.0]), 100.0)
    other = Leaf(np.array([5]), np.array([5, 6]), 300.0, blade[5] + 500, np.array([1.0, 0, 0]), 80.0)
    joined = join_split_blades([lower, other, upper], skel, [], tiller_params())
    assert len(joined) == 2
    whole = min(joined, key=lambda leaf: leaf.junction_s_mm)
    assert whole.junction_s_mm == 100.0 and whole.path[-1] == 39
    assert whole.length_mm == pytest.approx(195.0)


def test_a_blade_split_with_panicle_between_its_parts_is_joined_along_its_course():
    """The same blade, but the level sets handed its middle (100 to 145 mm) to the panicle: the
    lower part starts 55 mm past the upper part's tip, farther than the tip test reaches. It lies
    on the upper part's course, so the two are one leaf from the upper part's collar; a branch
    leaving the blade's middle at 35 degrees does not."""
    blade = np.stack([np.zeros(40), np.zeros(40), -5.0 * np.arange(40)], axis=1)
    slant = np.radians(35.0)
    off = blade[25] + np.outer(5.0 * np.arange(1, 13), [np.sin(slant), 0.0, -np.cos(slant)])
    skel = _chain_skeleton(np.vstack([blade, off]))
    down = np.array([0, 0, -1.0])
    upper = Leaf(np.arange(0, 20), np.arange(0, 20), 100.0, blade[0], down, 95.0)
    lower = Leaf(np.arange(30, 40), np.arange(30, 40), 180.0, blade[30], down, 45.0)
    branch = Leaf(np.arange(40, 52), np.arange(40, 52), 170.0, blade[25], np.array([np.sin(slant), 0, -np.cos(slant)]), 60.0)
    assert np.linalg.norm(blade[30] - blade[19]) > tiller_params().collar_fit_mm / 2
    joined = join_split_blades([lower, branch, upper], skel, [], tiller_params())
    assert len(joined) == 2
    whole = min(joined, key=lambda leaf: leaf.junction_s_mm)
    assert whole.junction_s_mm == 100.0 and whole.path[-1] == 39
    assert max(joined, key=lambda leaf: leaf.junction_s_mm).path[-1] == 51


def test_the_sheath_starts_where_the_stem_widens_a_little_not_where_a_leaf_lies_against_it():
    """Radius along the stem: 2 mm, then from s = 100 mm the sheath (2.5 mm); at s = 150 mm a blade
    lying against the stem doubles the apparent radius, and the radii scatter by half a millimetre
    (a stereo stem). The sheath starts at 100; the sharpest local step is the blade's."""
    rng = np.random.default_rng(0)
    s = np.sort(rng.uniform(0.0, 250.0, 5000))
    radius = np.where(s < 100.0, 2.0, 2.5) + np.where((s > 150.0) & (s < 175.0), 2.5, 0.0)
    radius = radius + rng.normal(0.0, 0.5, len(s))
    params = tiller_params()
    assert sheath_start_s(s, radius, 20.0, 230.0, params)[0] == pytest.approx(100.0, abs=5.0)
    upside_down = radius_step(250.0 - s, radius, 20.0, 230.0, params)  # the sharpest local narrowing
    assert upside_down == pytest.approx(250.0 - 150.0, abs=5.0)  # is the blade's edge, not the sheath's start
    assert sheath_start_s(s, np.where(s < 100.0, 2.0, 2.1) + rng.normal(0.0, 0.5, len(s)), 20.0, 230.0,
                          params)[0] is None  # a 5 % widening is no sheath


def test_the_sheath_starts_where_the_stem_changes_colour_not_where_it_is_shaded():
    """A pale culm (0.60, 0.62, 0.40) below s = 100 mm, a green sheath (0.35, 0.55, 0.25) above,
    under shading that halves the brightness from s = 150 on: the node is at 100. The shading
    alone, or a sheath of the culm's colour, is no colour change."""
    rng = np.random.default_rng(2)
    s = np.sort(rng.uniform(0.0, 250.0, 4000))
    culm, sheath = np.array([0.60, 0.62, 0.40]), np.array([0.35, 0.55, 0.25])
    shade = np.where(s < 150.0, 1.0, 0.5)[:, None]
    colors = np.where((s < 100.0)[:, None], culm, sheath) * shade
    colors = np.clip(colors + rng.normal(0.0, 0.02, colors.shape), 0.0, 1.0)
    params = tiller_params()
    assert colour_change_s(s, chromaticity(colors), 0.0, 250.0, params) == pytest.approx(100.0, abs=3.0)
    shaded_culm = np.clip(culm * shade + rng.normal(0.0, 0.02, colors.shape), 0.0, 1.0)
    assert colour_change_s(s, chromaticity(shaded_culm), 0.0, 250.0, params) is None
    ramp = culm + np.outer(s / 250.0, sheath - culm)  # the culm greening gradually along its length
    ramp = np.clip(ramp + rng.normal(0.0, 0.02, colors.shape), 0.0, 1.0)
    assert colour_change_s(s, chromaticity(ramp), 0.0, 250.0, params) is None
    any_shift = replace(params, sheath_colour_sharpness=0.0)
    assert colour_change_s(s, chromaticity(ramp), 0.0, 250.0, any_shift) is not None


def test_the_node_is_the_sheath_start_not_the_widening_where_the_blade_leaves_at_the_collar():
    """Collar at s = 250 mm; the sheath starts at 100 (radius 2 -> 2.5 mm, the stem's colour
    unchanged), and over the last 12 mm below the collar the blade's base widens the stem by half
    again, a sharper step: the node is at 100."""
    rng = np.random.default_rng(4)
    s = np.sort(rng.uniform(0.0, 250.0, 5000))
    radius = np.where(s < 100.0, 2.0, 2.5) * np.where(s > 238.0, 1.5, 1.0) + rng.normal(0.0, 0.05, len(s))
    chroma = chromaticity(np.clip(np.array([0.36, 0.5, 0.2]) + rng.normal(0.0, 0.02, (len(s), 3)), 0.0, 1.0))
    flags: dict[str, list[str]] = {"nodes": [], "node_1": []}
    nodes = nodes_at_sheath_starts([], [], [250.0], 250.0, 3, s, radius, chroma, tiller_params(), flags).nodes
    assert nodes == [pytest.approx(100.0, abs=2.0)] and flags == {"nodes": [], "node_1": []}


def test_a_sheath_nearly_as_long_as_the_longest_allowed_still_starts_at_its_node():
    """Collar at s = 400 mm and the sheath from s = 115 (285 mm, against max_sheath_mm 300): the
    stem below the node, its lower stretch, lies mostly beyond the longest sheath's reach. The
    search must still see enough of it to put the node at 115, not at the later, noisier
    widening at s = 250 (radius 2.5 -> 2.8 mm)."""
    rng = np.random.default_rng(5)
    s = np.sort(rng.uniform(0.0, 400.0, 8000))
    radius = np.where(s < 115.0, 2.0, 2.5) + np.where(s > 250.0, 0.3, 0.0) + rng.normal(0.0, 0.3, len(s))
    chroma = chromaticity(np.clip(np.array([0.36, 0.5, 0.2]) + rng.normal(0.0, 0.02, (len(s), 3)), 0.0, 1.0))
    flags: dict[str, list[str]] = {"nodes": [], "node_1": []}
    params = replace(tiller_params(), max_sheath_mm=300.0)
    nodes = nodes_at_sheath_starts([], [], [400.0], 400.0, 3, s, radius, chroma, params, flags).nodes
    assert nodes == [pytest.approx(115.0, abs=5.0)]


def _stem_below_the_flag_collar(rng: np.random.Generator, n: int = 6000) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Points of the stem's last 250 mm below the flag collar (at s = 250), the sheath from s = 120:
    arc lengths, distances from the axis scattered as on a stereo stem (1.5 mm, three times the
    sheath's widening), and colours (culm, then sheath) with shading."""
    s = np.sort(rng.uniform(0.0, 250.0, n))
    radius = np.where(s < 120.0, 2.0, 2.5) + rng.normal(0.0, 1.5, n)
    culm, sheath = np.array([0.36, 0.5, 0.2]), np.array([0.42, 0.56, 0.24])
    colors = np.where((s < 120.0)[:, None], culm, sheath) * rng.uniform(0.8, 1.2, (n, 1))
    return s, np.abs(radius), np.clip(colors + rng.normal(0.0, 0.02, colors.shape), 0.0, 1.0)


def _band(s: np.ndarray, at: float, params: TillerParams) -> np.ndarray:
    return np.abs(s - at) <= params.node_band_mm / 2


def test_node_1_is_a_dark_swelling_where_the_colours_mislead():
    """As on demo captures D01 and D02: the sheath's widening lost in the scatter, and a stretch
    of the culm (40-80 mm) half the colour of the wall behind it, which the colour test takes
    for the sheath's start. The node itself is a band both darker and wider than the stem either
    side (at s = 120): node 1 is there. A band only darker (a shadow) does not count as one."""
    rng = np.random.default_rng(6)
    params = tiller_params()
    s, radius, colors = _stem_below_the_flag_collar(rng)
    stained = (s > 40.0) & (s < 80.0)
    colors[stained] = 0.5 * colors[stained] + 0.5 * np.array([0.45, 0.45, 0.45])
    dark = colors * np.where(_band(s, 120.0, params), 0.7, 1.0)[:, None]
    assert colour_change_s(s, chromaticity(dark), 0.0, 250.0 - params.collar_fit_mm, params) == pytest.approx(
        80.0, abs=5.0)  # the premise: the colours mislead
    flags: dict[str, list[str]] = {"nodes": [], "node_1": []}
    swollen = radius * np.where(_band(s, 120.0, params), 1.5, 1.0)
    nodes = stem_nodes_s(s, swollen, dark, [250.0], 250.0, params, flags).nodes
    assert nodes[0] == pytest.approx(120.0, abs=params.node_band_mm)
    flags = {"nodes": [], "node_1": []}
    nodes = stem_nodes_s(s, radius, dark, [250.0], 250.0, params, flags).nodes
    assert abs(nodes[0] - 120.0) > 20.0  # the shadow alone: the colours' (wrong) place or the widening's


def test_a_stem_too_noisy_to_say_where_its_sheath_starts_flags_the_first_internode():
    """The same stem, its radii scattered by 1.5 mm (three times the sheath's widening) and with a
    second widening of the same size 80 mm above the first: two places fit about as well, so
    node 1 is flagged sheath_start_ambiguous; with the scatter of a clean cloud it is not."""
    rng = np.random.default_rng(4)
    s = np.sort(rng.uniform(0.0, 250.0, 3000))
    chroma = chromaticity(np.clip(np.array([0.36, 0.5, 0.2]) + rng.normal(0.0, 0.02, (len(s), 3)), 0.0, 1.0))
    params = tiller_params()
    for scatter, doubtful in ((0.05, False), (1.5, True)):
        radius = 2.0 + 0.25 * (s >= 60.0) + 0.25 * (s >= 140.0) + rng.normal(0.0, scatter, len(s))
        flags: dict[str, list[str]] = {"nodes": [], "node_1": []}
        nodes_at_sheath_starts([], [], [250.0], 250.0, 3, s, radius, chroma, params, flags)
        assert ("sheath_start_ambiguous" in flags["node_1"]) == doubtful and flags["nodes"] == []


def test_a_sheath_whose_blade_is_lost_counts_as_a_leaf_so_the_leaves_below_keep_their_numbers():
    """Collars found at s = 600 (the flag leaf, its sheath from node 1 at 450) and at 60; between
    them, leaf 2's sheath (160 to 300 mm, radius 2 -> 2.5 mm) without its blade. It is taken for a
    leaf: its collar at 300 joins the collars, flagged as bladeless, and its node is found at 160,
    so the leaf at 60 is leaf 3. With the radii scattered by 2 mm (four times the widening) it fits
    less well: the numbering from leaf 2 on is put in doubt instead. The same stem without that
    sheath has two leaves, as found, at either scatter."""
    rng = np.random.default_rng(6)
    s = np.sort(rng.uniform(0.0, 700.0, 14000))
    chroma = chromaticity(np.clip(np.array([0.36, 0.5, 0.2]) + rng.normal(0.0, 0.02, (len(s), 3)), 0.0, 1.0))
    flag_sheath = (s >= 450.0) & (s < 600.0)
    cases = [(True, 0.1, [600.0, 300.0, 60.0], [1], []), (False, 0.1, [600.0, 60.0], [], []),
             (True, 2.0, [600.0, 60.0], [], [1]), (False, 2.0, [600.0, 60.0], [], [])]
    for bladeless_sheath, scatter, collars, lost, doubtful in cases:
        wide = flag_sheath | (bladeless_sheath & (s >= 160.0) & (s < 300.0))
        radius = np.where(wide, 2.5, 2.0) + rng.normal(0.0, scatter, len(s))
        flags: dict[str, list[str]] = {"nodes": [], "node_1": []}
        sheaths = nodes_at_sheath_starts([], [], [600.0, 60.0], 700.0, 3, s, radius, chroma, tiller_params(), flags)
        assert sheaths.collars == pytest.approx(collars, abs=4.0) and sheaths.bladeless == lost
        assert sheaths.doubtful == doubtful
        assert sheaths.nodes[0] == pytest.approx(450.0, abs=3.0 if scatter < 1.0 else 12.0)
        if lost:
            assert sheaths.nodes[1] == pytest.approx(160.0, abs=3.0)


def _peduncle(rng: np.random.Generator, panicle_from_mm: float, rachis_ratio: float, panicle_rgb: np.ndarray
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Arc lengths, radii and chromaticities of points on a peduncle (radius 1.7 mm, green) that
    becomes the panicle (radius x `rachis_ratio`, colour `panicle_rgb`) at `panicle_from_mm`."""
    s = np.sort(rng.uniform(0.0, 200.0, 4000))
    radius = np.where(s < panicle_from_mm, 1.7, 1.7 * rachis_ratio) + rng.normal(0.0, 0.05, len(s))
    rgb = np.where((s < panicle_from_mm)[:, None], np.array([0.36, 0.5, 0.2]), panicle_rgb)
    return s, radius, chromaticity(np.clip(rgb + rng.normal(0.0, 0.02, rgb.shape), 0.0, 1.0))


def test_the_panicle_base_is_where_the_colour_changes_even_when_its_first_branch_is_not_seen():
    """The panicle starts at s = 100 mm, where the peduncle turns the panicle's colour; its lowest
    branches lie against the flag leaf, so the first branching seen is at 160. The base is at 100,
    where the colour changes; without a colour change it is where the peduncle narrows to the
    rachis within collar_fit_mm before the first branching; with neither, the first branching,
    flagged."""
    params = tiller_params()
    rng = np.random.default_rng(5)
    pale = np.array([0.5, 0.55, 0.25])
    flags: list[str] = []
    s, radius, chroma = _peduncle(rng, 100.0, 1.0, pale)
    assert panicle_base_s(s, radius, chroma, 10.0, 160.0, params, flags) == pytest.approx(100.0, abs=3.0)
    s, radius, chroma = _peduncle(rng, 140.0, 0.6, np.array([0.36, 0.5, 0.2]))
    assert panicle_base_s(s, radius, chroma, 10.0, 160.0, params, flags) == pytest.approx(140.0, abs=2.0)
    assert flags == []
    s, radius, chroma = _peduncle(rng, 300.0, 1.0, pale)
    assert panicle_base_s(s, radius, chroma, 10.0, 160.0, params, flags) == 160.0
    assert flags == ["panicle_base_ambiguous"]


def test_a_colour_change_far_from_the_peduncles_narrowing_flags_the_panicle_base():
    """The peduncle narrows to the rachis at s = 140 mm. Where its colour changes there too, the
    base is at 140, unflagged; where the colour changes at 100 instead (as on a thinned cloud),
    the colour change is used but the two cues, 40 mm apart (more than panicle_base_cues_mm),
    flag the base."""
    params = tiller_params()
    pale = np.array([0.5, 0.55, 0.25])
    s, radius, chroma_140 = _peduncle(np.random.default_rng(7), 140.0, 0.6, pale)
    s_again, _, chroma_100 = _peduncle(np.random.default_rng(7), 100.0, 1.0, pale)
    assert np.array_equal(s, s_again)
    flags: list[str] = []
    assert panicle_base_s(s, radius, chroma_140, 10.0, 160.0, params, flags) == pytest.approx(140.0, abs=2.0)
    assert flags == []
    assert panicle_base_s(s, radius, chroma_100, 10.0, 160.0, params, flags) == pytest.approx(100.0, abs=3.0)
    assert flags == ["panicle_base_ambiguous"]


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


def test_a_blade_tip_cut_off_by_a_hole_flags_the_leaf_broken():
    """A 12 mm hole across the flag leaf's blade 18-30 mm from its tip leaves the tip a stray
    piece: the length found falls short, and says so."""
    scene = make_scene(np.random.default_rng(11), SceneSpec(tiller=BENT))
    tip, collar = scene.landmarks["flag_leaf_tip"], scene.landmarks["flag_leaf_collar"]
    along = (scene.points_mm - tip) @ ((tip - collar) / np.linalg.norm(tip - collar))
    near_tip = (scene.organ == "blade") & (np.linalg.norm(scene.points_mm - tip, axis=1) < 60.0)
    hole = near_tip & (along > -30.0) & (along < -18.0)
    result = measure_auto(scene.points_mm[~hole], scene.colors[~hole] / 255.0, tiller_params(), "holed blade")
    assert "leaf_broken" in result.traits["flag_leaf_length_cm"].flags
    assert result.traits["flag_leaf_length_cm"].value < 30.0 - 1.5  # the blade is 30 cm


def test_a_short_tip_piece_past_a_hole_flags_the_leaf_broken():
    """A 6 mm hole 8-14 mm from the flag leaf's tip leaves a tip piece too small to be bridged (the
    sparse strip that a thin tip's last centimetre comes out as): it lies on the blade's course
    past the tip found, so the length found, short, says so. Counting only pieces worth bridging
    missed it."""
    scene = make_scene(np.random.default_rng(11), SceneSpec(tiller=BENT))
    tip, collar = scene.landmarks["flag_leaf_tip"], scene.landmarks["flag_leaf_collar"]
    along = (scene.points_mm - tip) @ ((tip - collar) / np.linalg.norm(tip - collar))
    near_tip = (scene.organ == "blade") & (np.linalg.norm(scene.points_mm - tip, axis=1) < 60.0)
    hole = near_tip & (along > -14.0) & (along < -8.0)
    points, colors = scene.points_mm[~hole], scene.colors[~hole] / 255.0
    result = measure_auto(points, colors, tiller_params(), "tip piece")
    assert "leaf_broken" in result.traits["flag_leaf_length_cm"].flags
    assert result.traits["flag_leaf_length_cm"].value < 30.0 - 0.5  # the blade is 30 cm
    only_bridgeable = measure_auto(points, colors, tiller_params(tip_fragment_min_points=10**6), "tip piece")
    assert "leaf_broken" not in only_bridgeable.traits["flag_leaf_length_cm"].flags


@pytest.mark.parametrize("on_course", [True, False])
def test_stray_points_past_a_blade_tip_flag_it_broken_only_on_its_course(on_course):
    """Eight points 15-25 mm past the flag leaf's tip, scattered by 2 mm: on the blade's course
    they may be its tip, cut off (leaf_broken); 20 mm to its side they are the stray points that
    multi-view stereo scatters round a blade's edge (no flag)."""
    scene = make_scene(np.random.default_rng(11), SceneSpec(tiller=BENT))
    tip, collar = scene.landmarks["flag_leaf_tip"], scene.landmarks["flag_leaf_collar"]
    outwards = (tip - collar) / np.linalg.norm(tip - collar)
    side = np.cross(outwards, [1.0, 0.0, 0.0])
    side /= np.linalg.norm(side)
    strays = (tip + np.outer(np.linspace(15.0, 25.0, 8), outwards) + (0.0 if on_course else 20.0) * side
              + np.random.default_rng(1).normal(0.0, 2.0, (8, 3)))
    points = np.vstack([scene.points_mm, strays])
    colors = np.vstack([scene.colors, np.tile(scene.colors[:1], (8, 1))])
    result = measure_auto(points, colors / 255.0, tiller_params(), "blade with stray points")
    assert ("leaf_broken" in result.traits["flag_leaf_length_cm"].flags) == on_course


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


def test_without_leaves_the_panicle_base_is_past_halfway_not_a_pair_of_spurs_near_the_base():
    """A tiller stripped of its leaves, with two 70 mm spurs 150 mm below the clamp: the first
    branching beyond the last leaf would be the spurs; the panicle starts past halfway."""
    scene = make_scene(np.random.default_rng(3), SceneSpec(tiller=TillerSpec(leaves=()), rigid_transform=False))
    base, panicle_base = scene.landmarks["stem_base"], scene.landmarks["panicle_base"]
    down = (panicle_base - base) / np.linalg.norm(panicle_base - base)
    side = np.cross(down, [0.0, 0.0, 1.0]) / np.linalg.norm(np.cross(down, [0.0, 0.0, 1.0]))
    rng = np.random.default_rng(0)
    spurs = np.vstack([base + (150.0 + 12.0 * k) * down
                       + np.outer(rng.uniform(0.0, 70.0, 400), np.cos(np.radians(a)) * down + np.sin(np.radians(a)) * side)
                       + rng.normal(0.0, 0.6, (400, 3)) for k, a in enumerate((35.0, -35.0))])
    points = np.vstack([scene.points_mm, spurs])
    colors = np.vstack([scene.colors, np.tile(scene.colors[:1], (len(spurs), 1))])
    result = measure_auto(points, colors / 255.0, tiller_params(), "leafless tiller with spurs")
    truth = traits_from_landmarks(scene.landmarks)
    for name in ("panicle_length_cm", "stem_length_cm", "first_internode_length_cm"):
        assert result.traits[name].value == pytest.approx(truth[name], rel=0.05), name


def test_two_branches_where_the_panicle_is_missing_make_the_panicle_and_the_leaf_numbering_doubtful(upright_scene):
    """The panicle cut off and two 60 mm stubs left on the peduncle, 40 and 50 mm above its end
    (blades hanging past it, in a real cloud): they pass for a panicle's first branching, but a panicle has many
    branches, so its traits are flagged panicle_few_branches and the leaves, numbered from it,
    leaf_numbering_uncertain. The whole tiller's ten branches raise neither (see
    test_a_clean_hand_built_tiller_has_no_flags)."""
    scene = upright_scene
    keep = scene.organ != "panicle"
    base, panicle_base = scene.landmarks["stem_base"], scene.landmarks["panicle_base"]
    down = (panicle_base - base) / np.linalg.norm(panicle_base - base)
    side = np.cross(down, [0.0, 0.0, 1.0]) / np.linalg.norm(np.cross(down, [0.0, 0.0, 1.0]))
    rng = np.random.default_rng(0)
    stubs = np.vstack([panicle_base - (40.0 + 10.0 * k) * down
                       + np.outer(rng.uniform(0.0, 60.0, 300), np.cos(np.radians(a)) * down + np.sin(np.radians(a)) * side)
                       + rng.normal(0.0, 0.6, (300, 3)) for k, a in enumerate((30.0, -30.0))])
    points = np.vstack([scene.points_mm[keep], stubs])
    colors = np.vstack([scene.colors[keep], np.tile(scene.colors[keep][:1], (len(stubs), 1))])
    result = measure_auto(points, colors / 255.0, tiller_params(), "panicle cut off, two stubs")
    for name in ("panicle_length_cm", "stem_length_cm", "tiller_length_cm", "first_internode_length_cm"):
        assert "panicle_few_branches" in result.traits[name].flags, name
    for name in ("flag_leaf_length_cm", "flag_leaf_angle_deg", "second_leaf_angle_deg", "third_leaf_angle_deg"):
        assert "leaf_numbering_uncertain" in result.traits[name].flags, name


def test_a_panicle_told_by_its_width_alone_makes_the_leaf_numbering_doubtful(upright_scene):
    """The panicle replaced by a 24 mm wide, 120 mm long tube of points at the peduncle's end (no
    branching): the axis is wide enough there to be taken for a panicle (panicle_base_ambiguous),
    but it might be anything bulky, so the leaves numbered from it are leaf_numbering_uncertain."""
    scene = upright_scene
    keep = scene.organ != "panicle"
    base, panicle_base = scene.landmarks["stem_base"], scene.landmarks["panicle_base"]
    down = (panicle_base - base) / np.linalg.norm(panicle_base - base)
    e1 = np.cross(down, [0.0, 0.0, 1.0]) / np.linalg.norm(np.cross(down, [0.0, 0.0, 1.0]))
    e2 = np.cross(down, e1)
    rng = np.random.default_rng(0)
    along, around = rng.uniform(0.0, 120.0, 6000), rng.uniform(0.0, 2 * np.pi, 6000)
    tube = (panicle_base + np.outer(along, down) + 12.0 * (np.outer(np.cos(around), e1) + np.outer(np.sin(around), e2))
            + rng.normal(0.0, 0.5, (6000, 3)))
    points = np.vstack([scene.points_mm[keep], tube])
    colors = np.vstack([scene.colors[keep], np.tile(scene.colors[keep][:1], (len(tube), 1))])
    result = measure_auto(points, colors / 255.0, tiller_params(), "bulky end, no branches")
    assert "panicle_base_ambiguous" in result.traits["panicle_length_cm"].flags
    for name in ("flag_leaf_length_cm", "flag_leaf_angle_deg", "second_leaf_angle_deg", "third_leaf_angle_deg"):
        assert "leaf_numbering_uncertain" in result.traits[name].flags, name


def _distance_to_segment(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    t = np.clip((points - a) @ (b - a) / ((b - a) @ (b - a)), 0.0, 1.0)
    return np.linalg.norm(points - (a + np.outer(t, b - a)), axis=1)


def test_a_lost_flag_blade_leaves_its_sheath_or_else_the_leaf_numbering_is_doubtful(upright_scene):
    """The flag leaf's blade lost (broken off, or merged into the panicle): leaf 2, whose collar is
    330 mm below the panicle base, is the first leaf found. The flag leaf's sheath is still there,
    between that collar and the panicle base, so it counts as the flag leaf: its traits are None,
    flagged blade_lost, and the first internode and leaf 2's angle are measured as on the whole
    scene. Where that sheath is not found either, no panicle is exserted that far above its flag
    leaf's collar, so the leaves are flagged leaf_numbering_uncertain."""
    scene = upright_scene
    marks = scene.landmarks
    near = {leaf: _distance_to_segment(scene.points_mm, marks[f"{leaf}_collar"], marks[f"{leaf}_tip"])
            for leaf in ("flag_leaf", "leaf2", "leaf3")}
    flag_blade = (scene.organ == "blade") & (near["flag_leaf"] < np.minimum(near["leaf2"], near["leaf3"]))
    keep = ~flag_blade
    points, colors = scene.points_mm[keep], scene.colors[keep] / 255.0
    truth = traits_from_landmarks(marks)
    result = measure_auto(points, colors, tiller_params(), "flag blade lost")
    for name in ("flag_leaf_length_cm", "flag_leaf_angle_deg"):
        assert result.traits[name].value is None and result.traits[name].flags == ("blade_lost",), name
    assert result.traits["first_internode_length_cm"].value == pytest.approx(truth["first_internode_length_cm"], rel=0.03)
    for name in ("second_leaf_angle_deg", "third_leaf_angle_deg"):
        assert result.traits[name].value == pytest.approx(truth[name], abs=2.0), name
        assert result.traits[name].flags == ("renumbered_past_lost_blade",), name
    no_sheath_search = tiller_params(bladeless_sheath_min_fit=1.0)
    result = measure_auto(points, colors, no_sheath_search, "flag blade and sheath lost")
    assert result.traits["flag_leaf_angle_deg"].value == pytest.approx(35.0, abs=3.0)  # leaf 2's
    for name in ("flag_leaf_length_cm", "flag_leaf_angle_deg", "second_leaf_angle_deg"):
        assert "leaf_numbering_uncertain" in result.traits[name].flags, name
