"""Sample sheets: missing values decided explicitly, a CSV named as such, an empty batch refused."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest

from cereal3d.errors import InputError
from cereal3d.sheets import check_something_selected, read_sheet_table

HEADER = "sample\tlandrace\timages\tdepth\tmanual_tiller_length_cm\tlandmarks\n"
REQUIRED = ("sample", "landrace", "images", "depth")


def sheet(tmp_path: Path, rows: str, name: str = "samples.tsv") -> Path:
    path = tmp_path / name
    path.write_text(HEADER + rows)
    return path


def test_a_sample_named_na_is_refused_naming_the_line_not_read_as_missing(tmp_path: Path) -> None:
    path = sheet(tmp_path, "A1\tL1\tp/\td/\t\t\nNA\tL2\tp/\td/\t\t\n")
    with pytest.raises(InputError, match=rf"{path} line 3: sample 'NA' is read as a missing value"):
        read_sheet_table(path, REQUIRED, names=("sample", "landrace"))


def test_empty_cells_and_na_in_optional_columns_are_missing(tmp_path: Path) -> None:
    path = sheet(tmp_path, "A1\tL1\tp/\td/\tNA\t\nA2\tL2\tp/\td/\t101.5\tNA\n")
    table = read_sheet_table(path, REQUIRED, names=("sample", "landrace"))
    assert table["manual_tiller_length_cm"].tolist() == [None, "101.5"]
    assert table["landmarks"].tolist() == [None, None]
    assert table["sample"].tolist() == ["A1", "A2"]


def test_a_csv_given_for_a_tsv_is_named_as_comma_separated(tmp_path: Path) -> None:
    path = tmp_path / "samples.tsv"
    path.write_text(HEADER.replace("\t", ",") + "A1,L1,p/,d/,,\n")
    with pytest.raises(InputError, match="is comma-separated \\(a CSV file\\); save the sheet as "
                                         "tab-separated"):
        read_sheet_table(path, REQUIRED, names=("sample",))


def test_a_batch_whose_sheets_have_only_headers_is_refused_naming_them() -> None:
    empty = pd.DataFrame(columns=["sample"])
    with pytest.raises(InputError, match="samples.tsv and grains.tsv: no sample sheet has any rows"):
        check_something_selected({"samples.tsv": empty, "grains.tsv": empty})
    check_something_selected({"samples.tsv": empty, "grains.tsv": pd.DataFrame({"scan": ["G1"]})})
