"""config/batch.example.yaml is a valid batch: every key it sets exists in the schema with a value
the schema accepts, each carries a comment, and with placeholder files for the paths it names the
workflow plans a lab's whole batch (no demo rules)."""

from __future__ import annotations

import re

import pandas as pd
import pytest
import yaml

from helpers_workflow import REPO, copy_workflow, dry_run

pytestmark = pytest.mark.workflow

EXAMPLE = REPO / "config" / "batch.example.yaml"


def test_every_key_of_the_example_carries_a_comment():
    key_lines = [line for line in EXAMPLE.read_text().splitlines()
                 if re.match(r"^\s*[a-z_]+:", line)]
    assert key_lines and all("#" in line for line in key_lines if not line.rstrip().endswith(":"))


def test_the_example_plans_a_labs_batch_through_the_workflows_validation(tmp_path):
    workflow = copy_workflow(tmp_path / "cereal3d")
    project = tmp_path / "my_project"
    example = yaml.safe_load(EXAMPLE.read_text())
    for folder in ("photos/T01", "depth/T01", "genotypes"):
        (project / folder).mkdir(parents=True)
    pd.DataFrame({"sample": ["T01"], "landrace": ["L001"], "images": ["photos/T01"],
                  "depth": ["depth/T01"]}).to_csv(project / example["samples"], sep="\t", index=False)
    for suffix in (".bed", ".bim", ".fam"):
        (project / f"{example['gwas']['genotypes']}{suffix}").touch()
    (project / example["gwas"]["annotation"]).touch()
    (project / example["gwas"]["phenotypes"]["external"]).touch()

    plan = dry_run(project, "-s", str(workflow / "Snakefile"), "--configfile", str(EXAMPLE))
    per_sample = {"ingest", "sfm", "dense", "scale", "model", "tiller"}
    assert {rule: plan.counts()[rule] for rule in per_sample} == dict.fromkeys(per_sample, 1)
    # the per-trait GEMMA jobs are planned once the phenotype checkpoint has screened the traits
    assert plan.counts()["gwas_phenotypes"] == 1
    assert not any(rule.startswith(("simulate", "validate")) for rule in plan.rules())
