"""The workflow validates its config and sample sheet when it loads, plans the demo, and reruns
exactly the rules whose parameters changed (issue 2: config, rules, tests)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
import yaml

from cereal3d.gwas.screen import ANALYSED, TraitScreen, screen_table

from helpers_workflow import (
    Plan,
    copy_workflow,
    create_placeholder_outputs,
    dry_run,
    snakemake,
    write_yaml,
)

pytestmark = pytest.mark.workflow

PARAMS_CHANGED = "Params have changed"


@pytest.fixture(scope="module")
def workflow(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A copy of the workflow that the load-time tests share (they only read it)."""
    return copy_workflow(tmp_path_factory.mktemp("workflow"))


def demo_sheet(workflow: Path) -> pd.DataFrame:
    return pd.read_csv(workflow / "config" / "samples.tsv", sep="\t", dtype=str, comment="#")


def load_error(workflow: Path, name: str, overrides: dict) -> str:
    """Plan with `overrides` as an extra config file; return what the failure it must cause printed
    (Snakemake 9 logs errors to stdout)."""
    configfile = write_yaml(workflow / "overrides" / f"{name}.yaml", overrides)
    result = snakemake(workflow, "-n", "--configfile", str(configfile))
    assert result.returncode != 0, f"{name}: the workflow loaded:\n{result.stdout}"
    return result.stdout + result.stderr


def sheet_error(workflow: Path, name: str, sheet: pd.DataFrame) -> str:
    path = workflow / "overrides" / f"{name}.tsv"
    path.parent.mkdir(exist_ok=True)
    sheet.to_csv(path, sep="\t", index=False)
    return load_error(workflow, name, {"samples": str(path)})


# ------------------------------------------------------------------------- config validation


def test_config_value_of_wrong_type_fails_naming_the_key(workflow: Path) -> None:
    message = load_error(workflow, "wrong_type", {"demo": {"seed": "twenty"}})
    assert "'twenty' is not of type 'integer'" in message
    assert "['demo']['seed']" in message


def test_unknown_config_key_fails_naming_the_key(workflow: Path) -> None:
    message = load_error(workflow, "unknown_key", {"demo": {"seeed": 1}})
    assert "'seeed' was unexpected" in message


def test_config_value_outside_its_choices_fails_naming_the_key(workflow: Path) -> None:
    message = load_error(workflow, "bad_enum", {"dense": {"backend": "quantum"}})
    assert "'quantum' is not one of" in message
    assert "['dense']['backend']" in message


# --------------------------------------------------------------------- sample-sheet validation


def test_sample_sheet_missing_a_column_fails_naming_it(workflow: Path) -> None:
    message = sheet_error(workflow, "no_landrace", demo_sheet(workflow).drop(columns="landrace"))
    assert "no_landrace.tsv" in message
    assert "'landrace' is a required property" in message


def test_a_sample_with_neither_images_nor_model_fails_naming_it(workflow: Path) -> None:
    sheet = demo_sheet(workflow)
    sheet.loc[0, "images"] = None
    message = sheet_error(workflow, "no_images", sheet)
    assert f"sample {sheet.loc[0, 'sample']}: neither images nor model is given" in message


def test_a_sample_with_both_a_model_and_images_fails_naming_it(workflow: Path) -> None:
    sheet = demo_sheet(workflow).assign(model=None)
    sheet.loc[0, "model"] = "config/samples.tsv"  # any existing file: the conflict is the error
    message = sheet_error(workflow, "model_and_images", sheet)
    assert f"sample {sheet.loc[0, 'sample']}: both a model and images/depth are given" in message


def test_duplicate_sample_fails_naming_it(workflow: Path) -> None:
    sheet = demo_sheet(workflow)
    repeated = sheet.iloc[-1]["sample"]
    message = sheet_error(workflow, "duplicate", pd.concat([sheet, sheet.iloc[[-1]]]))
    assert f"repeated: {repeated}" in message


def test_non_numeric_manual_length_fails_naming_row_and_column(workflow: Path) -> None:
    sheet = demo_sheet(workflow)
    sheet.loc[1, "manual_tiller_length_cm"] = "112cm"
    message = sheet_error(workflow, "not_a_number", sheet)
    # Line 3 of the file: the header, then the second sample.
    assert "line 3: column 'manual_tiller_length_cm' holds '112cm'" in message


def test_missing_user_input_path_fails_naming_sample_and_column(workflow: Path) -> None:
    sheet = demo_sheet(workflow)
    sample = sheet.loc[1, "sample"]
    sheet.loc[1, "images"] = "/nonexistent/phone_photos"
    message = sheet_error(workflow, "missing_path", sheet)
    assert f"sample {sample}: images path '/nonexistent/phone_photos' does not exist" in message


