"""The stage layout: 6 x 4 + 1 positions, numbered row by row, the single grain breaking symmetry."""

from __future__ import annotations

import numpy as np
import pytest

from cereal3d.grains.stage import GRID, SINGLE, StageLayout
from fixtures.defaults import default_config



def _layout() -> StageLayout:
    return StageLayout.from_config(default_config()["grains"]["layout"])


def test_grid_positions_numbered_row_by_row_and_centred() -> None:
    positions = _layout().positions(GRID)
    assert list(positions["position"]) == list(range(1, 26))
    grid = positions.iloc[:24]
    assert list(grid["row"]) == [r for r in range(1, 5) for _ in range(6)]
    assert list(grid["column"]) == list(range(1, 7)) * 4
    assert grid[["x_mm", "y_mm"]].mean().to_numpy() == pytest.approx([0.0, 0.0])
    first, second, below = grid.iloc[0], grid.iloc[1], grid.iloc[6]
    assert second["x_mm"] - first["x_mm"] == pytest.approx(20.0)
    assert first["y_mm"] - below["y_mm"] == pytest.approx(20.0)


def test_single_grain_sits_one_pitch_above_row_1_over_column_1() -> None:
    positions = _layout().positions(GRID)
    single, corner = positions.iloc[24], positions.iloc[0]
    assert (single["row"], single["column"]) == (0, 1)
    assert (single["x_mm"], single["y_mm"]) == pytest.approx(
        (corner["x_mm"], corner["y_mm"] + 20.0)
    )
    # No rotation or mirror of the plane maps the 25 points onto themselves but the identity.
    xy = positions[["x_mm", "y_mm"]].to_numpy()
    for transform in ([[-1, 0], [0, -1]], [[-1, 0], [0, 1]], [[1, 0], [0, -1]]):
        image = (xy - xy.mean(axis=0)) @ np.array(transform) + xy.mean(axis=0)
        nearest = np.linalg.norm(image[:, None] - xy[None], axis=2).min(axis=1)
        assert nearest.max() > 1.0


def test_single_layout_is_one_object_at_the_origin() -> None:
    positions = _layout().positions(SINGLE)
    assert positions.to_dict("records") == [
        {"position": 1, "row": 1, "column": 1, "x_mm": 0.0, "y_mm": 0.0}
    ]


def test_single_grain_inside_the_grid_is_refused() -> None:
    cfg = {"rows": 4, "columns": 6, "pitch_mm": 20.0, "single_row": 2, "single_column": 3}
    with pytest.raises(ValueError, match="inside the 4 x 6 grid"):
        StageLayout.from_config(cfg)


def test_a_scan_of_its_own_grid_size_keeps_the_pitch_and_the_single_grain_beyond_row_1() -> None:
    layout = _layout()
    positions = layout.positions("2x2")
    assert positions["position"].tolist() == [1, 2, 3, 4, 5]
    assert positions[["row", "column"]].to_numpy().tolist() == [[1, 1], [1, 2], [2, 1], [2, 2], [0, 1]]
    assert np.allclose(positions[["x_mm", "y_mm"]].to_numpy()[:4].mean(axis=0), 0.0)
    assert positions.loc[1, "x_mm"] - positions.loc[0, "x_mm"] == pytest.approx(layout.pitch_mm)
    with pytest.raises(ValueError, match="unknown stage layout"):
        layout.positions("2by2")
