"""The demo's landrace panel of grain scans: a small plate of each landrace's grains, drawn from its
genetic grain size, so that the GWAS on scanned grain traits can find the grain QTLs it carries.

The population (cereal3d/simulate/population.py) gives every landrace its true mean filled-grain
length and width (`grain_l_mm`, `grain_w_mm` in `population/truth/traits.tsv`). A landrace's plate
holds the grains of a base variety (its shape, thickness and share of unfilled grains) whose length
and width are drawn around the landrace's values, with the trait's `measurement_sd` as the spread
between grains. The plate is a small grid (sheet layout `RxC`): a few grains per landrace keep the
demo fast, and a landrace's mean over its filled grains still carries its genetic value.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any

import pandas as pd

from cereal3d.grains.stage import SIZED_GRID
from cereal3d.simulate.grain_scans import GrainScanSpec
from cereal3d.simulate.grain_shapes import VarietySpec
from cereal3d.simulate.population import GRAIN_TRAIT_PREFIX, landrace_ids

#: A panel scan is named for its landrace: `panel_L001`.
PANEL_SCAN_PREFIX = "panel_"
#: VarietySpec size fields and the grain-table columns whose landrace means the population gives.
SIZE_COLUMNS = {"length_mm": "l_mm", "width_mm": "w_mm", "thickness_mm": "h_mm"}


@dataclass(frozen=True)
class GrainPanelConfig:
    """The demo.grains.panel section (see config/README.md)."""

    n_landraces: int
    layout: str
    variety: str
    unfilled_fraction: float

    @classmethod
    def from_config(cls, cfg: Mapping[str, Any], varieties: Mapping[str, VarietySpec]) -> GrainPanelConfig:
        panel = cls(int(cfg["n_landraces"]), str(cfg["layout"]), str(cfg["variety"]),
                    float(cfg["unfilled_fraction"]))
        if panel.variety not in varieties:
            raise ValueError(f"config demo.grains.panel.variety {panel.variety!r} is not one of "
                             f"demo.grains.varieties ({', '.join(varieties)})")
        if not SIZED_GRID.match(panel.layout):
            raise ValueError(f"config demo.grains.panel.layout {panel.layout!r} is not RxC (e.g. 2x2)")
        return panel

    def scans(self) -> dict[str, str]:
        """Scan name -> landrace, for the first `n_landraces` landraces (L001 ..: their numbers are
        a random draw across the population's subpopulations)."""
        return {f"{PANEL_SCAN_PREFIX}{landrace}": landrace for landrace in landrace_ids(self.n_landraces)}


def landrace_variety(base: VarietySpec, truth: pd.Series, traits: Mapping[str, Mapping[str, Any]],
                     unfilled_fraction: float) -> VarietySpec:
    """`base` with the landrace's true mean size (its `truth` row of population/truth/traits.tsv)
    for every grain size the population simulates, each spread by its trait's `measurement_sd`."""
    sizes = {}
    for field, column in SIZE_COLUMNS.items():
        trait = GRAIN_TRAIT_PREFIX + column
        if trait in truth.index:
            sizes[field] = (float(truth[trait]), float(traits[trait]["measurement_sd"]))
    return replace(base, unfilled_fraction=unfilled_fraction, subspecies="", **sizes)


def panel_scan_spec(template: GrainScanSpec, panel: GrainPanelConfig) -> GrainScanSpec:
    """A landrace's plate from a plate `template` of its variety: the panel's small grid, no
    touching pair."""
    return replace(template, grid=panel.layout, touching=None)
