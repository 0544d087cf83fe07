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
    """config/config.yaml sets no value other than the schema's default: a config file that leaves
    a key out gets the same workflow."""
    import yaml
    from snakemake.utils import validate

    shipped = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    validate(shipped, str(ROOT / "config" / "schemas" / "config.schema.yaml"))
    defaults: dict = {}
    validate(defaults, str(ROOT / "config" / "schemas" / "config.schema.yaml"))
    assert shipped == defaults
