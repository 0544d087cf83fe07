"""The grain table over all scans: each scan's traits with its sheet row's labels joined on."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import pandas as pd

from cereal3d.errors import InputError

#: Sheet columns carried into the table (those the sheet leaves out stay empty).
SHEET_LABELS = ("species", "variety", "subspecies", "landrace")


def grain_table(traits_files: list[str], sheet: list[dict]) -> pd.DataFrame:
    """One row per grain position of every scan: scan, the sheet's labels, filled (from the
    scan's labels file, if any), then the traits file's columns."""
    rows = {row["scan"]: row for row in sheet}
    tables = []
    for path in traits_files:
        traits = pd.read_csv(path, sep="\t", keep_default_na=False, na_values=[""])
        traits["scan"] = traits["scan"].astype(str)
        row = rows[traits["scan"].iloc[0]]
        for column in SHEET_LABELS:
            traits[column] = row.get(column)
        traits["filled"] = _filled(row, traits["position"])
        tables.append(traits)
    table = pd.concat(tables, ignore_index=True)
    first = ["scan", *SHEET_LABELS, "filled"]
    return table[first + [c for c in table.columns if c not in first]]


def _filled(row: dict, positions: pd.Series) -> pd.Series:
    """The labels file's filled/unfilled per position (empty where the sheet gives no file)."""
    if not row.get("labels"):
        return pd.Series([None] * len(positions), index=positions.index, dtype=object)
    path = Path(row["labels"])
    labels = pd.read_csv(path, sep="\t", dtype={"filled": str})
    if not {"position", "filled"} <= set(labels.columns):
        raise InputError(f"scan {row['scan']} ({path})", "the labels file has no position and filled columns",
                         "write a TSV with columns position and filled (filled / unfilled)")
    return positions.map(labels.set_index("position")["filled"])


#: The grain table's text columns: labels and flags (empty cells: unknown, none).
LABEL_COLUMNS = ("scan", "species", "variety", "subspecies", "filled", "landrace", "flags")


def read_grain_table(path: str, skip_scans: Sequence[str] = ()) -> pd.DataFrame:
    """A grain-traits TSV with its label and flag columns as text (empty cells: unknown), without
    the grains of `skip_scans` (the demo's landrace panel, unless demo.grains.panel.classify)."""
    try:
        table = pd.read_csv(path, sep="\t", dtype={c: str for c in LABEL_COLUMNS})
    except (OSError, pd.errors.ParserError, pd.errors.EmptyDataError) as error:
        raise InputError(path, f"cannot be read as a TSV table ({error})",
                         "point classify.table at the grains stage's grain_traits.tsv") from None
    if "scan" not in table.columns:
        raise InputError(path, "no 'scan' column",
                         "the table needs one row per grain with its scan")
    for column in LABEL_COLUMNS:
        if column in table.columns:
            table[column] = table[column].fillna("").astype(str)
    return table[~table["scan"].isin(skip_scans)].reset_index(drop=True)
