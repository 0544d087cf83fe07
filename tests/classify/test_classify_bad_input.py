"""Bad input to the classification stage: each refused with an InputError naming its cause."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from cereal3d.classify import persist
from cereal3d.classify.predict import predict_grains
from cereal3d.classify.run import ClassifySettings, classify_task
from cereal3d.classify.tasks import TaskSpec, task_data
from cereal3d.grains.table import read_grain_table
from cereal3d.errors import InputError
from fixtures.grain_table import TRAITS, GrainTableDesign, classify_config, make_grain_table

CONFIG = classify_config()
FILLED = TaskSpec.from_config("filled", CONFIG["tasks"]["filled"])
VARIETY = TaskSpec.from_config("variety", CONFIG["tasks"]["variety"])


@pytest.fixture(scope="module")
def grains():
    return make_grain_table(GrainTableDesign(n_scans=20, seed=3)).table


def refused(table, spec=FILLED, folds=10, min_scans=3, traits=TRAITS) -> str:
    with pytest.raises(InputError) as error:
        task_data(table, spec, traits, folds, True, min_scans, "grain_traits.tsv")
    return str(error.value)


def test_task_with_one_class_is_refused(grains) -> None:
    message = refused(grains.assign(filled="filled"))
    assert "grain_traits.tsv, task filled: only one class (filled)" in message


def test_binary_task_with_three_classes_is_refused(grains) -> None:
    table = grains.copy()
    table.loc[:30, "filled"] = "half"
    assert "binary task but the grains hold 3 classes" in refused(table)


def test_too_few_grains_of_a_class_for_the_folds_is_refused(grains) -> None:
    table = grains.copy()
    unfilled = np.flatnonzero(table["filled"] == "unfilled")
    table.loc[unfilled[7:], "filled"] = "filled"  # 7 unfilled grains left
    message = refused(table)
    assert "too few grains for the folds: unfilled has 7" in message
    assert "at least 10 per class" in message


def test_too_few_scans_for_the_folds_is_refused(grains) -> None:
    table = grains[grains["scan"].isin(sorted(set(grains["scan"]))[:8])]
    assert "8 scans for 10 folds grouped by scan" in refused(table, folds=10)


def test_class_on_too_few_scans_for_nested_folds_is_refused(grains) -> None:
    # 20 scans over 10 varieties: two scans each, too few for the tuned preset's inner folds.
    message = refused(grains, spec=VARIETY, folds=5, min_scans=3)
    assert "too few scans of" in message and "ind01 (2)" in message
    assert "when_few_scans to plain" in message


def test_a_task_that_allows_plain_folds_says_why_they_are_not_grouped(grains) -> None:
    plain = dataclasses.replace(VARIETY, when_few_scans="plain")
    data = task_data(grains, plain, TRAITS, 5, True, 3, "t")
    assert not data.grouped and data.scheme == "plain"
    assert data.not_grouped_because.startswith("too few scans of ind01 (2)")
    few_scans = grains[grains["scan"].isin(sorted(set(grains["scan"]))[:8])]
    data = task_data(few_scans, dataclasses.replace(FILLED, when_few_scans="plain"), TRAITS, 10,
                     True, 3, "t")
    assert data.not_grouped_because == "8 scans for 10 folds grouped by scan"
    # Plain folds still need as many grains of each class as folds.
    ind01 = np.flatnonzero(grains["variety"] == "ind01")
    assert "too few grains for the folds: ind01 has 7" in refused(
        grains.drop(index=ind01[7:]), spec=plain, folds=10)
    # Enough plates per class: grouped, whatever the task allows.
    assert task_data(grains, dataclasses.replace(FILLED, when_few_scans="plain"), TRAITS, 10,
                     True, 3, "t").grouped


def test_missing_trait_column_is_refused(grains) -> None:
    assert "trait column(s) S_xy_mm2 missing" in refused(grains.drop(columns="S_xy_mm2"))


def test_all_empty_trait_column_is_refused(grains) -> None:
    assert "trait column(s) c_xz hold no number" in refused(grains.assign(c_xz=np.nan))


def test_constant_trait_column_is_refused(grains) -> None:
    assert "trait column(s) l_h hold one value for every grain" in refused(grains.assign(l_h=3.0))


def test_size_trait_not_above_zero_is_refused(grains) -> None:
    table = grains.copy()
    table.loc[4, "V_mm3"] = -2.0
    assert "size trait(s) V_mm3 hold values <= 0" in refused(table)


def test_grains_with_a_missing_trait_are_left_out_and_counted(grains) -> None:
    table = grains.copy()
    table.loc[[0, 5], "V_mm3"] = np.nan
    data = task_data(table, FILLED, TRAITS, 10, True, 3, "t")
    assert data.n_incomplete_left_out == 2 and len(data.y) == len(table) - 2


def test_flagged_grains_are_left_out_by_default(grains) -> None:
    table = grains.copy()
    table.loc[[1, 2, 3], "flags"] = "touching"
    assert task_data(table, FILLED, TRAITS, 10, True, 3, "t").n_flagged_left_out == 3
    assert len(task_data(table, FILLED, TRAITS, 10, False, 3, "t").y) == len(table)


@pytest.fixture(scope="module")
def saved_model(grains, tmp_path_factory):
    """A naive Bayes model of the filled task, saved."""
    cfg = classify_config(folds=3, controls=[], permutation_repeats=0, models=["nb"],
                          presets=["paper"])
    report = classify_task(grains, "filled", ClassifySettings.from_config(cfg, TRAITS, 1), "t")
    path = tmp_path_factory.mktemp("model") / "nb_paper.joblib"
    persist.save_model(path, report.models[0])
    return path


def test_model_from_another_trait_list_is_refused(saved_model) -> None:
    with pytest.raises(InputError) as error:
        persist.load_model(saved_model, TRAITS[:-1])
    assert "fitted on another trait list (25 traits" in str(error.value)
    assert "not the 24 given" in str(error.value)


def test_new_grains_without_a_trait_of_the_model_are_refused(saved_model, grains) -> None:
    with pytest.raises(InputError) as error:
        predict_grains(persist.load_model(saved_model), grains.drop(columns="w_mm"), "new.tsv")
    assert "new.tsv: trait column(s) w_mm missing" in str(error.value)


def test_model_from_other_library_versions_is_refused(saved_model, monkeypatch) -> None:
    monkeypatch.setattr(persist.sklearn, "__version__", "0.24.2")
    with pytest.raises(InputError) as error:
        persist.load_model(saved_model, TRAITS)
    assert "written with scikit-learn 1.9.1" in str(error.value)
    assert "this installation has scikit-learn 0.24.2" in str(error.value)


def test_table_read_back_keeps_unknown_labels_empty_and_counts_only_known(grains, tmp_path) -> None:
    table = grains.copy()
    table.loc[:9, "filled"] = ""
    path = tmp_path / "grain_traits.tsv"
    table.to_csv(path, sep="\t", index=False)
    read = read_grain_table(str(path))
    assert (read.loc[:9, "filled"] == "").all() and (read["flags"] == "").all()
    assert len(task_data(read, FILLED, TRAITS, 10, True, 3, "t").y) == len(table) - 10


def test_skipped_scans_leave_the_table_read_back(grains, tmp_path) -> None:
    path = tmp_path / "grain_traits.tsv"
    grains.to_csv(path, sep="\t", index=False)
    skipped = sorted(set(grains["scan"].astype(str)))[:2]
    read = read_grain_table(str(path), skip_scans=skipped)
    assert not read["scan"].isin(skipped).any()
    assert len(read) == (~grains["scan"].astype(str).isin(skipped)).sum()


def test_unreadable_table_is_refused(tmp_path) -> None:
    path = tmp_path / "grain_traits.tsv"
    path.write_text("")
    with pytest.raises(InputError) as error:
        read_grain_table(str(path))
    assert "cannot be read as a TSV table" in str(error.value)
