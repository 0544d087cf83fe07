"""The workflow passes `snakemake --lint` and `snakefmt --check`, and every rule declares what the
house style asks of it (issue 2, items 5 and 7)."""

from __future__ import annotations

import re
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


def test_every_report_figure_names_a_caption_file_that_exists_and_every_caption_is_used() -> None:
    rules = "\n".join(p.read_text() for p in sorted((REPO / "rules").glob("*.smk")))
    figures = len(re.findall(r"\breport\(", rules))
    captions = re.findall(r'caption="\.\./(report/[\w.]+\.rst)"', rules)
    assert figures >= 10 and len(captions) == figures, "a report() without a caption file"
    assert not [c for c in captions if not (REPO / c).read_text().strip()], "an empty caption"
    unused = {str(p.relative_to(REPO)) for p in (REPO / "report").glob("*.rst")} - set(captions)
    assert not unused, f"caption files no rule uses: {unused}"
