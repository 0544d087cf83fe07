"""Checks of a config file's YAML, so that a slip names its file and line.

Snakemake's own message for a tab or a bad tag is "not valid JSON or YAML" without a file or a
line. Here the file is parsed with the safe loader, which also refuses the Python tags
(`!!python/...`) that could run code when the file is loaded; a JSON file (which Snakemake reads
as JSON first) passes as it is. The Snakefile checks the default config before Snakemake loads it
and every `--configfile` file once Snakemake has read it (Snakemake reads those before the
Snakefile runs, so a file it cannot parse at all stops it first): `python -m cereal3d.config_file
FILE...` checks files from the shell, naming the line.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import yaml

from cereal3d.errors import InputError


def check_config_yaml(path: str | Path) -> None:
    """Raise InputError naming the line and the fix when `path` is not plain, safe YAML."""
    path = Path(path)
    text = path.read_text()
    try:
        json.loads(text)
        return
    except ValueError:
        pass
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


def main(paths: list[str]) -> int:
    """Check each config file and print what is wrong with each that fails; 1 if any does."""
    failed = 0
    for path in paths:
        try:
            check_config_yaml(path)
        except (InputError, OSError) as error:
            print(error, file=sys.stderr)
            failed += 1
        else:
            print(f"{path}: plain YAML, no tabs or tags")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
