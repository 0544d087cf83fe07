"""Run the cereal3d workflow with `python -m snakemake` in a throw-away copy, and read its plans.

Tests copy the workflow definition (Snakefile, rules, scripts, config, ...) into a temporary
folder and run Snakemake there as a subprocess, so that they never touch the checkout's
results/, resources/ or .snakemake/, and each test sees only the config it wrote.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

REPO = Path(__file__).resolve().parents[1]
# What a run of the workflow reads from the repository (the library comes from the venv).
WORKFLOW_PARTS = ("Snakefile", "rules", "scripts", "config", "envs", "report", "profiles")


def copy_workflow(dest: Path) -> Path:
    """Copy the workflow definition into `dest` (created) and return it."""
    dest.mkdir(parents=True, exist_ok=True)
    for part in WORKFLOW_PARTS:
        source = REPO / part
        if source.is_dir():
            shutil.copytree(source, dest / part, ignore=shutil.ignore_patterns("__pycache__"))
        elif source.is_file():
            shutil.copy2(source, dest / part)
    return dest


def snakemake(
    workdir: Path, *args: str, env: dict[str, str] | None = None, timeout_s: float = 300
) -> subprocess.CompletedProcess[str]:
    """Run `python -m snakemake *args` in `workdir` with its caches kept inside `workdir`."""
    run_env = {**os.environ, "XDG_CACHE_HOME": str(workdir / ".cache"), **(env or {})}
    return subprocess.run(
        [sys.executable, "-m", "snakemake", *args],
        cwd=workdir,
        env=run_env,
        capture_output=True,
        text=True,
        timeout=timeout_s,
    )


def build_report(
    workdir: Path, *args: str, project: Path | None = None, env: dict[str, str] | None = None
) -> Path:
    """Run `snakemake --report` with `args` (those of the run it reports on) in `workdir`; the page
    is written into `project` (the run's working directory, `workdir` unless --directory moves it)
    as report.html, whose path is returned. Fail the test if Snakemake cannot build it."""
    html = (project or workdir) / "report.html"
    built = snakemake(workdir, *args, "--report", str(html), env=env)
    assert built.returncode == 0, built.stdout[-3000:] + built.stderr[-3000:]
    return html


def run_figures(project: Path) -> list[str]:
    """Every figure (PNG) and page (HTML) a run wrote under `project`/results, as paths relative
    to `project`: the report must hold each of them."""
    return sorted(str(path.relative_to(project)) for suffix in ("png", "html")
                  for path in (project / "results").rglob(f"*.{suffix}"))


def write_yaml(path: Path, content: dict[str, Any]) -> Path:
    """Write `content` as YAML (for --configfile overrides) and return the path."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(yaml.safe_dump(content, sort_keys=False))
    return path


@dataclass(frozen=True)
class PlannedJob:
    """One job of a dry-run plan: its rule and the fields Snakemake prints under it."""

    rule: str
    fields: dict[str, str]

    @property
    def wildcards(self) -> dict[str, str]:
        items = self.fields.get("wildcards", "").split(", ")
        return dict(item.split("=", 1) for item in items if item)

    @property
    def outputs(self) -> tuple[str, ...]:
        return tuple(path for path in self.fields.get("output", "").split(", ") if path)

    @property
    def reason(self) -> str:
        return self.fields.get("reason", "")

    @property
    def resources(self) -> str:
        return self.fields.get("resources", "")


@dataclass(frozen=True)
class Plan:
    """A dry run's jobs and its "Job stats" table (rule -> count)."""

    jobs: tuple[PlannedJob, ...]
    job_table: dict[str, int]

    def counts(self) -> Counter[str]:
        return Counter(job.rule for job in self.jobs)

    def rules(self) -> set[str]:
        return {job.rule for job in self.jobs}

    def of_rule(self, rule: str) -> list[PlannedJob]:
        return [job for job in self.jobs if job.rule == rule]


_RULE_LINE = re.compile(r"^(?:local)?(?:rule|checkpoint) (\w+):$")
_FIELD_LINE = re.compile(r"^    (\w+): (.*)$")
_TABLE_ROW = re.compile(r"^(\w+)\s+(\d+)$")


def parse_plan(text: str) -> Plan:
    """Parse the job blocks and the "Job stats" table of `snakemake -n` output."""
    jobs: list[PlannedJob] = []
    table: dict[str, int] = {}
    block: dict[str, str] | None = None
    rule = ""
    in_table = False

    def close_block() -> None:
        if block is not None:
            jobs.append(PlannedJob(rule, block))

    for line in text.splitlines():
        if line.startswith("Job stats:"):
            close_block()
            block, in_table = None, not table  # the table is printed twice; read it once
            continue
        if in_table:
            row = _TABLE_ROW.match(line.strip())
            if row and row.group(1) != "total":
                table[row.group(1)] = int(row.group(2))
            elif line.startswith("total"):
                in_table = False
            continue
        match = _RULE_LINE.match(line)
        if match:
            close_block()
            block, rule = {}, match.group(1)
            continue
        field = _FIELD_LINE.match(line)
        if block is not None and field:
            block[field.group(1)] = field.group(2)
        elif block is not None and not line.startswith(" "):
            close_block()
            block = None
    close_block()
    return Plan(tuple(jobs), table)


def dry_run(workdir: Path, *args: str) -> Plan:
    """Plan the workflow in `workdir` (`snakemake -n *args`); fail the test if planning fails."""
    result = snakemake(workdir, "-n", *args)
    assert result.returncode == 0, f"dry run failed:\n{result.stdout}\n{result.stderr}"
    return parse_plan(result.stdout)


def create_placeholder_outputs(workdir: Path, plan: Plan) -> None:
    """Create every planned output as an empty stand-in, so that `--touch` can mark it done.

    A path with a file suffix becomes an empty file, any other path an empty folder (rules declare
    folder outputs with directory(), and those have no suffix here).
    """
    for job in plan.jobs:
        for output in job.outputs:
            path = workdir / output
            if path.suffix:
                path.parent.mkdir(parents=True, exist_ok=True)
                path.touch()
            else:
                path.mkdir(parents=True, exist_ok=True)
