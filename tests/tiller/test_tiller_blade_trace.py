"""A flag blade that runs through the panicle, followed along its own course (cereal3d.tiller.blade_trace),
and the collar of a leaf at a small angle."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from cereal3d.tiller.landmarks import traits_from_landmarks
from fixtures.tiller_clouds import simulated_scene_cloud
from cereal3d.tiller import measure_auto
from cereal3d.tiller.blade_trace import trace_course, traced_blade
from cereal3d.tiller.isolate import isolate_tiller
from cereal3d.tiller.slicings import skeleton_from_base
from cereal3d.tiller.organs import find_organs
from cereal3d.tiller.polyline import project_on_polyline
from cereal3d.tiller.skeleton import Skeleton
from conftest import small_capture_config
from test_tiller_auto import ERECT_FLAG_LEAF
from fixtures.tiller_hand_built import tiller_params

#: Drawn around the small capture's traits (a bench draw): a 27 cm flag leaf at 20 degrees whose
#: blade the skeleton loses in the panicle in the draws below.
FLAG_ACROSS_PANICLE = {"flag_leaf_length_cm": 27.06, "panicle_length_cm": 18.59, "first_internode_length_cm": 34.05,
                       "stem_length_cm": 89.09, "flag_leaf_angle_deg": 19.57, "second_leaf_angle_deg": 35.86,
                       "third_leaf_angle_deg": 41.54}


def _line(start: np.ndarray, direction_deg: tuple[float, float], length_mm: float) -> np.ndarray:
    """Nodes every 3 mm from `start`, at (polar angle from -z, azimuth) in degrees."""
    polar, azimuth = np.radians(direction_deg)
    unit = np.array([np.sin(polar) * np.cos(azimuth), np.sin(polar) * np.sin(azimuth), -np.cos(polar)])
    return start + np.outer(np.arange(0.0, length_mm, 3.0), unit)


def _nodes_only(positions: np.ndarray) -> Skeleton:
    """A skeleton of these node positions (the course is followed by position alone)."""
    n = len(positions)
    zeros = np.zeros(n)
    return Skeleton(positions, np.full(n, -1), np.zeros(n, int), zeros, np.ones(n, int), np.ones((n, 3)),
                    np.arange(n), zeros)


def test_the_course_goes_on_through_the_branches_it_crosses_to_the_blade_tip():
    """The axis hangs down the z axis; a blade leaves it at 10 degrees and runs 300 mm. From 150 mm
    down, panicle branches leave the axis every 15 mm at 35 degrees, round the compass, and one runs
    off the blade's own course at 18 degrees where the blade crosses it. Followed from its first
    30 mm, the course ends at the blade's tip, not on a branch, and never takes an axis node."""
    axis = _line(np.zeros(3), (0.0, 0.0), 450.0)
    blade = _line(np.array([3.0, 0.0, -20.0]), (10.0, 0.0), 300.0)
    branches = [_line(np.array([0.0, 0.0, -z]), (35.0, 47.0 * k), 90.0) for k, z in enumerate(range(150, 420, 15))]
    crossing = blade[60]
    decoy = _line(crossing, (28.0, 0.0), 80.0)[1:]
    positions = np.vstack([axis, blade, *branches, decoy])
    skel = _nodes_only(positions)
    axis_nodes = np.arange(len(axis))
    first = len(axis) + np.arange(10)
    course = trace_course(skel, first, axis_nodes, tiller_params())
    assert np.linalg.norm(course[-1] - blade[-1]) < 3.0
    _, off_blade = project_on_polyline(blade, course)
    assert off_blade.max() < 1.0  # every step on the blade
    shorter = np.vstack([axis, blade[:70], *branches, decoy])
    course = trace_course(_nodes_only(shorter), first, axis_nodes, tiller_params())
    assert np.linalg.norm(course[-1] - blade[69]) < 3.0  # where the blade ends, no branch carries it on


