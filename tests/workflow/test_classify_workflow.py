"""The workflow's classification rules on a small grain table: grain_classify writes the metrics,
importances, figures and models; grain_predict labels the chosen scans with a saved model; the
report of that run holds every classification figure."""

from __future__ import annotations

import sys
from pathlib import Path

import pandas as pd
import pytest

from helpers_browser import check_report
from helpers_workflow import (
    REPO, build_report, copy_workflow, run_figures, snakemake, write_yaml,
)

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from fixtures.grain_table import GrainTableDesign, make_grain_table  # noqa: E402

pytestmark = pytest.mark.workflow
OUT = Path("results/grains/classify")


@pytest.fixture(scope="module")
def classify_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, tuple[str, ...]]:
    """The workflow copy after grain_classify, grain_trait_figures and grain_predict ran, and the
    arguments (targets, config) they ran with."""
    workflow = copy_workflow(tmp_path_factory.mktemp("classify") / "workflow")
    table = workflow / "grain_input" / "grain_traits.tsv"
    table.parent.mkdir()
    make_grain_table(GrainTableDesign(n_scans=12, seed=4)).table.to_csv(table, sep="\t",
                                                                         index=False)
    overrides = write_yaml(workflow / "overrides.yaml", {"classify": {
        "enabled": True, "table": str(table), "folds": 3, "inner_folds": 2,
        "models": ["nb", "xgboost"], "permutation_repeats": 1,
        "predict": {"enabled": True, "table": str(table), "scans": ["S002", "S005"],
                    "tasks": ["filled"], "model": "xgboost", "preset": "paper"}}})
    targets = (str(OUT / "filled" / "predictions.tsv"), str(OUT / "trait_correlation.png"))
    args = (*targets, "--configfile", str(overrides))
    result = snakemake(workflow, *args, "--cores", "2",
                       env={"PYTHONPATH": str(REPO)})  # this checkout's library
    assert result.returncode == 0, result.stdout + result.stderr
    return workflow, args


def test_grain_classify_and_predict_run_on_a_small_table(classify_run) -> None:
    workflow, _ = classify_run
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


def test_the_report_holds_every_classification_figure(classify_run, chromium) -> None:
    workflow, args = classify_run
    figures = run_figures(workflow)
    assert {str(OUT / "filled" / f"{plot}_{preset}.png") for plot in ("confusion", "roc")
            for preset in ("paper", "tuned")} | {str(OUT / "trait_correlation.png"),
                                                 str(OUT / "filled_by_variety.png")} <= set(figures)
    html = build_report(workflow, *args, env={"PYTHONPATH": str(REPO)})
    check_report(chromium, html, figures)
