"""Accuracy, F1 and AUC of one test fold, and their mean and spread over folds (the paper's
Table 3 layout).

For a binary task, F1 and AUC are those of the positive class (class index 1). For a multi-class
task, F1 is the macro mean over the classes present in the fold's test grains and AUC the
one-vs-rest macro mean over those classes, each class's AUC ranking its own score column; this
equals scikit-learn's `multi_class="ovr"` average but also accepts decision scores (SVM), which
need not sum to one. A fold whose test grains hold one class has no AUC, and a binary fold whose
test grains hold no positive grain has no F1 (its precision and recall are undefined; scoring it 0
would drag the mean down for a model that made no error): NaN, left out of the mean, and the
number of folds that had each is reported. Grouped folds of few scans often hold one class.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from sklearn.base import BaseEstimator
from sklearn.metrics import accuracy_score, f1_score, roc_auc_score


def class_scores(model: BaseEstimator, X: np.ndarray) -> np.ndarray:
    """One score column per class, higher meaning more likely: probabilities where the model
    gives them, else its decision function (SVM), as (n, 2) for a binary task."""
    if hasattr(model, "predict_proba"):
        return model.predict_proba(X)
    decision = model.decision_function(X)
    return np.column_stack([-decision, decision]) if decision.ndim == 1 else decision


def fold_metrics(y_true: np.ndarray, y_pred: np.ndarray, scores: np.ndarray,
                 multiclass: bool) -> dict[str, float]:
    present = np.unique(y_true)
    if multiclass:
        f1 = f1_score(y_true, y_pred, labels=present, average="macro", zero_division=0)
        aucs = [roc_auc_score(y_true == k, scores[:, k]) for k in present]
        auc = float(np.mean(aucs)) if len(present) > 1 else np.nan
    else:
        f1 = f1_score(y_true, y_pred, pos_label=1, zero_division=0) if 1 in present else np.nan
        auc = roc_auc_score(y_true, scores[:, 1]) if len(present) > 1 else np.nan
    return {"accuracy": accuracy_score(y_true, y_pred), "f1": float(f1), "auc": float(auc)}


def summarise(folds: pd.DataFrame) -> pd.DataFrame:
    """Per model and preset (and fold scheme): mean and SD over folds of accuracy (in %), F1, AUC.

    `folds` holds one row per (model, preset, scheme, fold) with accuracy, f1 and auc columns.
    """
    keys = ["model", "preset", "folds"]
    grouped = folds.groupby(keys, sort=False)
    table = pd.DataFrame({
        "accuracy_pct": grouped["accuracy"].mean() * 100,
        "accuracy_sd_pct": grouped["accuracy"].std(ddof=1) * 100,
        "f1": grouped["f1"].mean(), "f1_sd": grouped["f1"].std(ddof=1),
        "auc": grouped["auc"].mean(), "auc_sd": grouped["auc"].std(ddof=1),
        "n_folds": grouped.size(), "n_folds_with_f1": grouped["f1"].count(),
        "n_folds_with_auc": grouped["auc"].count(),
    }).reset_index()
    return table.round({"accuracy_pct": 2, "accuracy_sd_pct": 2, "f1": 4, "f1_sd": 4,
                        "auc": 4, "auc_sd": 4})