def test_a_tag_in_a_users_config_file_fails_naming_the_file_and_line(workflow: Path) -> None:
    configfile = workflow / "overrides" / "tagged.yaml"
    configfile.parent.mkdir(exist_ok=True)
    configfile.write_text("demo:\n  seed: !!python/name:os.getcwd\n")  # Snakemake's loader takes it
    result = snakemake(workflow, "-n", "--configfile", str(configfile))
    assert result.returncode != 0
    assert f"{configfile} line 2, column 9" in result.stdout + result.stderr
    assert "config files hold plain values only" in result.stdout + result.stderr


def test_a_tab_in_a_users_config_file_stops_the_run_and_the_checker_names_its_line(
    workflow: Path,
) -> None:
    configfile = workflow / "overrides" / "tabbed.yaml"
    configfile.parent.mkdir(exist_ok=True)
    configfile.write_text("demo:\n  enabled: true\n\tseed: 3\n")
    result = snakemake(workflow, "-n", "--configfile", str(configfile))
    # Snakemake reads --configfile files before the Snakefile runs and names neither file nor line
    assert result.returncode != 0 and "not valid JSON or YAML" in result.stdout + result.stderr
    checked = subprocess.run([sys.executable, "-m", "cereal3d.config_file", str(configfile)],
                             capture_output=True, text=True)
    assert checked.returncode == 1
    assert f"{configfile} line 3, column 1: indented with a tab" in checked.stderr


# ----------------------------------------------------------------------------- demo planning


def test_demo_dry_run_plans_every_per_sample_rule_once_per_sample(workflow: Path) -> None:
    samples = set(demo_sheet(workflow)["sample"])
    plan = dry_run(workflow)

    assert dict(plan.counts()) == plan.job_table, "job blocks and the Job stats table disagree"
    assert plan.counts()["simulate_population"] == 1
    assert plan.counts()["all"] == 1
    per_sample = {job.rule for job in plan.jobs if "sample" in job.wildcards}
    assert "simulate_capture" in per_sample
    for rule in per_sample:
        planned = [job.wildcards.get("sample") for job in plan.of_rule(rule)]
        assert sorted(planned) == sorted(samples), f"rule {rule} plans samples {planned}"


# ------------------------------------------------------------------- reruns after an edit


def plan_after_edit(workdir: Path, name: str, overrides: dict) -> Plan:
    configfile = write_yaml(workdir / "overrides" / f"{name}.yaml", overrides)
    return dry_run(workdir, "--configfile", str(configfile))


def triggered_by_params(plan: Plan) -> set[str]:
    return {job.rule for job in plan.jobs if PARAMS_CHANGED in job.reason}


@pytest.mark.slow  # about 15 s on a quiet 2-core machine, over 30 s on a busy one
def test_config_edit_reruns_only_the_rules_that_use_it(tmp_path: Path) -> None:
    workdir = copy_workflow(tmp_path / "workflow")
    samples = set(demo_sheet(workdir)["sample"])
    # Mark the whole demo as done: stand-in outputs, then --touch records each job's params.
    create_placeholder_outputs(workdir, dry_run(workdir, "--forceall"))
    # The GWAS checkpoint's trait screen and GEMMA phenotype files decide which jobs follow it, so
    # their stand-ins must be real (every trait analysed); then the jobs after it get stand-ins too.
    traits = yaml.safe_load((workdir / "config" / "config.yaml").read_text())["gwas"]["traits"]
    screen_table([TraitScreen(t, 0, ANALYSED, "") for t in traits]).to_csv(
        workdir / "results/gwas/traits.tsv", sep="\t", index=False)
    for trait in traits:
        (workdir / "results/gwas/gemma_phenotypes" / f"{trait}.txt").touch()
    create_placeholder_outputs(workdir, dry_run(workdir, "--forceall"))
    touched = snakemake(workdir, "--touch", "--forceall", "--cores", "1")
    assert touched.returncode == 0, touched.stderr[-3000:]
    assert dry_run(workdir).jobs == (), "the touched demo is not up to date"

    # A population parameter: the population reruns, and everything built from it after it.
    population = plan_after_edit(workdir, "n_snps", {"demo": {"population": {"n_snps": 150}}})
    assert triggered_by_params(population) == {"simulate_population"}
    assert "simulate_capture" in population.rules(), "dependants of the population do not rerun"

    # A capture parameter reruns every capture, but not the population it does not concern.
    capture = plan_after_edit(workdir, "n_images", {"demo": {"capture": {"n_images": 9}}})
    assert triggered_by_params(capture) == {"simulate_capture"}
    assert {job.wildcards["sample"] for job in capture.of_rule("simulate_capture")} == samples
    assert "simulate_population" not in capture.rules()

    # A GWAS filter reruns GWAS rules alone: no per-sample job, no simulation.
    gwas = plan_after_edit(workdir, "maf", {"gwas": {"maf": 0.06}})
    assert triggered_by_params(gwas), "editing gwas.maf reruns nothing"
    per_sample = sorted({job.rule for job in gwas.jobs if "sample" in job.wildcards})
    assert not per_sample, f"editing gwas.maf reruns per-sample rules {per_sample}"
    assert not gwas.rules() & {"simulate_population", "simulate_capture"}
