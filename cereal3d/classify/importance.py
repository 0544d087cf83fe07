"""Trait importance over the task's own folds (the paper's Table 4 layout; grouped by scan unless
the task could not be grouped).

Permutation importance (mean drop in test-fold accuracy when one trait's values are shuffled) is
given for every model and preset; XGBoost's gain share besides. Both are means over the folds, with
their SD over folds, and measured on test grains only, so an over-fitted trait does not look
important. Traits are ranked within each model and preset, most important first (by gain for
XGBoost). With classify.permutation_repeats 0 the table is empty.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd

from cereal3d.classify.cv import FoldResult

COLUMNS = ["model", "preset", "trait", "rank", "permutation_accuracy_drop", "permutation_sd",
           "xgboost_gain", "xgboost_gain_sd"]


def importance_table(results: Sequence[FoldResult], traits: Sequence[str]) -> pd.DataFrame:
    rows = []
    measured = [r for r in results if r.permutation is not None]  # the task's own folds
    keys = dict.fromkeys((r.model, r.preset) for r in measured)
    for model, preset in keys:
        mine = [r for r in measured if (r.model, r.preset) == (model, preset)]
        permutation = np.array([r.permutation for r in mine])
        gains = np.array([r.gain for r in mine]) if mine[0].gain is not None else None
        order = np.argsort(-(gains.mean(0) if gains is not None else permutation.mean(0)),
                           kind="stable")
        for rank, i in enumerate(order, start=1):
            rows.append({
                "model": model, "preset": preset, "trait": traits[i], "rank": rank,
                "permutation_accuracy_drop": permutation[:, i].mean(),
                "permutation_sd": permutation[:, i].std(ddof=1),
                "xgboost_gain": gains[:, i].mean() if gains is not None else np.nan,
                "xgboost_gain_sd": gains[:, i].std(ddof=1) if gains is not None else np.nan})
    return pd.DataFrame(rows, columns=COLUMNS).round(5)
