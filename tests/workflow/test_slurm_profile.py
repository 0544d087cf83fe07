"""The SLURM profile drives the real snakemake-executor-plugin-slurm end to end (issue 2, item 6).

SLURM itself is replaced by the stand-in commands in tests/fakeslurm/ (sbatch runs the job on this
machine; sacct and squeue report its state), put first on PATH. Everything else is real: the
profile, the plugin and its jobstep plugin, the workflow, and the simulate_population job.
"""

from __future__ import annotations

import os
import subprocess
from dataclasses import dataclass
from pathlib import Path

import pytest
import yaml

from helpers_workflow import copy_workflow, dry_run, snakemake, write_yaml

pytestmark = pytest.mark.workflow

FAKESLURM = Path(__file__).resolve().parents[1] / "fakeslurm"
PROFILE = Path(__file__).resolve().parents[2] / "profiles" / "slurm" / "config.yaml"
ACCOUNT = "rice_lab"
TINY_POPULATION = {"n_landraces": 20, "n_snps": 300}
# What a user adds for a rule that needs more than it declares (README: "Cluster use (SLURM)").
RULE_OVERRIDE = {"mem_mb": 3000, "runtime": 15}
RULE_THREADS = 2


@dataclass(frozen=True)
class SlurmRun:
    result: subprocess.CompletedProcess[str]
    sbatch_calls: list[list[str]]
    states: list[str]
    workdir: Path

    @property
    def output(self) -> str:
        return self.result.stdout + self.result.stderr


def shipped_profile() -> dict:
    return yaml.safe_load(PROFILE.read_text())


def run_on_fake_slurm(tmp_path: Path, population: dict, *args: str) -> SlurmRun:
    """Run simulate_population through the SLURM profile (plus an account, and more memory,
    time and threads for that rule, as a user would add) against the stand-in SLURM commands."""
    workdir = copy_workflow(tmp_path / "workflow")
    profile = shipped_profile()
    profile["default-resources"]["slurm_account"] = ACCOUNT
    profile.setdefault("set-resources", {})["simulate_population"] = RULE_OVERRIDE
    profile.setdefault("set-threads", {})["simulate_population"] = RULE_THREADS
    write_yaml(workdir / "profiles" / "test_slurm" / "config.yaml", profile)
    overrides = write_yaml(workdir / "tiny.yaml", {"demo": {"population": population}})
    state = tmp_path / "fakeslurm"
    env = {
        "PATH": f"{FAKESLURM}{os.pathsep}{os.environ['PATH']}",
        "FAKESLURM_DIR": str(state),
        "FAKESLURM_ACCOUNTS": ACCOUNT,
    }
    result = snakemake(
        workdir,
        "simulate_population",
        "--profile",
        "profiles/test_slurm",
        "--slurm-init-seconds-before-status-checks",
        "1",
        "--configfile",
        str(overrides),
        *args,
        env=env,
        timeout_s=120,
    )
    jobs = sorted((state / "jobs").glob("*/sbatch_args"))
    calls = [path.read_text().rstrip("\0").split("\0") for path in jobs]
    states = [(path.parent / "state").read_text().strip() for path in jobs]
    return SlurmRun(result, calls, states, workdir)


def option(call: list[str], name: str) -> str:
    """The value of an sbatch option, written either `name value` or `name=value`."""
    for index, arg in enumerate(call):
        if arg == name:
            return call[index + 1]
        if arg.startswith(name + "="):
            return arg.split("=", 1)[1]
    raise AssertionError(f"sbatch was called without {name}: {call}")


@pytest.mark.slow  # three Snakemake processes per job: about 10 s quiet, 25 s on a busy machine
def test_slurm_job_is_submitted_with_profile_partition_account_memory_time_and_cpus(
    tmp_path: Path,
) -> None:
    run = run_on_fake_slurm(tmp_path, TINY_POPULATION)

    assert run.result.returncode == 0, run.output
    assert len(run.sbatch_calls) == 1, run.sbatch_calls
    call = run.sbatch_calls[0]
    assert option(call, "-p") == shipped_profile()["default-resources"]["slurm_partition"]
    assert option(call, "-A") == ACCOUNT
    assert option(call, "--mem") == str(RULE_OVERRIDE["mem_mb"])
    assert option(call, "-t") == str(RULE_OVERRIDE["runtime"])
    assert option(call, "--cpus-per-task") == str(RULE_THREADS)
    assert run.states == ["COMPLETED"]
    # The job really ran, through SLURM, with the run's config: one .fam line per landrace.
    fam = next(run.workdir.glob("resources/demo/population/*.fam"))
    assert len(fam.read_text().splitlines()) == TINY_POPULATION["n_landraces"]


@pytest.mark.slow
def test_failing_slurm_job_is_reported_as_failed(tmp_path: Path) -> None:
    # Valid for the schema, rejected by the simulation when it runs: the polygenic fraction plus
    # the QTL fractions of a trait leave no room for noise. No retry, to keep the test short.
    failing = {**TINY_POPULATION, "polygenic_variance_fraction": 0.95}
    run = run_on_fake_slurm(tmp_path, failing, "--retries", "0")

    assert run.result.returncode != 0
    assert run.states == ["FAILED"]
    assert "Error in rule simulate_population" in run.output
    assert "SLURM status is: 'FAILED'" in run.output
    # The rule failed inside the SLURM job, and the plugin keeps that job's log for the user.
    (slurm_log,) = run.workdir.glob(".snakemake/slurm_logs/rule_simulate_population/*.log")
    assert "Error in rule simulate_population" in slurm_log.read_text()


def test_profile_rule_settings_name_existing_rules_and_request_a_gpu_for_dense(
    tmp_path: Path,
) -> None:
    workdir = copy_workflow(tmp_path / "workflow")
    listed = snakemake(workdir, "--list-rules")
    assert listed.returncode == 0, listed.stdout + listed.stderr
    rules = set(listed.stdout.split())
    profile = shipped_profile()
    named = set(profile.get("set-resources", {})) | set(profile.get("set-threads", {}))
    assert named <= rules, f"the profile names rules the workflow lacks: {named - rules}"

    plan = dry_run(workdir, "--profile", "profiles/slurm", "--forceall")
    dense = plan.of_rule("dense")
    assert dense, "the demo plans no dense job"
    gpu = profile["set-resources"]["dense"]["gpu"]
    for job in dense:
        assert f"gpu={gpu}" in job.resources
