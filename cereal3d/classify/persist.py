"""Fitted models on disk: one joblib file per model and preset, holding the estimator with the
trait list it was fitted on, its class names, its task, and the versions of scikit-learn, XGBoost
and numpy that wrote it (a pickled estimator is only safe to load with those). Loading refuses a
file written by other versions, or one fitted on another trait list than the caller's."""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Sequence
from typing import Any

import joblib
import numpy as np
import sklearn
import xgboost
from sklearn.base import BaseEstimator

from cereal3d.errors import InputError
from cereal3d.io import atomic_path


def library_versions() -> dict[str, str]:
    return {"scikit-learn": sklearn.__version__, "xgboost": xgboost.__version__,
            "numpy": np.__version__}


@dataclasses.dataclass(frozen=True)
class SavedModel:
    task: str
    model: str
    preset: str
    traits: list[str]
    classes: list[str]
    estimator: BaseEstimator
    chosen: dict[str, Any]
    versions: dict[str, str]


def save_model(path: str | os.PathLike, saved: SavedModel) -> None:
    with atomic_path(path) as tmp:
        joblib.dump(dataclasses.asdict(saved) | {"estimator": saved.estimator}, tmp)


def load_model(path: str | os.PathLike, traits: Sequence[str] | None = None) -> SavedModel:
    """The model in `path`, checked against this installation's versions and, when given, the
    trait list the caller will feed it."""
    try:
        content = joblib.load(path)
        saved = SavedModel(**content)
    except (OSError, EOFError, TypeError, ValueError, KeyError) as error:
        raise InputError(str(path), f"not a cereal3d model file ({error})",
                         "point to a file in results/grains/classify/{task}/model/") from None
    if saved.versions != library_versions():
        raise InputError(str(path), f"written with {_versions(saved.versions)}, this "
                         f"installation has {_versions(library_versions())}",
                         "rerun grain_classify here, or install the versions it names")
    if traits is not None and list(traits) != saved.traits:
        raise InputError(str(path), f"fitted on another trait list ({len(saved.traits)} traits: "
                         f"{', '.join(saved.traits)}), not the {len(traits)} given "
                         f"({', '.join(traits)})", "rerun grain_classify with this trait list "
                         "(classify.traits) or predict with the list the model was fitted on")
    return saved


def _versions(versions: dict[str, str]) -> str:
    return ", ".join(f"{name} {version}" for name, version in versions.items())
