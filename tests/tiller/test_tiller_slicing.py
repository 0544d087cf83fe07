"""The skeleton's slicing phase, and the median of the slicings' readings (flagged where most of them do not agree with it)."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from cereal3d.errors import InputError
from cereal3d.tiller.slicings import Slicing, consensus, flags_most_slicings_raise
from cereal3d.tiller.skeleton import knn_graph, level_set_skeleton
from fixtures.tiller_hand_built import tiller_params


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


def test_a_trait_is_the_median_of_the_slicings_readings():
    """Five slicings: four first internodes within 3 % of each other and one 10 % longer (a node
    found a slice away) give their median, whatever the order of the readings; the four agree
    with it, the fifth does not, so the trait is not stable; the spread is the range of all five."""
    params = tiller_params(slicing_tolerance_rel=0.03)
    readings = [38.07, 34.4, 34.5, 34.45, 34.3]
    for order in ([0, 1, 2, 3, 4], [4, 2, 0, 3, 1], [1, 0, 3, 4, 2]):
        agreed = consensus([readings[i] for i in order], "first_internode_length_cm", params)
        assert not agreed.stable
        assert agreed.value == 34.45
        assert agreed.spread == pytest.approx(38.07 - 34.3)
        assert len(agreed.agreeing) == 4 and order.index(0) not in agreed.agreeing


def test_a_trait_is_stable_only_where_every_reading_agrees_with_the_median():
    """Two readings each found by two of five slicings, and one slicing without the trait: the
    median lies between them and no reading within 3 % of it: not stable (measure_auto flags it
    slicing_unstable). Four readings within 3 % and one slicing without the trait: stable; two of
    five: too few."""
    params = tiller_params(slicing_tolerance_rel=0.03)
    agreed = consensus([38.1, 34.4, None, 38.2, 34.5], "first_internode_length_cm", params)
    assert not agreed.stable and agreed.agreeing == ()
    assert agreed.value == pytest.approx(np.median([38.1, 34.4, 38.2, 34.5]))
    assert agreed.spread == pytest.approx(38.2 - 34.4)
    three_of_five = consensus([38.1, 34.4, None, 34.6, 34.5], "first_internode_length_cm", params)
    assert not three_of_five.stable and three_of_five.agreeing == (1, 3, 4)
    four_of_five = consensus([34.7, 34.4, None, 34.6, 34.5], "first_internode_length_cm", params)
    assert four_of_five.stable and four_of_five.agreeing == (0, 1, 3, 4)
    two_of_five = consensus([None, 34.4, None, None, 34.5], "first_internode_length_cm", params)
    assert not two_of_five.stable


def test_angles_agree_within_the_tolerance_in_degrees():
    """Angles agree within slicing_tolerance_deg (5 degrees here): 20, 22.9 and 24.5 with their
    median 24.5, 40 and 41 do not; 20.5 to 28 all lie within 5 degrees of their median 24.5."""
    params = tiller_params(slicing_tolerance_deg=5.0)
    agreed = consensus([40.0, 20.0, 22.9, 41.0, 24.5], "flag_leaf_angle_deg", params)
    assert not agreed.stable and agreed.agreeing == (1, 2, 4)
    assert agreed.value == 24.5
    assert consensus([28.0, 20.5, 26.0, 22.0, 24.5], "flag_leaf_angle_deg", params).stable


def test_one_reading_has_no_spread_and_none_has_no_value():
    params = tiller_params()
    one = consensus([12.0], "panicle_length_cm", params)
    assert (one.value, one.spread, one.stable) == (12.0, None, True)
    assert consensus([None, None, None], "panicle_length_cm", params).value is None


@pytest.mark.parametrize("phases", [(3.0,), (1.0, 4.5), (-1.0,)])
def test_a_check_phase_outside_one_slice_is_a_config_error(phases):
    with pytest.raises(InputError, match="slicing_check_phases_mm"):
        tiller_params(slicing_check_phases_mm=phases)


def test_a_doubt_most_slicings_raise_is_kept_whichever_slicing_gives_the_landmarks():
    """Five slicings: three flag the leaf numbering, one a node, one found no organs. The doubt of
    three of the four with organs is kept; one slicing's doubt is not."""
    def slicing(flags):
        return Slicing(0.0, None if flags is None else SimpleNamespace(flags=flags), {})

    slicings = [slicing({"leaf_2": ("leaf_numbering_uncertain",)}),
                slicing({"leaf_2": ("leaf_numbering_uncertain",), "node_1": ("node_1_uncertain",)}),
                slicing({}), slicing({"leaf_2": ("leaf_numbering_uncertain",)}), slicing(None)]
    assert flags_most_slicings_raise(slicings) == {"leaf_2": ("leaf_numbering_uncertain",)}
    assert flags_most_slicings_raise(slicings[:2]) == {
        "leaf_2": ("leaf_numbering_uncertain",), "node_1": ("node_1_uncertain",)}
