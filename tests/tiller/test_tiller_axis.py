"""The main axis on hand-built skeletons: where the stem starts, which branch the axis follows."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from cereal3d.tiller.landmarks import traits_from_landmarks
from cereal3d.tiller import measure_auto
from cereal3d.tiller.main_axis import blade_like_run_mm, main_axis, stem_start
from cereal3d.tiller.skeleton import Skeleton
from fixtures.tiller_clouds import LeafSpec, SceneSpec, TillerSpec, make_scene
from fixtures.tiller_hand_built import chain_skeleton, first_look_flags, tiller_params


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
        skel = replace(chain_skeleton(points), widths_mm=widths)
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
