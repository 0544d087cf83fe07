"""A trait-only batch: a sample sheet whose `model` column names an existing cloud in mm, run from
a lab's own project folder (`snakemake -s <workflow>/Snakefile --configfile my_batch.yaml`), with
every relative path resolved against that folder (the working directory); then its report, which
holds the QC table beside the tiller figures."""

from __future__ import annotations

import json

import numpy as np
import open3d as o3d
import pandas as pd
import pytest

from cereal3d.tiller.landmarks import TRAITS, traits_from_landmarks
from fixtures.tiller_clouds import SceneSpec, make_scene
from helpers_browser import check_report
from helpers_workflow import (
    build_report, copy_workflow, dry_run, run_figures, snakemake, write_yaml,
)

pytestmark = [pytest.mark.workflow, pytest.mark.slow]

RECONSTRUCTION_RULES = {"ingest", "sfm", "dense", "scale", "model", "simulate_capture"}


@pytest.fixture(scope="module")
def model_batch(tmp_path_factory):
    workflow = copy_workflow(tmp_path_factory.mktemp("cereal3d"))
    project = tmp_path_factory.mktemp("my_project")
    scene = make_scene(np.random.default_rng(21), SceneSpec())
    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(scene.points_mm))
    cloud.colors = o3d.utility.Vector3dVector(scene.colors / 255.0)
    (project / "clouds").mkdir()
    o3d.io.write_point_cloud(str(project / "clouds" / "T1.ply"), cloud)
    pd.DataFrame({"sample": ["T1"], "landrace": ["L001"], "model": ["clouds/T1.ply"]}).to_csv(
        project / "samples.tsv", sep="\t", index=False
    )
    write_yaml(project / "my_batch.yaml", {
        "samples": "samples.tsv", "grain_scans": None, "demo": {"enabled": False},
        "gwas": {"genotypes": None},
        "tiller": {"auto": {"axis": {"clamp_grip_mm": 0.0}}},  # the hand-built rig holds no stem in its clamp
    })
    args = ("-s", str(workflow / "Snakefile"), "--configfile", "my_batch.yaml")
    plan = dry_run(project, *args)
    result = snakemake(project, *args, "--cores", "2", timeout_s=600)
    return project, plan, result, traits_from_landmarks(scene.landmarks), args


def test_a_model_column_sends_the_sample_to_the_tiller_stage_alone(model_batch):
    _, plan, _, _, _ = model_batch
    assert plan.counts()["tiller"] == 1 and plan.counts()["tiller_table"] == 1
    assert not plan.rules() & RECONSTRUCTION_RULES
    assert not any(rule.startswith("gwas") for rule in plan.rules())


def test_traits_measured_on_the_given_model_match_its_truth(model_batch):
    project, _, result, truth, _ = model_batch
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    traits = json.loads((project / "results" / "tiller" / "T1" / "traits.json").read_text())
    assert traits["model"] == "clouds/T1.ply"  # the sheet's path, read from the project folder
    table = pd.read_csv(project / "results" / "tables" / "tiller_traits.tsv", sep="\t")
    assert table["sample"].tolist() == ["T1"] and list(table.columns[2:10]) == list(TRAITS)
    assert table.loc[0, "tiller_length_cm"] == pytest.approx(truth["tiller_length_cm"], rel=0.024)


def test_qc_counts_the_tiller_stage_alone_for_a_given_model(model_batch):
    project, _, _, _, _ = model_batch
    row = pd.read_csv(project / "results" / "tables" / "qc.tsv", sep="\t", keep_default_na=False).iloc[0]
    assert (row["last_stage"], row["failed_stage"]) == ("tiller", "")


def test_the_report_holds_the_qc_table_beside_the_tiller_figures(model_batch, chromium):
    project, _, result, _, args = model_batch
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    figures = run_figures(project)
    assert {"results/tables/qc.html", "results/tiller/T1/snapshot.png",
            "results/tiller/trait_distributions.png"} <= set(figures)
    shown = check_report(chromium, build_report(project, *args), figures)
    assert shown.table_rows == {"results/tables/qc.html": 1}  # one row: the batch's one sample
    assert "QC" in shown.page_text
