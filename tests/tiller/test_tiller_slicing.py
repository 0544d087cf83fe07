"""The skeleton's slicing phase, and the check that flags a trait where a third of a slice decides it."""

from __future__ import annotations

import numpy as np
import pytest

from cereal3d.errors import InputError
from cereal3d.tiller.measure import slicing_unstable
from cereal3d.tiller.skeleton import knn_graph, level_set_skeleton
from test_tiller_geometry import tiller_params


@pytest.mark.parametrize("phase_mm", [0.0, 1.0, 2.0])
def test_the_slices_are_cut_at_the_phase_and_every_slice_after(phase_mm):
    """A straight run of points from x = 0 (the root) to 30 mm: with 3 mm slices cut at
    phase + 3k, each point's level counts the cuts below it, and the first slice beyond the
    root's piece is centred 1.5 mm past the first cut."""
    x = np.arange(0.0, 30.0, 0.1)
    points = np.column_stack([x, np.zeros_like(x), np.zeros_like(x)])
    skel = level_set_skeleton(points, knn_graph(points, 4, 1.0), np.array([0]), 3.0, phase_mm)
    level = skel.level[skel.point_node]
    expected = np.floor((x - phase_mm + 1e-9) / 3.0).astype(int) + (phase_mm > 0)
    inside = np.abs((x - phase_mm) / 3.0 - np.round((x - phase_mm) / 3.0)) > 1e-6  # off the cuts themselves
    assert np.array_equal(level[inside], expected[inside])
    first = skel.positions[skel.level == 1][0, 0]
    assert first == pytest.approx((phase_mm if phase_mm else 3.0) + 1.45, abs=0.06)


def test_a_trait_that_a_later_cut_moves_past_its_tolerance_is_flagged():
    """Tolerances of 2 % and 3 degrees: 1.9 % and 2.9 degrees stay; 2.5 % and 3.2 degrees move;
    a trait one check lacks moves."""
    params = tiller_params(slicing_tolerance_rel=0.02, slicing_tolerance_deg=3.0)
    values = {"stem_length_cm": 100.0, "panicle_length_cm": 20.0, "first_internode_length_cm": 30.0,
              "flag_leaf_angle_deg": 20.0, "second_leaf_angle_deg": 40.0}
    checks = {"1": {"stem_length_cm": 101.9, "panicle_length_cm": 20.5, "first_internode_length_cm": 30.0,
                    "flag_leaf_angle_deg": 22.9, "second_leaf_angle_deg": 43.2},
              "2": {"stem_length_cm": 98.1, "panicle_length_cm": 20.0, "flag_leaf_angle_deg": 17.1,
                    "second_leaf_angle_deg": 40.0}}
    assert sorted(slicing_unstable(values, checks, params)) == ["first_internode_length_cm", "panicle_length_cm",
                                                                 "second_leaf_angle_deg"]
    assert slicing_unstable(values, {}, params) == []


@pytest.mark.parametrize("phases", [(3.0,), (1.0, 4.5), (-1.0,)])
def test_a_check_phase_outside_one_slice_is_a_config_error(phases):
    with pytest.raises(InputError, match="slicing_check_phases_mm"):
        tiller_params(slicing_check_phases_mm=phases)
