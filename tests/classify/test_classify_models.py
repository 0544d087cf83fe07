"""The paper preset's settings reach the estimators; saved models load and predict as fitted."""

from __future__ import annotations

import numpy as np
import pytest
from sklearn.model_selection import GridSearchCV, StratifiedGroupKFold, StratifiedKFold
from sklearn.preprocessing import StandardScaler

from cereal3d.classify.models import MODELS, ModelSettings, estimator, paper_estimator
from cereal3d.classify.persist import load_model, save_model
from cereal3d.classify.predict import predict_grains
from cereal3d.classify.run import ClassifySettings, classify_task
from fixtures.grain_table import TRAITS, GrainTableDesign, classify_config, make_grain_table

PAPER = {
    "cart": {"criterion": "entropy", "max_depth": 4, "splitter": "random"},
    "rf": {"n_estimators": 24, "max_depth": 2, "criterion": "gini"},
    "svm": {"kernel": "rbf", "C": 6.0},
    "nb": {},
    "mlp": {"hidden_layer_sizes": (100, 50), "max_iter": 2000, "learning_rate_init": 0.0003237},
    "xgboost": {"n_estimators": 20, "max_depth": 5, "learning_rate": 0.3},
}


@pytest.mark.parametrize("model", MODELS)
def test_paper_preset_parameters_reach_the_estimators(model) -> None:
    settings = ModelSettings.from_config(classify_config())
    pipeline = paper_estimator(model, settings, multiclass=False)
    params = pipeline.named_steps["model"].get_params()
    assert {key: params[key] for key in PAPER[model]} == PAPER[model]
    standardised = isinstance(pipeline.named_steps["scale"], StandardScaler)
    assert standardised == (model in {"svm", "mlp"})


def test_xgboost_objective_follows_the_task() -> None:
    settings = ModelSettings.from_config(classify_config())
    objective = {multiclass: paper_estimator("xgboost", settings, multiclass).named_steps["model"]
                 .get_params()["objective"] for multiclass in (False, True)}
    assert objective == {False: "binary:logistic", True: "multi:softprob"}


def test_tuned_preset_is_a_grouped_grid_search_over_the_config_grid() -> None:
    cfg = classify_config()
    search = estimator("rf", "tuned", ModelSettings.from_config(cfg), multiclass=False,
                       grouped=True)
    assert isinstance(search, GridSearchCV) and isinstance(search.cv, StratifiedGroupKFold)
    assert search.cv.n_splits == cfg["inner_folds"]
    assert search.param_grid == {f"model__{k}": v for k, v in cfg["grids"]["rf"].items()}
    assert search.estimator.named_steps["model"].get_params()["n_estimators"] == 24
    plain = estimator("rf", "tuned", ModelSettings.from_config(cfg), multiclass=False,
                      grouped=False)
    assert type(plain.cv) is StratifiedKFold  # a task that could not be grouped: plain inside too


def test_saved_models_load_and_predict_as_fitted(tmp_path) -> None:
    grains = make_grain_table(GrainTableDesign(n_scans=12, seed=2)).table
    cfg = classify_config(folds=3, controls=[], permutation_repeats=0,
                          models=["svm", "xgboost"], presets=["paper"])
    report = classify_task(grains, "filled", ClassifySettings.from_config(cfg, TRAITS, 1), "t")
    new = make_grain_table(GrainTableDesign(n_scans=2, seed=99)).table
    new.loc[3, "h_mm"] = np.nan
    for fitted in report.models:
        path = tmp_path / f"{fitted.model}.joblib"
        save_model(path, fitted)
        loaded = load_model(path, TRAITS)
        assert loaded.model == fitted.model and loaded.traits == list(TRAITS)
        assert loaded.classes == ["filled", "unfilled"]
        table = predict_grains(loaded, new, "new.tsv")
        complete = new[list(TRAITS)].notna().all(axis=1).to_numpy()
        expected = np.array(fitted.classes)[fitted.estimator.predict(new[list(TRAITS)]
                                                                    .to_numpy()[complete])]
        assert list(table["predicted_filled"][complete]) == list(expected)
        assert table.loc[3, "predicted_filled"] == "" and table.loc[3, "prediction_flags"] == \
            "trait_missing"
        if fitted.model == "xgboost":  # probabilities that sum to one; the SVM gives scores
            p = table[["p_filled", "p_unfilled"]].to_numpy()[complete]
            assert np.allclose(p.sum(1), 1)
        else:
            assert "score_unfilled" in table.columns
        # On unseen grains of the same design the saved model is as good as its CV said.
        truth = new["filled"].to_numpy()[complete]
        assert np.mean(table["predicted_filled"][complete] == truth) >= 0.75
