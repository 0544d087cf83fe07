"""Is a scaled model the size of a tiller scene? A check that no depth-unit slip goes unflagged.

A depth frame in other units than mm (quarter-millimetres, tenths) gives a KDE as sharp as a good
one and a narrow CI, so the estimate's own flags cannot see it; the scaled model is then a few
times too large or small. The scene (tiller, clamp and the marker wall behind it) is about a metre
across, so its size in mm tells. The size is the 5-95 % span of the sparse points along their
principal axis, robust to a few stray points far out.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np


def scene_extent(xyz: np.ndarray) -> float:
    """The 5-95 % span of the points `xyz` (n, 3) along their principal axis (their units)."""
    if len(xyz) < 2:
        return 0.0
    centred = xyz - np.median(xyz, axis=0)
    axis = np.linalg.svd(centred, full_matrices=False)[2][0]
    low, high = np.percentile(centred @ axis, [5.0, 95.0])
    return float(high - low)


@dataclass(frozen=True)
class SceneSize:
    """The plausible size of a tiller scene (config `scale.flags.scene_extent_mm`)."""

    min_mm: float
    max_mm: float

    @classmethod
    def from_config(cls, cfg: Mapping[str, Any]) -> SceneSize:
        extent = cfg["flags"]["scene_extent_mm"]
        return cls(min_mm=float(extent["min"]), max_mm=float(extent["max"]))

    def flags(self, extent_mm: float) -> tuple[str, ...]:
        """('model_size_implausible',) when `extent_mm` is outside the range, else ()."""
        return () if self.min_mm <= extent_mm <= self.max_mm else ("model_size_implausible",)
