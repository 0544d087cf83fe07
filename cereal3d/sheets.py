"""Reading the user's sample sheets (TSV) with missing values decided explicitly.

pandas reads 'NA', 'null', 'nan' and more as missing by default, so a sample named NA vanished
and a landrace 'NA' became a gap. Here every cell is read as text; an empty cell is missing, and
in an optional column so is a missing-value word. In a name column (the sheet's index, the
landrace) such a word is refused, because every later table (and R, and pandas) would read it
as a gap. A sheet saved as CSV is recognised from its header and named as such.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

import pandas as pd

from cereal3d.errors import InputError

#: Cell values that pandas, R and most spreadsheets read as "missing".
MISSING_WORDS = frozenset({"NA", "N/A", "na", "n/a", "NaN", "nan", "null", "NULL", "None", "none"})


def read_sheet_table(path: str | Path, required: Iterable[str], names: Iterable[str]) -> pd.DataFrame:
    """The TSV at `path` as text cells, None where a cell is missing.

    `required` columns keep a missing-value word as text (the schema then judges it); `names` are
    the columns holding identifiers, where such a word is an error naming the line.
    """
    path = Path(path)
    sheet = pd.read_csv(path, sep="\t", dtype=str, comment="#", keep_default_na=False)
    refuse_other_separators(path, sheet)
    for column in names:
        if column in sheet.columns:
            words = sheet[column].isin(MISSING_WORDS)
            if words.any():
                line = int(sheet.index[words][0]) + 2
                raise InputError(
                    f"{path} line {line}",
                    f"{column} '{sheet.loc[words, column].iloc[0]}' is read as a missing value by "
                    "pandas, R and spreadsheets, so later tables would lose it",
                    f"rename that {column} (e.g. '{sheet.loc[words, column].iloc[0]}1') here and "
                    "wherever it appears")
    optional = [c for c in sheet.columns if c not in set(required)]
    sheet = sheet.astype(object)
    for column in sheet.columns:
        missing = sheet[column].eq("") | (sheet[column].isin(MISSING_WORDS) if column in optional
                                          else False)
        sheet[column] = sheet[column].where(~missing, None)
    return sheet


def refuse_other_separators(path: Path, sheet: pd.DataFrame) -> None:
    """A one-column header holding commas or semicolons: a CSV saved where a TSV is wanted."""
    if len(sheet.columns) != 1:
        return
    header = str(sheet.columns[0])
    for separator, name in ((",", "comma"), (";", "semicolon")):
        if separator in header:
            raise InputError(
                str(path),
                f"has no tab-separated columns; its header '{header[:80]}' is {name}-separated "
                "(a CSV file)",
                "save the sheet as tab-separated text (TSV: 'Text (Tab delimited)' in a "
                "spreadsheet) or convert it, e.g. with: tr ',' '\\t' < sheet.csv > sheet.tsv")


def check_something_selected(sheets: dict[str, pd.DataFrame]) -> None:
    """Refuse a batch whose every sheet is empty: it would run nothing and report success."""
    if any(len(sheet) for sheet in sheets.values()):
        return
    raise InputError(
        " and ".join(sheets),
        "no sample sheet has any rows (only a header), so nothing would be measured",
        "add one row per tiller capture to the samples sheet or per grain scan to the "
        "grain_scans sheet, or point config 'samples' / 'grain_scans' at the sheets that have them")
