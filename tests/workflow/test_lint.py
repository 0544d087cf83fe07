"""The workflow passes `snakemake --lint` and `snakefmt --check`, and every rule declares what the
house style asks of it (issue 2, items 5 and 7)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from helpers_workflow import REPO, copy_workflow, dry_run, snakemake

pytestmark = pytest.mark.workflow


def test_snakemake_lint_is_clean(tmp_path: Path) -> None:
    result = snakemake(copy_workflow(tmp_path / "workflow"), "--lint")
    assert result.returncode == 0, result.stdout + result.stderr


def test_snakefmt_check_passes() -> None:
    # Reads [tool.snakefmt] (line length, the house directive order) from pyproject.toml.
    result = subprocess.run(
        [sys.executable, "-m", "snakefmt", "--check", "--compact-diff", "Snakefile", "rules"],
        cwd=REPO,
        capture_output=True,
        text=True,
    )
    assert result.returncode == 0, result.stdout + result.stderr


def test_every_rule_declares_log_benchmark_memory_and_runtime(tmp_path: Path) -> None:
    plan = dry_run(copy_workflow(tmp_path / "workflow"), "--forceall")
    # Without a profile or --default-resources, mem_mb and runtime appear only where the rule
    # declares them. The target rule `all` runs nothing and needs none of this.
    lacking = {}
    for job in plan.jobs:
        if job.rule == "all":
            continue
        missing = [name for name in ("log", "benchmark") if not job.fields.get(name)]
        resources = job.fields.get("resources", "")
        missing += [name for name in ("mem_mb", "runtime") if f"{name}=" not in resources]
        if missing:
            lacking[job.rule] = missing
    assert not lacking, f"rules lacking house-style directives: {lacking}"
