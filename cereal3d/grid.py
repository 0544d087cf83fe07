"""Points binned on a regular 3D grid: which occupied cell each point falls in.

`np.unique(keys, axis=0)` on integer cell coordinates does the same, but it sorts rows as
structured records, about ten times slower than sorting one integer key per point. The three
coordinates are packed into one int64 in row-major order, so cells come out in the same
(lexicographic) order as with `axis=0` and results do not change.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

_MAX_CELLS = 2**62  # packed keys stay well inside int64


@dataclass(frozen=True)
class Cells:
    """The occupied cells of a point set, in lexicographic order of their grid coordinates."""

    first: np.ndarray  # index of the first point in each cell
    inverse: np.ndarray  # cell of each point
    counts: np.ndarray  # points per cell

    def __len__(self) -> int:
        return len(self.counts)


def occupied_cells(points: np.ndarray, cell: float) -> Cells:
    """The cells of size `cell` that hold `points` (N x 3), and each point's cell."""
    scaled = np.floor(np.asarray(points, float).reshape(-1, 3) / cell)
    if len(scaled) == 0:
        empty = np.zeros(0, np.int64)
        return Cells(empty, empty, empty)
    lowest = scaled.min(axis=0)
    span = scaled.max(axis=0) - lowest + 1
    if not float(np.prod(span)) < _MAX_CELLS:  # also catches NaN and infinite coordinates
        raise ValueError(
            f"points span {span.tolist()} cells of {cell:g}: too many to index; the cloud holds "
            "points far outside the scene (or non-finite ones), or the cell size is far too small"
        )
    keys = (scaled - lowest).astype(np.int64)
    span = span.astype(np.int64)
    packed = (keys[:, 0] * span[1] + keys[:, 1]) * span[2] + keys[:, 2]
    _, first, inverse, counts = np.unique(
        packed, return_index=True, return_inverse=True, return_counts=True
    )
    return Cells(first, inverse.ravel(), counts)
