"""Leaves on hand-built clouds: split blades joined, broken tips flagged, a lost blade's sheath kept."""

from __future__ import annotations

import numpy as np
import pytest

from cereal3d.tiller.landmarks import traits_from_landmarks
from cereal3d.tiller import measure_auto
from cereal3d.tiller.leaves import Leaf, join_split_blades
from fixtures.tiller_clouds import SceneSpec, make_scene
from fixtures.tiller_hand_built import BENT, chain_skeleton, distance_to_segment, tiller_params


def test_a_blade_split_where_it_touches_the_panicle_is_one_leaf_from_its_collar():
    """The upper part runs from the collar to where the blade meets the panicle; the lower part
    was reached through the panicle and joins the axis farther on. A leaf elsewhere stays apart."""
    blade = np.stack([np.zeros(40), np.zeros(40), -5.0 * np.arange(40)], axis=1)  # 195 mm, 5 mm steps
    skel = chain_skeleton(blade)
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
    skel = chain_skeleton(np.vstack([blade, off]))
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


def test_a_lost_flag_blade_leaves_its_sheath_or_else_the_leaf_numbering_is_doubtful(upright_scene):
    """The flag leaf's blade lost (broken off, or merged into the panicle): leaf 2, whose collar is
    330 mm below the panicle base, is the first leaf found. The flag leaf's sheath is still there,
    between that collar and the panicle base, so it counts as the flag leaf: its traits are None,
    flagged blade_lost, and the first internode and leaf 2's angle are measured as on the whole
    scene. Where that sheath is not found either, no panicle is exserted that far above its flag
    leaf's collar, so the leaves are flagged leaf_numbering_uncertain."""
    scene = upright_scene
    marks = scene.landmarks
    near = {leaf: distance_to_segment(scene.points_mm, marks[f"{leaf}_collar"], marks[f"{leaf}_tip"])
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
