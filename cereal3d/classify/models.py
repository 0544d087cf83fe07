"""The six classifiers and the two presets.

`paper` builds each model with the paper's settings (config `classify.paper`); `tuned` starts from
the same settings and chooses the values of `classify.grids` by grid search on the training grains
alone (inner folds grouped by scan, as the outer ones are), so a tuned figure is as honest as a
paper one. SVM and MLP see
standardised traits (their scales differ by three orders of magnitude: c_xy ~1, V_mm3 ~20); the
trees and naive Bayes see the traits as measured. XGBoost's objective follows the task: logistic
for a binary task, softprob for a multi-class one.
"""

from __future__ import annotations

import dataclasses
from typing import Any

from sklearn.base import BaseEstimator
from sklearn.ensemble import RandomForestClassifier
from sklearn.model_selection import GridSearchCV, StratifiedGroupKFold, StratifiedKFold
from sklearn.naive_bayes import GaussianNB
from sklearn.neural_network import MLPClassifier
from sklearn.pipeline import Pipeline
from sklearn.preprocessing import StandardScaler
from sklearn.svm import SVC
from sklearn.tree import DecisionTreeClassifier
from xgboost import XGBClassifier

from cereal3d.errors import InputError

MODELS = ("cart", "rf", "svm", "nb", "mlp", "xgboost")
PRESETS = ("paper", "tuned")
STANDARDISED = {"svm", "mlp"}


@dataclasses.dataclass(frozen=True)
class ModelSettings:
    """Which models run, each one's paper settings, and each one's tuning grid."""

    models: tuple[str, ...]
    presets: tuple[str, ...]
    paper: dict[str, dict[str, Any]]
    grids: dict[str, dict[str, list[Any]]]
    inner_folds: int
    seed: int

    @classmethod
    def from_config(cls, cfg: dict[str, Any]) -> ModelSettings:
        return cls(tuple(cfg["models"]), tuple(cfg["presets"]),
                   {m: _tuples(p) for m, p in cfg["paper"].items()},
                   {m: {k: [_tuple(v) for v in values] for k, values in g.items()}
                    for m, g in cfg["grids"].items()}, cfg["inner_folds"], cfg["seed"])


def _tuple(value: Any) -> Any:
    """Lists in the config stand for tuples (MLP layer sizes)."""
    return tuple(value) if isinstance(value, list) else value


def _tuples(params: dict[str, Any]) -> dict[str, Any]:
    return {key: _tuple(value) for key, value in params.items()}


def paper_estimator(model: str, settings: ModelSettings, multiclass: bool) -> Pipeline:
    """`model` with the paper's settings, inputs standardised where the model needs it."""
    params = dict(settings.paper[model])
    seed = settings.seed
    if model == "cart":
        estimator: BaseEstimator = DecisionTreeClassifier(random_state=seed, **params)
    elif model == "rf":
        estimator = RandomForestClassifier(random_state=seed, n_jobs=1, **params)
    elif model == "svm":
        estimator = SVC(random_state=seed, **params)
    elif model == "nb":
        estimator = GaussianNB(**params)
    elif model == "mlp":
        estimator = MLPClassifier(random_state=seed, **params)
    elif model == "xgboost":
        objective = "multi:softprob" if multiclass else "binary:logistic"
        estimator = XGBClassifier(objective=objective, random_state=seed, n_jobs=1,
                                  tree_method="hist", verbosity=0, **params)
    else:
        raise ValueError(f"unknown model {model}")
    scale = StandardScaler() if model in STANDARDISED else "passthrough"
    return Pipeline([("scale", scale), ("model", estimator)])


def estimator(model: str, preset: str, settings: ModelSettings, multiclass: bool, grouped: bool
              ) -> BaseEstimator:
    """The estimator that `preset` fits: the paper's, or a grid search around it whose inner
    folds (stratified; grouped by scan when `grouped`: pass `groups` to fit) choose among
    `classify.grids[model]`."""
    base = paper_estimator(model, settings, multiclass)
    if preset == "paper":
        return base
    grid = settings.grids[model]
    unknown = sorted(set(grid) - set(base.named_steps["model"].get_params()))
    if unknown:
        raise InputError(f"classify.grids.{model}", f"{', '.join(unknown)} is not a parameter "
                         f"of {type(base.named_steps['model']).__name__}",
                         "use the estimator's parameter names")
    fold_kind = StratifiedGroupKFold if grouped else StratifiedKFold
    inner = fold_kind(settings.inner_folds, shuffle=True, random_state=settings.seed)
    return GridSearchCV(base, {f"model__{k}": v for k, v in grid.items()}, cv=inner,
                        scoring="accuracy", n_jobs=1, refit=True)
