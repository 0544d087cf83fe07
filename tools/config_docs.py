"""Write config/README.md from config/schemas/config.schema.yaml, the one source of every key.

Each object of the schema becomes a section (its `description` the section's text) and each of
its other keys a table row: the key's path, its `default`, its `description`. A map whose values
are objects (`additionalProperties` with properties, such as the demo's traits) is one row,
`<name>` standing for its keys.

    .venv/bin/python tools/config_docs.py           # rewrite config/README.md
    .venv/bin/python tools/config_docs.py --check   # exit 1 if it is out of date or a key lacks
                                                    # a description or a default
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import yaml

ROOT = Path(__file__).resolve().parents[1]
SCHEMA = ROOT / "config" / "schemas" / "config.schema.yaml"
README = ROOT / "config" / "README.md"

HEADER = """\
# cereal3d configuration reference

Generated from `config/schemas/config.schema.yaml` by `tools/config_docs.py`: edit the schema, then
run `make config-docs`. The schema holds each key's description and default and validates every
config file when the workflow loads (a wrong key or value stops Snakemake with a message naming
it); a key that a config file leaves out takes the default below. Sample sheets are validated by
`config/schemas/samples.schema.yaml` and `config/schemas/grain_scans.schema.yaml`.

The workflow loads `config/config.yaml` (the keys a lab sets, at the demo's values), then
`config/demo.yaml` (the demo generator's settings), then any `--configfile` in the order given;
`config/batch.example.yaml` lists what a lab's own batch sets.
"""


def is_section(node: dict[str, Any]) -> bool:
    """An object with named keys of its own gets a section; anything else is one table row, as is
    an object with a default of its own (a parameter map passed on whole, e.g. a model's settings)."""
    return node.get("type") == "object" and "properties" in node and not node.get("default")


def rows_and_sections(
    node: dict[str, Any], path: str
) -> tuple[list[tuple[str, dict[str, Any]]], list[tuple[str, dict[str, Any]]]]:
    """The leaf keys of an object (path, schema) and its sub-objects, in the schema's order."""
    rows, sections = [], []
    for key, child in node.get("properties", {}).items():
        child_path = f"{path}.{key}" if path else key
        (sections if is_section(child) else rows).append((child_path, child))
    values = node.get("additionalProperties")
    if isinstance(values, dict) and is_section(values):
        rows.append((f"{path}.<name>", values))
    return rows, sections


def format_default(node: dict[str, Any]) -> str:
    if "default" not in node:
        return ""
    text = yaml.safe_dump(node["default"], default_flow_style=True, width=10_000).strip()
    text = text.removesuffix("\n...").removesuffix("...").strip()
    return f"`{text}`"


def one_line(text: str) -> str:
    return " ".join(str(text).split()).replace("|", "\\|")


def render_section(node: dict[str, Any], path: str, depth: int) -> Iterator[str]:
    title = f"`{path}`" if path else "Top level"
    yield f"{'#' * min(depth, 6)} {title}"
    if path and node.get("description"):
        yield ""
        yield " ".join(str(node["description"]).split())
    rows, sections = rows_and_sections(node, path)
    if rows:
        yield ""
        yield "| key | default | meaning |"
        yield "|---|---|---|"
        for row_path, child in rows:
            yield f"| `{row_path}` | {format_default(child)} | {one_line(child.get('description', ''))} |"
    yield ""
    for child_path, child in sections:
        yield from render_section(child, child_path, depth + 1)


def render(schema: dict[str, Any]) -> str:
    return HEADER + "\n" + "\n".join(render_section(schema, "", 2)).rstrip() + "\n"


def undocumented(node: dict[str, Any], path: str = "") -> Iterator[str]:
    """Paths of the keys that lack a description, or (for table rows) a default."""
    rows, sections = rows_and_sections(node, path)
    for row_path, child in rows:
        if not child.get("description"):
            yield f"{row_path}: no description"
        if "default" not in child and not row_path.endswith("<name>"):
            yield f"{row_path}: no default"
    for child_path, child in sections:
        if not child.get("description"):
            yield f"{child_path}: no description"
        yield from undocumented(child, child_path)


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="only check; write nothing")
    args = parser.parse_args(argv)
    schema = yaml.safe_load(SCHEMA.read_text())
    text = render(schema)
    missing = list(undocumented(schema))
    if args.check:
        stale = not README.exists() or README.read_text() != text
        if stale:
            print(f"{README.relative_to(ROOT)} is out of date: run make config-docs", file=sys.stderr)
        for line in missing:
            print(f"{SCHEMA.relative_to(ROOT)}: {line}", file=sys.stderr)
        return 1 if stale or missing else 0
    README.write_text(text)
    for line in missing:
        print(f"warning: {SCHEMA.relative_to(ROOT)}: {line}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
