"""The workflow's classification rules on a small grain table: grain_classify writes the metrics,
importances, figures and models; grain_predict labels the chosen scans with a saved model; every
figure of the stage is in `snakemake --report` with its caption (read from the report's data, no
browser: the tiller workflow test renders a report in one)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pandas as pd
import pytest

from helpers_workflow import REPO, copy_workflow, snakemake, write_yaml

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from fixtures.grain_table import GrainTableDesign, make_grain_table  # noqa: E402

pytestmark = pytest.mark.workflow
OUT = Path("results/grains/classify")
TARGETS = [str(OUT / "filled" / "predictions.tsv"), str(OUT / "trait_correlation.png")]


@pytest.fixture(scope="module")
def classify_run(tmp_path_factory) -> Path:
    workflow = copy_workflow(tmp_path_factory.mktemp("classify_workflow") / "workflow")
    table = workflow / "grain_input" / "grain_traits.tsv"
    table.parent.mkdir()
    make_grain_table(GrainTableDesign(n_scans=12, seed=4)).table.to_csv(table, sep="\t",
                                                                         index=False)
    overrides = write_yaml(workflow / "overrides.yaml", {"classify": {
        "enabled": True, "table": str(table), "folds": 3, "inner_folds": 2,
        "models": ["nb", "xgboost"], "permutation_repeats": 1,
        "predict": {"enabled": True, "table": str(table), "scans": ["S002", "S005"],
                    "tasks": ["filled"], "model": "xgboost", "preset": "paper"}}})
    result = snakemake(workflow, *TARGETS, "--cores", "2", "--configfile", str(overrides),
                       env={"PYTHONPATH": str(REPO)})  # this checkout's library
    assert result.returncode == 0, result.stdout + result.stderr
    return workflow


def test_grain_classify_and_predict_run_on_a_small_table(classify_run: Path) -> None:
    workflow = classify_run
    metrics = pd.read_csv(workflow / OUT / "filled" / "cv_metrics.tsv", sep="\t")
    assert sorted(zip(metrics["model"], metrics["preset"], metrics["folds"])) == sorted(
        [(m, p, "grouped") for m in ("nb", "xgboost") for p in ("paper", "tuned")]
        + [(m, "paper", "plain") for m in ("nb", "xgboost")])
    assert metrics["accuracy_pct"].between(70, 100).all()
    importance = pd.read_csv(workflow / OUT / "filled" / "importance.tsv", sep="\t")
    assert len(importance) == 4 * 25 and importance["xgboost_gain"].notna().sum() == 2 * 25
    models = sorted(p.name for p in (workflow / OUT / "filled" / "model").glob("*.joblib"))
    assert models == ["nb_paper.joblib", "nb_tuned.joblib", "xgboost_paper.joblib",
                      "xgboost_tuned.joblib"]
    for name in ("confusion_paper", "confusion_tuned", "roc_paper", "roc_tuned"):
        assert (workflow / OUT / "filled" / f"{name}.png").stat().st_size > 10_000

    predictions = pd.read_csv(workflow / OUT / "filled" / "predictions.tsv", sep="\t",
                              keep_default_na=False)
    assert sorted(set(predictions["scan"])) == ["S002", "S005"] and len(predictions) == 50
    assert set(predictions["predicted_filled"]) <= {"filled", "unfilled"}
    total = predictions[["p_filled", "p_unfilled"]].astype(float).sum(axis=1)
    assert (total - 1).abs().max() < 1e-6


def test_every_classification_figure_is_in_the_report_with_a_caption(classify_run: Path) -> None:
    built = snakemake(classify_run, *TARGETS, "--configfile", "overrides.yaml", "--report",
                      "report.html", env={"PYTHONPATH": str(REPO)})
    assert built.returncode == 0, built.stderr[-3000:]
    html = (classify_run / "report.html").read_text()
    script = html.index('<script id="results">')  # the report's data, not a library's variable
    start = html.index("var results = ", script) + len("var results = ")
    entries, _ = json.JSONDecoder().raw_decode(html, start)
    figures = sorted(str(p.relative_to(classify_run)) for p in (classify_run / OUT).rglob("*.png"))
    assert len(figures) == 6  # confusion and ROC per preset, the heatmap, filled per variety
    missing = [f for f in figures if f not in entries]
    assert not missing, f"figures not in the report: {missing}"
    assert all(entries[f]["caption"].strip() for f in figures)
    assert "for task filled" in entries[str(OUT / "filled" / "confusion_paper.png")]["caption"]
