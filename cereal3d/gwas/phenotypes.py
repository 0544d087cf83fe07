"""The GWAS phenotype table: one row per landrace, assembled from measured and external traits.

Measured tiller traits (one row per capture, with `<trait>_flags` columns) are averaged per
landrace after dropping flagged values, beside the measured grain traits (already one row per
landrace, `grain_<trait>`: cereal3d/grains/landraces.py); an optional external table (one row per landrace) is merged
in, either side taking precedence; then statistical outliers are dropped per trait. Every value
dropped is recorded with its reason, so the cleaning can be reported. Landrace IDs must be in the
.fam, and a value that is not a number is an error, never a silent zero (GEMMA's habit).
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from cereal3d.errors import InputError

DROPPED_COLUMNS = ["landrace", "sample", "trait", "value", "reason"]
OUTLIER_METHODS = ("none", "sd", "mad")
#: scales a median absolute deviation to a normal SD
MAD_TO_SD = 1.4826


@dataclass(frozen=True)
class CleaningRules:
    """The `gwas.phenotypes` cleaning settings."""

    missing_values: tuple[str, ...]
    physical_ranges: Mapping[str, tuple[float, float]]  # unit suffix -> (low, high)
    drop_flagged: bool
    outlier_method: str
    outlier_threshold: float
    precedence: str  # "measured" or "external": whose value wins for a landrace in both

    @classmethod
    def from_config(cls, cfg: dict[str, Any]) -> "CleaningRules":
        if cfg["outliers"]["method"] not in OUTLIER_METHODS:
            raise ValueError(f"gwas.phenotypes.outliers.method must be one of {OUTLIER_METHODS}")
        ranges = {unit: (-np.inf if low is None else float(low), np.inf if high is None else float(high))
                  for unit, (low, high) in cfg["physical_ranges"].items()}
        return cls(missing_values=tuple(str(v) for v in cfg["missing_values"]),
                   physical_ranges=ranges, drop_flagged=cfg["drop_flagged"], outlier_method=cfg["outliers"]["method"],
                   outlier_threshold=float(cfg["outliers"]["threshold"]),
                   precedence=cfg["precedence"])


    def outlier_rule(self) -> str:
        """The outlier rule in words, for the log (GEMMA itself drops no outlier)."""
        if self.outlier_method == "none":
            return "no outlier removal"
        centre, spread = ("mean", "SD") if self.outlier_method == "sd" else ("median", "robust SD")
        return f"values beyond {centre} +- {self.outlier_threshold:g} {spread} dropped per trait"


@dataclass(frozen=True)
class PhenotypeTable:
    values: pd.DataFrame  # landrace + one float column per trait (NaN = missing)
    dropped: pd.DataFrame  # DROPPED_COLUMNS: every value removed, with why
    n_from_measured: dict[str, int]  # per trait, landraces whose value came from captures or scans


def physical_range(trait: str, ranges: Mapping[str, tuple[float, float]]) -> tuple[float, float] | None:
    """The (low, high) a trait's values must lie in, from its unit suffix (`_cm`, `_deg`, ...).

    None for a trait whose name ends in no unit listed in `ranges`.
    """
    unit = trait.rsplit("_", 1)[-1]
    return ranges.get(unit) if "_" in trait else None


def missing_mask(text: pd.Series, missing_values: tuple[str, ...]) -> pd.Series:
    """Which cells are missing: empty, a text code (any case), or a number equal to a numeric code.

    Numeric codes are compared as numbers, so `-9`, `-9.0` and `-9e0` are all the code -9.
    """
    numeric_codes, text_codes = [], []
    for code in missing_values:
        value = pd.to_numeric(code, errors="coerce")
        (numeric_codes if np.isfinite(value) else text_codes).append(code)
    numbers = pd.to_numeric(text, errors="coerce")
    return ((text == "") | text.str.lower().isin([c.lower() for c in text_codes])
            | numbers.isin([float(c) for c in numeric_codes]))


def read_numeric_table(
    path: str | os.PathLike, traits: list[str], missing_values: tuple[str, ...],
    ranges: Mapping[str, tuple[float, float]], required: list[str] | None = None,
) -> pd.DataFrame:
    """Read a TSV with a landrace column; trait columns parsed as numbers, or an error naming them.

    Cells listed in `missing_values` (and empty cells) are missing. A value that is not a finite
    number, or lies outside its trait's physical range (`physical_range`), is an error naming its
    line and column. Trait columns absent from the file are added as missing; `required` columns
    must be present.
    """
    raw = pd.read_csv(path, sep="\t", dtype=str, keep_default_na=False)
    for column in ["landrace", *(required or [])]:
        if column not in raw.columns:
            raise InputError(str(path), f"has no '{column}' column",
                             "add it (one row per landrace, IDs as in the .fam)")
    table = raw.copy()
    bad, outside = [], []
    for trait in traits:
        if trait not in raw.columns:
            table[trait] = np.nan
            continue
        text = raw[trait].str.strip()
        missing = missing_mask(text, missing_values).to_numpy()
        numbers = pd.to_numeric(text.where(~missing), errors="coerce").astype(float).to_numpy()
        for row in np.flatnonzero(~np.isfinite(numbers) & ~missing):
            bad.append(f"line {row + 2} column {trait}: '{raw[trait].iloc[row]}'")
        limits = physical_range(trait, ranges)
        if limits is not None:
            low, high = limits
            for row in np.flatnonzero((numbers < low) | (numbers > high)):
                outside.append(f"line {row + 2} column {trait}: {raw[trait].iloc[row]} "
                               f"(not in {low:g} to {high:g})")
        table[trait] = numbers
    if bad or outside:
        problems = [f"{len(found)} value(s) {what} ({'; '.join(found[:10])}"
                    + (", ..." if len(found) > 10 else "") + ")"
                    for found, what in ((bad, "are not numbers"),
                                        (outside, "lie outside their trait's physical range"))
                    if found]
        raise InputError(
            str(path), " and ".join(problems),
            f"correct them, or leave the cell empty (or one of {', '.join(missing_values)}) if "
            "missing; ranges by unit are gwas.phenotypes.physical_ranges",
        )
    return table


def measured_means(
    captures: pd.DataFrame, traits: list[str], drop_flagged: bool
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Per-landrace means over captures, after dropping flagged values; (means, dropped)."""
    dropped = []
    values = captures.copy()
    for trait in traits:
        flags_column = f"{trait}_flags"
        if not drop_flagged or flags_column not in values.columns:
            continue
        flags = values[flags_column].fillna("").astype(str).str.strip()
        flagged = (flags != "") & values[trait].notna()
        for row in values[flagged].itertuples():
            dropped.append({"landrace": row.landrace, "sample": getattr(row, "sample", ""),
                            "trait": trait, "value": getattr(row, trait),
                            "reason": f"QC flags: {flags[row.Index]}"})
        values.loc[flagged, trait] = np.nan
    means = values.groupby("landrace", sort=True)[traits].mean().reset_index()
    return means, pd.DataFrame(dropped, columns=DROPPED_COLUMNS)


