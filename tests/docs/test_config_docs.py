"""config/README.md is generated from the schema, and every key there has a description and a
default, so the schema is the one source of each parameter."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_config_readme_is_the_schema_rendered_and_every_key_is_documented():
    result = subprocess.run([sys.executable, "tools/config_docs.py", "--check"], cwd=ROOT,
                            capture_output=True, text=True)
    assert result.returncode == 0, result.stderr


def test_the_shipped_config_holds_the_schema_defaults(tmp_path):
    """config/config.yaml and config/demo.yaml set no value other than the schema's default: a
    config file that leaves a key out gets the same workflow."""
    import yaml
    from snakemake.utils import update_config, validate

    schema = str(ROOT / "config" / "schemas" / "config.schema.yaml")
    shipped: dict = {}
    for name in ("config.yaml", "demo.yaml"):
        part = yaml.safe_load((ROOT / "config" / name).read_text())
        validate(part, schema, set_default=False)
        update_config(shipped, part)
    defaults: dict = {}
    validate(defaults, schema)
    validate(shipped, schema)
    assert shipped == defaults


def test_the_shipped_config_shows_only_what_a_lab_sets():
    """config/config.yaml is short: the expert keys stay in the schema (and config/README.md)."""
    import yaml

    def leaves(node) -> int:
        return sum(leaves(v) for v in node.values()) if isinstance(node, dict) else 1

    shipped = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    assert "demo" in shipped and set(shipped["demo"]) == {"enabled"}
    assert leaves(shipped) <= 80
