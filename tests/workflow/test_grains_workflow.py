"""The simulate_grain_scan, grains, grain_table and validate_grains rules end to end on a tiny demo
batch (the reference sphere and one rice plate), through Snakemake in a throw-away copy; then the
batch's report, which holds each scan's layout and the validation scatter."""

from __future__ import annotations

import json

import pandas as pd
import pytest

from cereal3d.grains.outputs import read_labelled_ply
from helpers_browser import check_report
from helpers_workflow import (
    REPO, build_report, copy_workflow, run_figures, snakemake, write_yaml,
)

pytestmark = [pytest.mark.workflow, pytest.mark.slow]

SCANS = ("sphere", "R01_1")


@pytest.fixture(scope="module")
def grains_run(tmp_path_factory):
    work = copy_workflow(tmp_path_factory.mktemp("grains_workflow"))
    (work / "Snakefile").write_text('configfile: "config/config.yaml"\n\ninclude: "rules/common.smk"\n'
                                    'include: "rules/grains.smk"\ninclude: "rules/evaluate.smk"\n\n'
                                    "rule all:\n    input:\n        get_final_targets,\n    default_target: True\n")
    sheet = pd.read_csv(work / "config" / "grain_scans.tsv", sep="\t", dtype=str)
    sheet[sheet["scan"].isin(SCANS)].to_csv(work / "grains.tsv", sep="\t", index=False)
    overrides = write_yaml(work / "override.yaml", {"grain_scans": "grains.tsv", "samples": None,
                                             "gwas": {"genotypes": None}})  # grains only
    run = snakemake(work, "--cores", "2", "--configfile", str(overrides), env={"PYTHONPATH": str(REPO)},
                    timeout_s=900)
    assert run.returncode == 0, run.stderr[-4000:]
    return work


def test_grain_table_matches_the_demo_truth(grains_run):
    table = pd.read_csv(grains_run / "results" / "tables" / "grain_traits.tsv", sep="\t",
                        keep_default_na=False, na_values=[""])
    truth = pd.read_csv(grains_run / "resources" / "demo" / "grains" / "truth" / "R01_1.tsv", sep="\t")
    plate = table[table["scan"] == "R01_1"].merge(truth, on="position", suffixes=("", "_true"))
    assert len(plate) == 25 and plate["l_mm"].notna().all()  # every position found and matched
    assert (plate["filled"] == plate["filled_true"]).all()  # the labels file joined by position
    assert (plate["species"] == "rice").all() and (plate["subspecies"] == "indica").all()
    for trait, tolerance in (("l_mm", 0.04), ("w_mm", 0.04), ("V_mm3", 0.06)):
        assert ((plate[trait] / plate[f"{trait}_true"] - 1).abs().mean()) < tolerance, trait


def test_validation_reports_the_sphere_and_per_species_metrics(grains_run):
    sphere = json.loads((grains_run / "results" / "validation" / "grain_sphere.json").read_text())
    (scan,) = sphere["scans"]
    assert abs(scan["S_error_pct"]) < 0.5 and abs(scan["V_error_pct"]) < 0.5
    metrics = pd.read_csv(grains_run / "results" / "validation" / "grain_metrics.tsv", sep="\t")
    rice_length = metrics[(metrics["trait"] == "l_mm") & (metrics["species"] == "rice")].iloc[0]
    assert rice_length["n"] == 25 and rice_length["mape_pct"] < 4.0 and rice_length["r2"] > 0.5


def test_labelled_ply_holds_every_position(grains_run):
    points, labels = read_labelled_ply(grains_run / "results" / "grains" / "R01_1" / "labelled.ply")
    assert len(points) == len(labels) and set(labels) == set(range(26))


def test_the_report_holds_each_scans_layout_and_the_validation_scatter(grains_run, chromium):
    figures = run_figures(grains_run)
    assert {*(f"results/grains/{scan}/layout.png" for scan in SCANS),
            "results/validation/grain_scatter.png"} <= set(figures)
    html = build_report(grains_run, "--configfile", "override.yaml", env={"PYTHONPATH": str(REPO)})
    assert "Grains" in check_report(chromium, html, figures).page_text
