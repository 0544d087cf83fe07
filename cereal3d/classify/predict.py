"""Label new grains with a saved model: the predicted class and one score column per class
(probabilities; decision scores for the SVM, which gives no probabilities)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from cereal3d.classify.metrics import class_scores
from cereal3d.classify.persist import SavedModel
from cereal3d.classify.tasks import check_traits

ID_COLUMNS = ["scan", "position", "row", "column", "species", "variety", "flags"]


def predict_grains(saved: SavedModel, grains: pd.DataFrame, source: str) -> pd.DataFrame:
    """One row per grain of `grains` (read from `source`) with every trait measured: its
    identifiers, the predicted class and the scores. Grains with a missing trait are kept with an
    empty prediction and the flag `trait_missing`, so no grain disappears silently."""
    check_traits(grains, saved.traits, source)
    values = grains[saved.traits].apply(pd.to_numeric, errors="coerce")
    complete = values.notna().all(axis=1).to_numpy()
    out = grains[[c for c in ID_COLUMNS if c in grains.columns]].reset_index(drop=True)
    prefix = "p" if hasattr(saved.estimator, "predict_proba") else "score"
    scores = np.full((len(grains), len(saved.classes)), np.nan)
    predicted = np.full(len(grains), "", dtype=object)
    if complete.any():
        X = values.to_numpy(float)[complete]
        scores[complete] = class_scores(saved.estimator, X)
        predicted[complete] = np.array(saved.classes)[saved.estimator.predict(X)]
    out[f"predicted_{saved.task}"] = predicted
    for k, name in enumerate(saved.classes):
        out[f"{prefix}_{name}"] = scores[:, k]
    out["prediction_flags"] = np.where(complete, "", "trait_missing")
    out["model"] = f"{saved.model} ({saved.preset})"
    return out
