"""cereal3d.grid: the packed-key binning gives the cells np.unique(axis=0) gives, in its order."""

from __future__ import annotations

import numpy as np
import pytest

from cereal3d.grid import occupied_cells


def test_cells_are_those_of_unique_rows_in_the_same_order():
    points = np.random.default_rng(3).normal(0.0, 40.0, (20_000, 3)) - [500.0, 0.0, -300.0]
    keys = np.floor(points / 1.7).astype(np.int64)
    _, first, inverse, counts = np.unique(
        keys, axis=0, return_index=True, return_inverse=True, return_counts=True
    )
    cells = occupied_cells(points, 1.7)
    np.testing.assert_array_equal(cells.first, first)
    np.testing.assert_array_equal(cells.inverse, inverse.ravel())
    np.testing.assert_array_equal(cells.counts, counts)


def test_no_points_have_no_cells():
    assert len(occupied_cells(np.zeros((0, 3)), 1.0)) == 0


def test_a_point_absurdly_far_away_is_a_clear_error():
    points = np.array([[0.0, 0.0, 0.0], [1e22, 1e22, 1e22]])
    with pytest.raises(ValueError, match="too many to index"):
        occupied_cells(points, 1.0)