def merge(measured: pd.DataFrame | None, external: pd.DataFrame | None, traits: list[str],
          precedence: str) -> tuple[pd.DataFrame, dict[str, int]]:
    """One row per landrace: the `precedence` source's value where it has one, else the other's.

    Also returns, per trait, how many landraces got their value from the measured captures.
    """
    sources = {name: table.set_index("landrace")[traits]
               for name, table in (("measured", measured), ("external", external)) if table is not None}
    if not sources:
        raise ValueError("no phenotype source: enable gwas.phenotypes.measured or name an external table")
    preferred = sorted(sources, key=lambda name: name != precedence)
    merged = sources[preferred[0]]
    for name in preferred[1:]:
        merged = merged.combine_first(sources[name])
    merged = merged[traits]
    used = {name: table.reindex(merged.index).notna() for name, table in sources.items()}
    if "measured" not in used:
        from_measured = pd.DataFrame(False, index=merged.index, columns=traits)
    elif precedence == "measured" or "external" not in used:
        from_measured = used["measured"]
    else:
        from_measured = used["measured"] & ~used["external"]
    return merged.reset_index(), {t: int(from_measured[t].sum()) for t in traits}


def drop_outliers(values: pd.DataFrame, traits: list[str], method: str, threshold: float
                  ) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Set to missing each value beyond `threshold` SDs (method sd) or robust SDs (mad) per trait."""
    cleaned = values.copy()
    dropped = []
    if method == "none":
        return cleaned, pd.DataFrame(columns=DROPPED_COLUMNS)
    for trait in traits:
        x = cleaned[trait]
        if x.notna().sum() < 3:
            continue
        if method == "sd":
            centre, spread, name = x.mean(), x.std(), "SD"
        else:
            centre = x.median()
            spread, name = MAD_TO_SD * (x - centre).abs().median(), "robust SD (1.4826 MAD)"
        if not spread > 0:
            continue
        outlying = (x - centre).abs() > threshold * spread
        for row in cleaned[outlying].itertuples():
            value = getattr(row, trait)
            dropped.append({"landrace": row.landrace, "sample": "", "trait": trait, "value": value,
                            "reason": f"outlier: {abs(value - centre) / spread:.2f} {name} from "
                                      f"the {'mean' if method == 'sd' else 'median'} (> {threshold:g})"})
        cleaned.loc[outlying, trait] = np.nan
    return cleaned, pd.DataFrame(dropped, columns=DROPPED_COLUMNS)


def check_landraces(ids: pd.Series, fam_ids: list[str], source: str) -> None:
    """Every landrace of a phenotype source must be genotyped; otherwise list those that are not."""
    unknown = sorted(set(ids) - set(fam_ids))
    if unknown:
        raise InputError(
            source, f"{len(unknown)} landrace ID(s) are not in the genotype .fam: {', '.join(unknown[:20])}"
            + (", ..." if len(unknown) > 20 else ""),
            "fix the IDs (they must equal the .fam's IID column) or add those landraces' genotypes",
        )


def assemble(
    traits: list[str], fam_ids: list[str], rules: CleaningRules,
    measured: pd.DataFrame | None = None, measured_source: str = "measured traits",
    external: pd.DataFrame | None = None, external_source: str = "external phenotypes",
    grains: pd.DataFrame | None = None, grains_source: str = "grain traits per landrace",
) -> PhenotypeTable:
    """The cleaned per-landrace phenotype table, rows in .fam order (landraces with any value).

    `measured` (tiller captures) and `grains` (grain traits per landrace) are both measured
    sources: each is checked against the .fam on its own, so an unknown landrace is named with
    the table it came from.
    """
    dropped = []
    means = None
    sources = [(table, source) for table, source in ((measured, measured_source), (grains, grains_source))
               if table is not None]
    for table, source in sources:
        check_landraces(table["landrace"], fam_ids, source)
    if sources:
        rows = pd.concat([table for table, _ in sources], ignore_index=True)
        means, flagged = measured_means(rows, traits, rules.drop_flagged)
        dropped.append(flagged)
    if external is not None:
        check_landraces(external["landrace"], fam_ids, external_source)
        repeated = external["landrace"][external["landrace"].duplicated()].unique().tolist()
        if repeated:
            raise InputError(external_source, f"landraces appear more than once: {', '.join(repeated)}",
                             "give one row per landrace")
    merged, from_measured = merge(means, external, traits, rules.precedence)
    cleaned, outliers = drop_outliers(merged, traits, rules.outlier_method, rules.outlier_threshold)
    dropped.append(outliers)
    order = {landrace: i for i, landrace in enumerate(fam_ids)}
    cleaned = cleaned.dropna(how="all", subset=traits)
    cleaned = cleaned.sort_values("landrace", key=lambda s: s.map(order), ignore_index=True)
    dropped_table = pd.concat([d for d in dropped if len(d)], ignore_index=True) if any(
        len(d) for d in dropped) else pd.DataFrame(columns=DROPPED_COLUMNS)
    return PhenotypeTable(values=cleaned[["landrace", *traits]], dropped=dropped_table,
                          n_from_measured=from_measured)


def aligned(values: pd.DataFrame, trait: str, fam_ids: list[str]) -> np.ndarray:
    """One trait's values in .fam order, NaN where a landrace has none (GEMMA's -p layout)."""
    return values.set_index("landrace")[trait].reindex(fam_ids).to_numpy(dtype=float)
