"""Cross-validation: stratified k folds grouped by scan, one seed, every model and preset.

Grouping keeps all grains of one scan (one plate) in one fold, so a model is never tested on a
plate it was trained on; a per-plate effect (a calibration drift, one variety per plate) cannot
then pass for skill. Two optional controls run the paper preset again: on plain stratified folds
(`plain`, the grouping's effect made visible) and on the task's folds with the labels shuffled
across grains (`shuffled`, which must come out at chance). For the tuned preset the grid search
runs inside each training fold, on inner folds grouped by scan as well, so no test grain chooses a
parameter. A task whose data could not be grouped (see `tasks`) runs every preset on plain folds,
inner ones included; its plain control is then the task itself and is not repeated.

Each fold also gives the permutation importance of every trait on its test grains (the drop in
accuracy when that trait's values are shuffled) and, for XGBoost, the gain of each trait.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
import pandas as pd
from joblib import Parallel, delayed, parallel_config
from sklearn.base import BaseEstimator, clone
from sklearn.inspection import permutation_importance
from sklearn.model_selection import GridSearchCV, StratifiedGroupKFold, StratifiedKFold
from threadpoolctl import threadpool_limits

from cereal3d.classify.metrics import class_scores, fold_metrics
from cereal3d.classify.models import ModelSettings, estimator
from cereal3d.classify.tasks import TaskData

SCHEMES = ("grouped", "plain", "shuffled")


@dataclasses.dataclass(frozen=True)
class CVSettings:
    folds: int
    seed: int
    controls: tuple[str, ...]      # extra schemes for the paper preset: plain, shuffled
    permutation_repeats: int
    threads: int

    @classmethod
    def from_config(cls, cfg: dict[str, Any], threads: int) -> CVSettings:
        return cls(cfg["folds"], cfg["seed"], tuple(cfg["controls"]),
                   cfg["permutation_repeats"], threads)


@dataclasses.dataclass(frozen=True)
class FoldResult:
    """One model's result on one test fold."""

    model: str
    preset: str
    scheme: str
    fold: int
    test: np.ndarray                # indices of the test grains
    predicted: np.ndarray           # class index per test grain
    scores: np.ndarray              # (n_test, n_classes)
    metrics: dict[str, float]
    permutation: np.ndarray | None  # accuracy drop per trait (the task's own scheme only)
    gain: np.ndarray | None         # XGBoost gain per trait, summing to 1
    chosen: dict[str, Any]          # the tuned preset's grid choice


def splits(y: np.ndarray, groups: np.ndarray, folds: int, seed: int, grouped: bool
           ) -> list[tuple[np.ndarray, np.ndarray]]:
    """Stratified folds, grouped by scan or (for the control) not."""
    if grouped:
        grouped_folds = StratifiedGroupKFold(folds, shuffle=True, random_state=seed)
        return list(grouped_folds.split(y, y, groups))
    return list(StratifiedKFold(folds, shuffle=True, random_state=seed).split(y, y))


def fit(model: BaseEstimator, X: np.ndarray, y: np.ndarray, groups: np.ndarray) -> BaseEstimator:
    """Fit a fresh copy; a grid search on grouped inner folds gets the scans to group them by."""
    model = clone(model)
    if isinstance(model, GridSearchCV):
        grouped = isinstance(model.cv, StratifiedGroupKFold)
        return model.fit(X, y, groups=groups if grouped else None)
    return model.fit(X, y)


