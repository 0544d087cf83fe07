"""The tiller, tiller_table, tiller figure and validate_tiller rules end to end on given models (one
automatic, one with CloudCompare picks), through Snakemake in a throw-away copy of the workflow;
then `snakemake --report` on that run: every figure it wrote is in the report with its caption, and
the report renders in a real headless browser with no console errors and every image decoding
(tests/helpers_browser.py)."""

from __future__ import annotations

import json

import numpy as np
import open3d as o3d
import pandas as pd
import pytest

from cereal3d.tiller.landmarks import TRAITS, traits_from_landmarks, write_picked_points
from fixtures.tiller_clouds import SceneSpec, make_scene
from helpers_browser import check_report
from helpers_workflow import (
    build_report, copy_workflow, run_figures, snakemake, write_yaml,
)

pytestmark = [pytest.mark.workflow, pytest.mark.slow]


def _write_model(path, scene) -> None:
    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(scene.points_mm))
    cloud.colors = o3d.utility.Vector3dVector(scene.colors / 255.0)
    path.parent.mkdir(parents=True, exist_ok=True)
    o3d.io.write_point_cloud(str(path), cloud)


@pytest.fixture(scope="module")
def tiller_run(tmp_path_factory):
    work = copy_workflow(tmp_path_factory.mktemp("tiller_workflow"))
    (work / "Snakefile").write_text('configfile: "config/config.yaml"\n\ninclude: "rules/common.smk"\n'
                                    'include: "rules/tiller.smk"\ninclude: "rules/evaluate.smk"\n\n'
                                    "rule all:\n    input:\n        get_final_targets,\n    default_target: True\n")
    truths = {}
    for sample, seed in (("A1", 21), ("B2", 22)):
        scene = make_scene(np.random.default_rng(seed), SceneSpec())
        _write_model(work / "results" / "models" / f"{sample}.ply", scene)
        truth = traits_from_landmarks(scene.landmarks)
        truths[sample] = truth
        (work / "truth" / sample / "truth").mkdir(parents=True)
        (work / "truth" / sample / "truth" / "truth.json").write_text(json.dumps({"traits": truth}))
        (work / "captures" / sample / "images").mkdir(parents=True)
        (work / "captures" / sample / "depth").mkdir(parents=True)
        if sample == "B2":
            write_picked_points(work / "picks" / "B2.pp", scene.landmarks)
    rig_only = make_scene(np.random.default_rng(23), SceneSpec())
    rig = np.isin(rig_only.organ, ["wall", "support", "outlier"])
    _write_model(work / "results" / "models" / "C3.ply",
                 type(rig_only)(rig_only.points_mm[rig], rig_only.colors[rig], rig_only.organ[rig], {}))
    for folder in ("images", "depth"):
        (work / "captures" / "C3" / folder).mkdir(parents=True)
    sheet = pd.DataFrame({
        "sample": ["A1", "B2", "C3"], "landrace": ["L001", "L002", "L003"],
        "images": [f"captures/{s}/images" for s in ("A1", "B2", "C3")],
        "depth": [f"captures/{s}/depth" for s in ("A1", "B2", "C3")],
        "manual_tiller_length_cm": [round(truths["A1"]["tiller_length_cm"], 1), None, None],
        "landmarks": [None, "picks/B2.pp", None],
    })
    sheet.to_csv(work / "samples.tsv", sep="\t", index=False)
    (work / "grain_scans.tsv").write_text("scan\tply\tspecies\tvariety\tlayout\n")  # no grain scans
    overrides = write_yaml(work / "override.yaml", {
        "samples": "samples.tsv", "grain_scans": "grain_scans.tsv", "demo": {"enabled": False},
        "tiller": {"auto": {"axis": {"clamp_grip_mm": 0.0}},  # the hand-built rig holds no stem in its clamp
                   "on_error": "flag"},
        "validation": {"truth_root": "truth"},
    })
    result = snakemake(work, "--cores", "2", "--configfile", "config/config.yaml", str(overrides), timeout_s=600)
    return work, truths, result


def test_rules_run_and_write_a_row_per_sample_with_units_and_flags(tiller_run):
    work, truths, result = tiller_run
    assert result.returncode == 0, result.stderr[-3000:]
    table = pd.read_csv(work / "results" / "tables" / "tiller_traits.tsv", sep="\t")
    assert table["sample"].tolist() == ["A1", "B2", "C3"]
    assert list(table.columns[2:10]) == list(TRAITS)
    assert table.loc[0, "tiller_length_cm"] == pytest.approx(truths["A1"]["tiller_length_cm"], rel=0.024)


def test_with_on_error_flag_a_model_without_a_tiller_gets_empty_flagged_traits(tiller_run):
    work, _, _ = tiller_run
    row = pd.read_csv(work / "results" / "tables" / "tiller_traits.tsv", sep="\t").set_index("sample").loc["C3"]
    assert row[list(TRAITS)].isna().all()
    assert all("no tiller found" in row[f"{name}_flags"] for name in TRAITS)


def test_a_sample_with_picks_is_measured_from_them(tiller_run):
    work, truths, _ = tiller_run
    traits = json.loads((work / "results" / "tiller" / "B2" / "traits.json").read_text())["traits"]
    assert {name: t["method"] for name, t in traits.items()} == dict.fromkeys(TRAITS, "landmarks")
    assert {name: t["value"] for name, t in traits.items()} == pytest.approx(truths["B2"], abs=1e-4)


def test_validation_compares_with_manual_and_truth(tiller_run):
    work, _, _ = tiller_run
    metrics = pd.read_csv(work / "results" / "validation" / "tiller_metrics.tsv", sep="\t")
    metrics = metrics[metrics.subset == "all"]
    manual = metrics[(metrics.reference == "manual") & (metrics.trait == "tiller_length_cm")]
    assert manual["n"].tolist() == [1] and manual["mape_pct"].iloc[0] < 2.4
    truth = metrics[metrics.reference == "truth"].set_index("trait")
    assert set(truth.index) == set(TRAITS) and (truth["n"] == 2).all()


def test_every_figure_of_the_run_is_in_the_report_renders_and_loads(tiller_run, chromium):
    work, _, result = tiller_run
    assert result.returncode == 0, result.stderr[-3000:]
    html = build_report(work, "--cores", "1", "--configfile", "config/config.yaml", "override.yaml")
    figures = run_figures(work)
    assert {"results/tiller/trait_distributions.png", "results/tiller/trait_correlations.png",
            "results/tiller/A1/snapshot.png", "results/validation/tiller_scatter.png"} <= set(figures)
    shown = check_report(chromium, html, figures)
    assert "Tiller" in shown.page_text  # the report's menu lists the figures' category
