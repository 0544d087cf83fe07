"""The grain stage's parameters, taken from the validated config's `grains:` section."""

from __future__ import annotations

import dataclasses
from typing import Any


@dataclasses.dataclass(frozen=True)
class GrainParams:
    """Every value comes from the validated config (defaults: config/schemas/config.schema.yaml)."""

    min_scan_points: int
    voxel_mm: float
    outlier_neighbours: int
    outlier_std: float
    plane_distance_mm: float
    plane_iterations: int
    plane_min_fraction: float
    above_plane_mm: float
    cluster_eps_mm: float
    min_grain_points: int
    min_grain_height_mm: float
    max_grain_height_mm: float
    max_grain_width_mm: float
    match_tolerance_mm: float
    merged_area_ratio: float
    edge_margin_mm: float
    fit_neighbours: int
    smooth_passes: int
    mesh_azimuth: int
    mesh_polar: int
    min_coverage: float
    seed: int

    @classmethod
    def from_config(cls, cfg: dict[str, Any]) -> "GrainParams":
        """From the `grains` config section (every field required; the schema holds the defaults)."""
        return cls(**{field.name: cfg[field.name] for field in dataclasses.fields(cls)})