def cross_validate(data: TaskData, models: ModelSettings, cv: CVSettings) -> list[FoldResult]:
    """Every (model, preset) on the task's folds (grouped by scan, or plain where the task
    could not be grouped), and the paper preset on the control schemes."""
    multiclass = len(data.classes) > 2
    shuffled = np.random.default_rng(cv.seed).permutation(data.y)
    jobs = []
    for scheme in dict.fromkeys((data.scheme, *cv.controls)):
        y = shuffled if scheme == "shuffled" else data.y
        grouped = data.grouped and scheme != "plain"
        folds = splits(y, data.groups, cv.folds, cv.seed, grouped)
        presets = models.presets if scheme == data.scheme else ("paper",)
        for preset in presets:
            for model in models.models:
                spec = estimator(model, preset, models, multiclass, grouped)
                for fold, (train, test) in enumerate(folds):
                    jobs.append(delayed(_run_fold)(spec, model, preset, scheme, fold, train, test,
                                                   data.X, y, data.groups, multiclass,
                                                   scheme == data.scheme, cv))
    return run_jobs(jobs, cv.threads)


def run_jobs(jobs: list, threads: int) -> list:
    """The jobs, `threads` at a time, each on one thread (BLAS and OpenMP included).

    The jobs are many small independent fits, so running them side by side is what uses the
    cores; threaded BLAS inside one fit of small matrices (an MLP's batches of 200 grains) only
    adds overhead, several times the CPU of a single-threaded fit."""
    with threadpool_limits(1), parallel_config("loky", inner_max_num_threads=1):
        return Parallel(n_jobs=threads)(jobs)


def _run_fold(spec: BaseEstimator, model: str, preset: str, scheme: str, fold: int,
              train: np.ndarray, test: np.ndarray, X: np.ndarray, y: np.ndarray,
              groups: np.ndarray, multiclass: bool, own_scheme: bool, cv: CVSettings
              ) -> FoldResult:
    fitted = fit(spec, X[train], y[train], groups[train])
    predicted = fitted.predict(X[test])
    scores = class_scores(fitted, X[test])
    permutation = None
    if own_scheme and cv.permutation_repeats:
        permutation = permutation_importance(fitted, X[test], y[test], scoring="accuracy",
                                             n_repeats=cv.permutation_repeats,
                                             random_state=cv.seed).importances_mean
    return FoldResult(model, preset, scheme, fold, test, predicted, scores,
                      fold_metrics(y[test], predicted, scores, multiclass), permutation,
                      xgboost_gain(fitted) if model == "xgboost" else None, chosen_params(fitted))


def best_pipeline(fitted: BaseEstimator) -> BaseEstimator:
    """The fitted pipeline itself, or the one a grid search refitted with its best choice."""
    return fitted.best_estimator_ if isinstance(fitted, GridSearchCV) else fitted


def xgboost_gain(fitted: BaseEstimator) -> np.ndarray:
    """Each trait's share of XGBoost's mean gain per split (its feature_importances_ by gain)."""
    booster = best_pipeline(fitted).named_steps["model"].get_booster()
    n_traits = booster.num_features()
    gain = booster.get_score(importance_type="gain")
    values = np.array([gain.get(f"f{i}", 0.0) for i in range(n_traits)])
    return values / values.sum() if values.sum() > 0 else values


def chosen_params(fitted: BaseEstimator) -> dict[str, Any]:
    if not isinstance(fitted, GridSearchCV):
        return {}
    return {key.removeprefix("model__"): value for key, value in fitted.best_params_.items()}


def fold_table(results: list[FoldResult]) -> pd.DataFrame:
    """One row per (model, preset, scheme, fold): accuracy, f1, auc."""
    return pd.DataFrame([{"model": r.model, "preset": r.preset, "folds": r.scheme,
                          "fold": r.fold, **r.metrics} for r in results])


def out_of_fold(results: list[FoldResult], model: str, preset: str, scheme: str, n_grains: int
                ) -> tuple[np.ndarray, np.ndarray]:
    """Each grain's predicted class and scores from the fold of `scheme` that tested it."""
    chosen = [r for r in results if (r.model, r.preset, r.scheme) == (model, preset, scheme)]
    predicted = np.empty(n_grains, dtype=int)
    scores = np.empty((n_grains, chosen[0].scores.shape[1]))
    for r in chosen:
        predicted[r.test], scores[r.test] = r.predicted, r.scores
    return predicted, scores