def test_a_skeleton_leaf_holding_panicle_branches_besides_its_blade_gives_them_back():
    """The blade and branches of the test above, a point at every node. Where the skeleton's leaf
    is the blade alone, the course reaches no farther and holds as much: the skeleton's leaf is
    kept (None). Where it also holds the panicle branches the blade touched (the geodesics reached
    them through it), reaching as far as the blade but with more than twice its points, the blade
    followed along its course is taken: the blade's points, and hardly any of the branches'."""
    axis = _line(np.zeros(3), (0.0, 0.0), 450.0)
    blade = _line(np.array([3.0, 0.0, -20.0]), (10.0, 0.0), 300.0)
    branches = [_line(np.array([0.0, 0.0, -z]), (35.0, 47.0 * k), 90.0) for k, z in enumerate(range(150, 420, 15))]
    positions = np.vstack([axis, blade, *branches])
    n_axis, n_blade = len(axis), len(blade)
    blade_nodes = n_axis + np.arange(n_blade)
    geodesic = np.zeros(len(positions))
    geodesic[blade_nodes] = 3.0 * np.arange(n_blade)
    skel = replace(_nodes_only(positions), geodesic_mm=geodesic)  # the leaf's path runs from its collar out
    params, collar, axis_nodes = tiller_params(), blade[0], np.arange(n_axis)
    whole = traced_blade(positions, skel, blade_nodes, positions[blade_nodes], collar, axis_nodes, params)
    assert whole is None
    touched = np.vstack(branches[:6])  # those leaving the axis 150 to 225 mm down, all nearer the collar than the blade's tip
    assert np.linalg.norm(touched - collar, axis=1).max() < np.linalg.norm(blade[-1] - collar)
    held = np.vstack([blade, touched])
    traced = traced_blade(positions, skel, blade_nodes, held, collar, axis_nodes, params)
    assert traced is not None
    on_blade = np.isin(traced, blade_nodes)
    assert on_blade.mean() >= 0.95 and np.isin(blade_nodes, traced).mean() >= 0.95


@pytest.mark.parametrize("seed", [2, 6])
def test_a_flag_blade_lost_in_the_panicle_is_followed_to_its_tip(seed):
    """In these draws the skeleton's flag leaf runs on into a panicle branch where the blade
    touches the panicle, and its far end gives the flag leaf 12 % and 19 % short. Followed along
    its course, the flag leaf and the panicle are within 3 % of the truth, still flagged
    leaf_touches_panicle."""
    cloud = simulated_scene_cloud(np.random.default_rng(seed), FLAG_ACROSS_PANICLE, small_capture_config()["capture"])
    traits = measure_auto(cloud.points_mm, cloud.colors / 255.0, tiller_params(), "flag across panicle").traits
    truth = traits_from_landmarks(cloud.landmarks)
    for name in ("flag_leaf_length_cm", "panicle_length_cm"):
        assert traits[name].value == pytest.approx(truth[name], rel=0.03), name
    assert "leaf_touches_panicle" in traits["flag_leaf_length_cm"].flags


@pytest.mark.parametrize("seed", [1, 3])
def test_the_collar_of_a_flag_leaf_at_10_degrees_is_found_within_5_mm(seed):
    """D01's tiller, a flag leaf at 10 degrees. Where the blade's first stretch crosses the axis
    lies 10 to 13 mm before its collar in these draws, and where its level sets split off 10 to
    14 mm past it; halfway, the collar is within 5 mm along the stem."""
    cloud = simulated_scene_cloud(np.random.default_rng(seed), ERECT_FLAG_LEAF, small_capture_config()["capture"])
    params = tiller_params()
    iso = isolate_tiller(cloud.points_mm, cloud.colors / 255.0, params, "erect flag leaf")
    organs = find_organs(iso.points_mm, iso.colors, skeleton_from_base(iso.points_mm, iso.base_mm, params), params)
    truth = cloud.landmarks
    up = truth["flag_leaf_stem"] - truth["flag_leaf_collar"]
    along = (organs.landmarks["flag_leaf_collar"] - truth["flag_leaf_collar"]) @ (up / np.linalg.norm(up))
    assert abs(along) < 5.0
