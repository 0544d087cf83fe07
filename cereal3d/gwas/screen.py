"""Which traits go to GEMMA: enough landraces with a value, and values that vary.

GEMMA given a constant trait returns p = 1 for every SNP (and lambda_GC 0) with exit 0, and given
an all-missing trait, or one with a handful of values, stops with an internal error. Such a trait
is screened out before GEMMA with a reason, so it shows up as skipped and the others go on.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np
import pandas as pd

from cereal3d.errors import InputError

ANALYSED, SKIPPED = "analysed", "skipped"
STATUS_COLUMNS = ["trait", "n", "status", "reason"]
#: a spread below this fraction of the values' magnitude is rounding, not variance
RELATIVE_SPREAD_FLOOR = 1e-9


@dataclass(frozen=True)
class TraitScreen:
    trait: str
    n: int  # genotyped landraces with a value
    status: str  # ANALYSED or SKIPPED
    reason: str  # why it was skipped; empty when analysed


def screen_trait(trait: str, values: np.ndarray, min_individuals: int) -> TraitScreen:
    """Screen one trait's values (aligned to the .fam, NaN = missing) for GEMMA."""
    present = values[np.isfinite(values)]
    n = int(present.size)
    if n < min_individuals:
        reason = (f"only {n} genotyped landrace(s) with a value, fewer than "
                  f"gwas.lmm.min_individuals = {min_individuals}")
        return TraitScreen(trait, n, SKIPPED, reason)
    spread = float(present.max() - present.min())
    if spread <= RELATIVE_SPREAD_FLOOR * float(np.abs(present).max()):
        return TraitScreen(trait, n, SKIPPED, f"no variance: all {n} values are {present[0]:g}")
    return TraitScreen(trait, n, ANALYSED, "")


def screen_table(screens: list[TraitScreen]) -> pd.DataFrame:
    return pd.DataFrame([vars(s) for s in screens], columns=STATUS_COLUMNS)


def read_screen(path: str | os.PathLike) -> pd.DataFrame:
    """The screen table written by the phenotype rule (trait, n, status, reason)."""
    table = pd.read_csv(path, sep="\t", dtype={"reason": str}, keep_default_na=False)
    if list(table.columns) != STATUS_COLUMNS or not table["status"].isin([ANALYSED, SKIPPED]).all():
        raise InputError(str(path), "is not a trait screen table", "rerun the gwas_phenotypes rule")
    return table


def analysed_traits(path: str | os.PathLike) -> list[str]:
    table = read_screen(path)
    return table.loc[table["status"] == ANALYSED, "trait"].tolist()
