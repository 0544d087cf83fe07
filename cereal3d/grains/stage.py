"""Where grains sit on the scanner's stage: the 6 x 4 + 1 grid, or one object alone.

Stage coordinates, in mm, seen from above: x grows with the column (column 1 on the left), y grows
towards row 1 (row 1 at the top), the origin is the centroid of the grid's rows x columns
positions, and z points up from the stage plate. The single grain sits one pitch beyond the grid
(by default above row 1, over column 1): it breaks every symmetry of the grid, so a scan's
orientation on the stage, and with it every grain's position, is unambiguous. A scan may hold a
smaller grid of its own (layout `RxC`, e.g. `2x2`: R rows of C columns plus the single grain, at
the same pitch), as a few grains of one landrace need no 25-position plate.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any

import pandas as pd

#: Layout names of the grain-scan sheet: the grid of rows x columns plus the single grain, or
#: one object alone (the reference sphere) at the origin; `RxC` is a grid of R rows and C columns
#: (and the single grain) in place of the configured one.
GRID = "grid"
SINGLE = "single"
LAYOUTS = (GRID, SINGLE, "RxC")
SIZED_GRID = re.compile(r"^([1-9][0-9]*)x([1-9][0-9]*)$")

#: Columns of a positions table.
POSITION_COLUMNS = ("position", "row", "column", "x_mm", "y_mm")


@dataclass(frozen=True)
class StageLayout:
    """The grid: `rows` x `columns` positions `pitch_mm` apart, plus the single grain at
    (`single_row`, `single_column`), a row or column index outside the grid on one side."""

    rows: int
    columns: int
    pitch_mm: float
    single_row: int
    single_column: int

    @classmethod
    def from_config(cls, cfg: Mapping[str, Any]) -> StageLayout:
        """From the config's `grains.layout` section (see config/README.md)."""
        layout = cls(
            rows=int(cfg["rows"]),
            columns=int(cfg["columns"]),
            pitch_mm=float(cfg["pitch_mm"]),
            single_row=int(cfg["single_row"]),
            single_column=int(cfg["single_column"]),
        )
        inside = (
            1 <= layout.single_row <= layout.rows and 1 <= layout.single_column <= layout.columns
        )
        if inside:
            raise ValueError(
                f"config grains.layout: the single grain at row {layout.single_row}, column "
                f"{layout.single_column} is inside the {layout.rows} x {layout.columns} grid; "
                "put it one row or column outside (e.g. single_row: 0)"
            )
        return layout

    @property
    def n_positions(self) -> int:
        return self.rows * self.columns + 1

    def positions(self, layout: str = GRID) -> pd.DataFrame:
        """The positions of a layout (GRID or SINGLE), one row each (POSITION_COLUMNS).

        GRID: positions 1 .. rows x columns row by row (row 1: 1 .. columns), then the single
        grain as the last position. SINGLE: position 1, row 1, column 1 at the origin.
        """
        if layout == SINGLE:
            return pd.DataFrame([(1, 1, 1, 0.0, 0.0)], columns=list(POSITION_COLUMNS))
        sized = SIZED_GRID.match(layout)
        if sized:
            return self.resized(int(sized[1]), int(sized[2])).positions(GRID)
        if layout != GRID:
            raise ValueError(f"unknown stage layout {layout!r}; use one of {', '.join(LAYOUTS)}")
        cells = [(r, c) for r in range(1, self.rows + 1) for c in range(1, self.columns + 1)]
        cells.append((self.single_row, self.single_column))
        return pd.DataFrame(
            [(i, r, c, *self.stage_xy(r, c)) for i, (r, c) in enumerate(cells, start=1)],
            columns=list(POSITION_COLUMNS),
        )

    def resized(self, rows: int, columns: int) -> StageLayout:
        """This layout with a grid of `rows` x `columns` (the single grain still outside it)."""
        layout = replace(self, rows=rows, columns=columns)
        if 1 <= layout.single_row <= rows and 1 <= layout.single_column <= columns:
            raise ValueError(f"a {rows}x{columns} grid holds the single grain's position; put it "
                             "outside (grains.layout.single_row: 0)")
        return layout

    def stage_xy(self, row: int, column: int) -> tuple[float, float]:
        """Stage coordinates (x_mm, y_mm) of a (row, column) cell, indices from 1."""
        x = (column - (self.columns + 1) / 2) * self.pitch_mm
        y = ((self.rows + 1) / 2 - row) * self.pitch_mm
        return float(x), float(y)
