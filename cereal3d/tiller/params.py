"""The tiller stage's parameters, built from the validated config's `tiller` section.

Defaults live in the schema alone (config/schemas/config.schema.yaml); every field is documented
in config/README.md.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any

from cereal3d.errors import InputError


@dataclass(frozen=True)
class TillerParams:
    """The automatic mode's parameters (config `tiller.auto`), flat: the config's groups only
    organise the keys, whose names are unique across them."""

    # isolation
    voxel_mm: float
    wall_distance_mm: float
    wall_iterations: int
    wall_min_fraction: float
    front_min_mm: float
    front_max_mm: float
    extra_planes: int
    plane_min_extent_mm: float
    plane_min_fill: float
    plane_fill_cell_mm: float
    min_tiller_mm: float
    second_tiller_fraction: float
    fragment_gap_mm: float
    support_max_chroma: float
    support_max_colour_share: float
    colour_white_level: float
    white_balance: str
    white_balance_flag_above: float
    grey_stretch_fraction: float
    seed: int
    # skeleton
    knn: int
    link_mm: float
    min_component_points: int
    bridge_mm: float
    bridge_min_points: int
    slice_mm: float
    thick_mm: float
    thin_gap_mm: float
    thick_radius_mm: float
    thick_depth_mm: float
    bulky_width_mm: float
    end_radius_mm: float
    # axis
    axis_wide_ratio: float
    axis_round_ratio: float
    axis_tie_cos: float
    max_blade_like_axis_mm: float
    max_organ_to_stem: float
    clamp_grip_mm: float
    base_search_mm: float
    base_line_tol_mm: float
    base_wobble_mm: float
    # leaves
    min_leaf_mm: float
    long_leaf_mm: float
    blade_flatness: float
    blade_min_width_mm: float
    collar_fit_mm: float
    junction_slices_mm: float
    junction_offline_mm: float
    angle_arm_mm: float
    trace_step_mm: float
    trace_max_turn_deg: float
    max_leaf_angle_deg: float
    tip_fragment_min_points: int
    # panicle
    panicle_width_mm: float
    min_panicle_branches: int
    min_panicle_branch_mm: float
    panicle_tip_percentile: float
    panicle_cover_percentile: float
    panicle_cover_min_points: int
    panicle_base_cues_mm: float
    max_exsertion_mm: float
    # nodes
    node_window_mm: float
    node_min_internode_mm: float
    node_band_mm: float
    node_darkness: float
    node_swelling: float
    max_sheath_mm: float
    sheath_min_widening: float
    sheath_fit_margin: float
    sheath_colour_contrast: float
    sheath_colour_sharpness: float
    bladeless_sheath_min_mm: float
    bladeless_sheath_min_fit: float
    bladeless_sheath_doubt_fit: float
    # slicing_check
    slicing_check_phases_mm: tuple[float, ...]
    slicing_tolerance_rel: float
    slicing_tolerance_deg: float

    def __post_init__(self) -> None:
        if not all(0 < phase < self.slice_mm for phase in self.slicing_check_phases_mm):
            raise InputError("config tiller.auto.slicing_check.slicing_check_phases_mm",
                             f"{list(self.slicing_check_phases_mm)} holds a phase not between 0 and slice_mm "
                             f"({self.slice_mm:g} mm)", "give phases within one slice, e.g. a third and two "
                             "thirds of slice_mm, or [] for no check")

    @property
    def look_slices(self) -> int:
        """Skeleton slices over `collar_fit_mm` (at least two): how far a branch's direction or
        section is judged."""
        return max(2, int(round(self.collar_fit_mm / self.slice_mm)))

    @classmethod
    def from_config(cls, section: dict[str, Any]) -> TillerParams:
        """Take the fields of this dataclass from config["tiller"]["auto"], a mapping of groups
        (isolation, skeleton, axis, leaves, panicle, nodes, slicing_check) of keys."""
        flat = {key: value for group in section.values() for key, value in group.items()}
        return cls(**{f.name: tuple(v) if isinstance(v := flat[f.name], list) else v for f in fields(cls)})
