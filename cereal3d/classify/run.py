"""One task end to end: its grains, the cross-validated figures of every model and preset, the
trait importances, and every (model, preset) refitted on all its grains for prediction. The
figures of a task whose folds could not be grouped by scan carry the flag `not_grouped` with the
reason, in every row."""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import Any

import pandas as pd
from joblib import delayed

from cereal3d.classify.cv import (CVSettings, FoldResult, best_pipeline, chosen_params,
                                  cross_validate, fit, fold_table, run_jobs)
from cereal3d.classify.importance import importance_table
from cereal3d.classify.metrics import summarise
from cereal3d.classify.models import ModelSettings, estimator
from cereal3d.classify.persist import SavedModel, library_versions
from cereal3d.classify.tasks import TaskData, TaskSpec, task_data


@dataclasses.dataclass(frozen=True)
class ClassifySettings:
    """Everything grain_classify needs besides the table: tasks, traits, folds, models."""

    tasks: dict[str, TaskSpec]
    traits: list[str]
    exclude_flagged: bool
    models: ModelSettings
    cv: CVSettings

    @classmethod
    def from_config(cls, cfg: dict[str, Any], traits: Sequence[str], threads: int
                    ) -> ClassifySettings:
        return cls({name: TaskSpec.from_config(name, task) for name, task in cfg["tasks"].items()},
                   list(traits), cfg["exclude_flagged"], ModelSettings.from_config(cfg),
                   CVSettings.from_config(cfg, threads))


@dataclasses.dataclass(frozen=True)
class TaskReport:
    data: TaskData
    folds: list[FoldResult]
    metrics: pd.DataFrame       # Table 3: one row per model, preset and fold scheme
    importance: pd.DataFrame    # Table 4: one row per model, preset and trait
    models: list[SavedModel]    # every (model, preset) fitted on all the task's grains


def classify_task(table: pd.DataFrame, task: str, settings: ClassifySettings, source: str
                  ) -> TaskReport:
    spec = settings.tasks[task]
    min_scans = 3 if "tuned" in settings.models.presets else 2
    data = task_data(table, spec, settings.traits, settings.cv.folds, settings.exclude_flagged,
                     min_scans, source)
    folds = cross_validate(data, settings.models, settings.cv)
    metrics = summarise(fold_table(folds))
    metrics.insert(0, "task", task)
    metrics["n_grains"], metrics["n_scans"] = len(data.y), len(set(data.groups))
    metrics["majority_class_pct"] = round(100 * pd.Series(data.y).value_counts(normalize=True)
                                          .max(), 2)
    metrics["chosen"] = [_choices(folds, row.model, row.preset, row.folds)
                         for row in metrics.itertuples()]
    metrics["flags"] = "" if data.grouped else f"not_grouped: {data.not_grouped_because}"
    return TaskReport(data, folds, metrics, importance_table(folds, settings.traits),
                      fit_final_models(data, task, settings))


def _choices(folds: list[FoldResult], model: str, preset: str, scheme: str) -> str:
    """The tuned preset's grid choice in each fold, counted: 'max_depth=4 (7); max_depth=6 (3)'."""
    chosen = [", ".join(f"{k}={v}" for k, v in r.chosen.items()) for r in folds
              if (r.model, r.preset, r.scheme) == (model, preset, scheme)]
    counts = pd.Series([c for c in chosen if c]).value_counts()
    return "; ".join(f"{choice} ({n})" for choice, n in counts.items())


def fit_final_models(data: TaskData, task: str, settings: ClassifySettings) -> list[SavedModel]:
    multiclass = len(data.classes) > 2
    pairs = [(m, p) for p in settings.models.presets for m in settings.models.models]
    fitted = run_jobs([delayed(fit)(estimator(m, p, settings.models, multiclass, data.grouped),
                                    data.X, data.y, data.groups) for m, p in pairs],
                      settings.cv.threads)
    versions = library_versions()
    return [SavedModel(task, m, p, list(data.traits), list(data.classes), best_pipeline(f),
                       chosen_params(f), versions) for (m, p), f in zip(pairs, fitted)]
