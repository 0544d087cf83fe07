"""Checks of a YAML config file before Snakemake loads it, so that a slip names its line.

Snakemake's own message for a tab or a bad tag is "not valid JSON or YAML" without a line. Here
the file is parsed with the safe loader, which also refuses the Python tags (`!!python/...`) that
could run code when the file is loaded.
"""

from __future__ import annotations

from pathlib import Path

import yaml

from cereal3d.errors import InputError


def check_config_yaml(path: str | Path) -> None:
    """Raise InputError naming the line and the fix when `path` is not plain, safe YAML."""
    path = Path(path)
    text = path.read_text()
    try:
        yaml.safe_load(text)
    except yaml.MarkedYAMLError as error:
        mark = error.problem_mark or error.context_mark
        where = f"{path} line {mark.line + 1}, column {mark.column + 1}" if mark else str(path)
        line = text.splitlines()[mark.line] if mark and mark.line < len(text.splitlines()) else ""
        if "\t" in line[: len(line) - len(line.lstrip())] or "found character '\\t'" in str(error):
            raise InputError(where, "indented with a tab; YAML allows only spaces for indentation",
                             "replace the tab by spaces, aligned with the keys around it") from None
        if isinstance(error, yaml.constructor.ConstructorError) and "tag" in str(error.problem):
            raise InputError(where, f"{error.problem}; config files hold plain values only (a tag "
                             "such as !!python/... could run code when the file is loaded)",
                             "remove the tag and write the value itself") from None
        raise InputError(where, f"is not valid YAML ({error.problem})",
                         "fix the YAML at that line (indentation, a ':' after each key, quotes)") from None
