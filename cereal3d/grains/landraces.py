"""Grain traits averaged per landrace (the grain-scan sheet's `landrace` column), for the GWAS.

Which grains count: those of scans with a landrace, without any QC flag (a grain missing from its
position, displaced, not a grain, cut by the scan's edge, split from a touching neighbour, with low
coverage or an extrapolated bottom is not measured well enough to stand for its landrace) and, with
`fill: filled`, labelled filled in its scan's labels file: an unfilled grain is thinner and dented,
so it would pull the landrace's width and thickness down by its share, and a grain of unknown fill
could be either. A landrace with fewer counted grains than `min_grains` gets no value (NA), not a
mean of one or two grains; every landrace's counts stand beside its means, so a missing value
always has its reason in the table.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import pandas as pd

from cereal3d.errors import InputError

#: A grain trait enters the GWAS as `grain_` + its grain-table column (`grain_l_mm`).
GWAS_TRAIT_PREFIX = "grain_"
FILL_RULES = ("filled", "any")
#: Per landrace: scans, grains counted, unflagged grains labelled unfilled and without a label
#: (both left out under `fill: filled`) and flagged grains (always left out).
COUNT_COLUMNS = ("n_scans", "n_grains", "n_unfilled", "n_fill_unknown", "n_flagged")


@dataclass(frozen=True)
class LandraceMeanRules:
    """The `grains.landrace_means` settings."""

    traits: tuple[str, ...]  # grain-table columns
    min_grains: int
    fill: str  # "filled": grains labelled filled only; "any": every unflagged grain

    @classmethod
    def from_config(cls, cfg: Mapping[str, Any]) -> LandraceMeanRules:
        if cfg["fill"] not in FILL_RULES:
            raise ValueError(f"grains.landrace_means.fill must be one of {FILL_RULES}")
        return cls(tuple(cfg["traits"]), int(cfg["min_grains"]), str(cfg["fill"]))

    @property
    def gwas_traits(self) -> list[str]:
        return [gwas_trait(trait) for trait in self.traits]


def gwas_trait(column: str) -> str:
    """The GWAS trait name of a grain-table column: `l_mm` -> `grain_l_mm`."""
    return GWAS_TRAIT_PREFIX + column


def landrace_means(grains: pd.DataFrame, rules: LandraceMeanRules, source: str) -> pd.DataFrame:
    """One row per landrace of the grain table `grains` (read from `source`): COUNT_COLUMNS, then
    the mean of each trait over the counted grains as `grain_<trait>`, NA where fewer than
    `rules.min_grains` grains count. Grains of scans without a landrace are not in it."""
    missing = [c for c in ("scan", "landrace", "filled", "flags", *rules.traits) if c not in grains.columns]
    if missing:
        raise InputError(source, f"has no column(s) {', '.join(missing)}",
                         "use the grain_traits.tsv that the grains stage writes, or fix "
                         "grains.landrace_means.traits (columns of that table)")
    landrace = grains["landrace"].fillna("").astype(str).str.strip()
    table = grains[landrace != ""].assign(landrace=landrace[landrace != ""])
    fill = table["filled"].fillna("").astype(str).str.strip()
    flagged = table["flags"].fillna("").astype(str).str.strip() != ""
    unfilled = ~flagged & (fill == "unfilled")
    unknown = ~flagged & (fill == "")
    counted = ~flagged & ((fill == "filled") if rules.fill == "filled" else True)
    values = table[list(rules.traits)].apply(pd.to_numeric, errors="coerce").where(counted)
    by = table["landrace"]
    result = pd.DataFrame({
        "n_scans": table.groupby(by)["scan"].nunique(),
        "n_grains": counted.groupby(by).sum(),
        "n_unfilled": unfilled.groupby(by).sum(),
        "n_fill_unknown": unknown.groupby(by).sum(),
        "n_flagged": flagged.groupby(by).sum(),
    })
    means = values.groupby(by).mean().where(result["n_grains"] >= rules.min_grains, axis=0)
    result[rules.gwas_traits] = means[list(rules.traits)].to_numpy()
    return result.rename_axis("landrace").reset_index()
