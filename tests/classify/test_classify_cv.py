"""Cross-validation promises: the models reach what the fixture's class overlap allows, a shuffled
label gives chance, grouped folds stop a plate leak that plain folds let through, one seed gives
the same figures."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from cereal3d.classify.cv import cross_validate, fold_table, splits
from cereal3d.classify.figures import confusion_figure
from cereal3d.classify.metrics import fold_metrics
from cereal3d.classify.models import ModelSettings
from cereal3d.classify.run import ClassifySettings, classify_task
from cereal3d.classify.tasks import TaskSpec, task_data
from fixtures.grain_table import (TRAITS, GrainTableDesign, bayes_accuracy, classify_config,
                                  make_grain_table)


@pytest.fixture(scope="module")
def grains():
    """1,000 grains on 40 scans (four of each of ten varieties)."""
    return make_grain_table(GrainTableDesign(n_scans=40, seed=11))


def settings(**overrides) -> ClassifySettings:
    cfg = classify_config(**({"folds": 5, "controls": [], "permutation_repeats": 0,
                              "presets": ["paper"]} | overrides))
    return ClassifySettings.from_config(cfg, TRAITS, 2)


def accuracies(report, folds: str = "grouped") -> pd.Series:
    rows = report.metrics[report.metrics["folds"] == folds]
    return rows.set_index(["model", "preset"])["accuracy_pct"] / 100


@pytest.fixture(scope="module")
def shuffled_runs(grains):
    """Each task cross-validated with its real labels and, as the control, shuffled ones: one run
    per task serves both the accuracy and the chance-level promises."""
    return {task: classify_task(grains.table, task, settings(controls=["shuffled"]), "fixture")
            for task in ("filled", "subspecies", "variety")}


@pytest.mark.parametrize("task, below_bayes", [("filled", 0.05), ("variety", 0.12)])
def test_models_reach_the_accuracy_the_class_overlap_allows(grains, shuffled_runs, task,
                                                            below_bayes) -> None:
    """The best model comes within `below_bayes` of the Bayes-optimal accuracy on the latents (an
    upper bound: the traits carry measurement noise) and none beats it by more than sampling
    noise (that would be a leak)."""
    bayes = bayes_accuracy(grains, task)
    achieved = accuracies(shuffled_runs[task])
    assert achieved.max() >= bayes - below_bayes, (bayes, achieved.to_dict())
    assert achieved.max() <= bayes + 0.03, (bayes, achieved.to_dict())


def test_indica_japonica_at_least_99_percent_for_every_model_and_preset(grains) -> None:
    table = grains.table[grains.table["scan"].isin([f"S{i:03d}" for i in range(1, 25)])]
    report = classify_task(table, "subspecies", settings(folds=4, inner_folds=2,
                                                         presets=["paper", "tuned"]), "fixture")
    achieved = accuracies(report)
    assert len(achieved) == 12
    assert (achieved >= 0.99).all(), achieved[achieved < 0.99].to_dict()


@pytest.mark.parametrize("task", ["filled", "subspecies", "variety"])
def test_shuffled_label_control_is_at_chance(shuffled_runs, task) -> None:
    """Labels shuffled across grains: no model beats the majority share by more than two standard
    errors on 1,000 grains (3 points). Below chance is allowed down to 8 points under guessing by
    the class shares: with shuffled labels, a test fold rich in one class leaves its training folds
    poor in it, so cross-validated accuracy falls a little below chance."""
    report = shuffled_runs[task]
    shares = pd.Series(report.data.y).value_counts(normalize=True)
    shuffled = accuracies(report, "shuffled")
    assert len(shuffled) == 6
    assert (shuffled <= shares.max() + 0.03).all(), shuffled.to_dict()
    assert (shuffled >= (shares ** 2).sum() - 0.08).all(), shuffled.to_dict()
    if task != "variety":  # the real labels are learnt (variety: at most ~50 %, see above)
        assert accuracies(report).max() >= shares.max() + 0.2


def test_grouped_folds_stop_a_plate_leak_that_plain_folds_let_through() -> None:
    """A label drawn per scan, unrelated to the grains, and a 5 % offset per scan on every trait:
    plain folds learn the plates and 'predict' the label; grouped folds are at chance. (XGBoost:
    the paper's shallow forest, 24 trees of depth 2, cannot memorise 30 plates, 73 % on plain.)"""
    leaky = make_grain_table(GrainTableDesign(n_scans=30, plate_offset_rel=0.05, seed=5)).table
    scans = sorted(set(leaky["scan"]))
    batch = dict(zip(scans, np.random.default_rng(1).permutation(["a", "b"] * 15)))
    leaky["batch"] = leaky["scan"].map(batch)
    spec = {"label": "batch", "kind": "binary", "positive": "b", "where": {},
            "when_few_scans": "refuse"}
    cfg = settings(tasks={"batch": spec}, models=["xgboost"], controls=["plain"])
    report = classify_task(leaky, "batch", cfg, "fixture")
    assert accuracies(report, "plain").item() >= 0.85
    assert accuracies(report, "grouped").item() <= 0.65


def test_grouped_folds_keep_each_scan_in_one_fold(grains) -> None:
    data = task_data(grains.table, TaskSpec.from_config("variety", classify_config()["tasks"]
                                                        ["variety"]), TRAITS, 4, True, 3, "f")
    for train, test in splits(data.y, data.groups, 4, 0, grouped=True):
        assert not set(data.groups[train]) & set(data.groups[test])


def test_same_seed_gives_the_same_figures_and_another_seed_other_folds(grains) -> None:
    spec = TaskSpec.from_config("filled", classify_config()["tasks"]["filled"])
    table = grains.table[grains.table["scan"].isin([f"S{i:03d}" for i in range(1, 17)])]
    data = task_data(table, spec, TRAITS, 4, True, 3, "f")
    runs = []
    for seed in (7, 7, 8):
        cfg = settings(folds=4, models=["cart", "rf", "mlp", "xgboost"], seed=seed,
                       permutation_repeats=2)
        runs.append(cross_validate(data, cfg.models, cfg.cv))
    pd.testing.assert_frame_equal(fold_table(runs[0]), fold_table(runs[1]))
    assert all(np.array_equal(a.permutation, b.permutation) for a, b in zip(*runs[:2]))
    assert not fold_table(runs[0]).equals(fold_table(runs[2]))


def test_multiclass_auc_is_the_one_vs_rest_macro_mean() -> None:
    from sklearn.metrics import roc_auc_score

    rng = np.random.default_rng(0)
    y = rng.integers(0, 4, 300)
    scores = rng.dirichlet(np.ones(4), 300) + 0.3 * np.eye(4)[y]
    scores /= scores.sum(1, keepdims=True)
    ours = fold_metrics(y, scores.argmax(1), scores, multiclass=True)["auc"]
    assert ours == pytest.approx(roc_auc_score(y, scores, multi_class="ovr", average="macro"))


def test_tuned_preset_chooses_from_the_grid_inside_each_training_fold(grains) -> None:
    cfg = settings(models=["cart"], presets=["tuned"], inner_folds=2)
    report = classify_task(grains.table, "filled", cfg, "fixture")
    grid = ModelSettings.from_config(classify_config()).grids["cart"]
    chosen = [r.chosen for r in report.folds]
    assert len(chosen) == 5
    assert all(c["max_depth"] in grid["max_depth"] and c["min_samples_leaf"] in
               grid["min_samples_leaf"] for c in chosen)
    assert report.metrics["chosen"].iloc[0].count("(") >= 1


def test_a_task_on_one_plate_per_class_runs_plain_folds_flagged_in_every_row() -> None:
    """Ten scans, one per variety: grouped folds cannot hold a variety out and test it; the task
    that allows it runs every preset on plain folds (its plain control is itself), says so in
    every row and in the figures, and the shuffled control still comes out at chance."""
    grains = make_grain_table(GrainTableDesign(n_scans=10, seed=6)).table
    cfg = classify_config(folds=5, inner_folds=2, models=["nb"], controls=["plain", "shuffled"],
                          permutation_repeats=1)
    cfg["tasks"]["variety"]["when_few_scans"] = "plain"
    report = classify_task(grains, "variety", ClassifySettings.from_config(cfg, TRAITS, 1), "f")
    rows = report.metrics.set_index(["preset", "folds"])
    assert sorted(rows.index) == [("paper", "plain"), ("paper", "shuffled"), ("tuned", "plain")]
    assert rows["flags"].str.startswith("not_grouped: too few scans of ind01 (1)").all()
    assert rows.loc[("paper", "plain"), "accuracy_pct"] > 2 * rows.loc[("paper", "shuffled"),
                                                                      "accuracy_pct"]
    assert rows.loc[("tuned", "plain"), "chosen"]  # the inner folds, plain too, chose
    assert len(report.importance) == 2 * len(TRAITS)
    assert "PLAIN folds" in confusion_figure(report, "paper", ["nb"])._suptitle.get_text()
