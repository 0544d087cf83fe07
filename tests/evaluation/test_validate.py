"""Validation metrics on known vectors, and the measured/expected pairs from the table and the truth."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from cereal3d.evaluation.tiller import agreement, agreement_table, collect_pairs, scatter


def test_length_metrics_on_known_vectors():
    reference = np.array([10.0, 20.0, 30.0, 40.0])
    measured = np.array([11.0, 19.0, 33.0, 40.0])
    a = agreement(measured, reference, "stem_length_cm", "truth", "cm")
    assert a.n == 4
    assert a.rmse == pytest.approx(np.sqrt((1 + 1 + 9 + 0) / 4))
    assert a.rrmse_pct == pytest.approx(100 * np.sqrt(11 / 4) / 25.0)
    assert a.mape_pct == pytest.approx(100 * np.mean([0.1, 0.05, 0.1, 0.0]))
    assert a.r2 == pytest.approx(1 - 11 / 500)
    assert a.bias == pytest.approx(0.75)


def test_angle_metrics_are_mae_in_degrees_without_percentages():
    a = agreement(np.array([30.0, 44.0, 61.0]), np.array([28.0, 45.0, 60.0]), "flag_leaf_angle_deg", "truth", "deg")
    assert a.mae == pytest.approx(4 / 3)
    assert np.isnan(a.rrmse_pct) and np.isnan(a.mape_pct)


def test_missing_values_are_left_out_and_a_perfect_fit_has_r2_one():
    a = agreement(np.array([1.0, np.nan, 3.0]), np.array([1.0, 2.0, 3.0]), "x_cm", "manual", "cm")
    assert a.n == 2 and a.r2 == pytest.approx(1.0) and a.rmse == 0.0


def test_pairs_from_manual_lengths_and_truth_files(tmp_path):
    table = pd.DataFrame({"sample": ["A", "B"], "landrace": ["L1", "L2"], "tiller_length_cm": [100.0, 110.0],
                          "panicle_length_cm": [20.0, 21.0], "flag_leaf_angle_deg": [30.0, None]})
    table.to_csv(tmp_path / "t.tsv", sep="\t", index=False)
    truth = tmp_path / "truth.json"
    truth.write_text(json.dumps({"traits": {"tiller_length_cm": 101.0, "panicle_length_cm": 20.5,
                                            "flag_leaf_angle_deg": 28.0}}))
    pairs = collect_pairs(str(tmp_path / "t.tsv"), {"A": 99.0, "B": None}, {"B": str(truth)})
    manual = pairs[pairs.reference == "manual"]
    assert manual[["sample", "measured", "expected"]].values.tolist() == [["A", 100.0, 99.0]]
    by_truth = pairs[pairs.reference == "truth"].set_index("trait")
    assert by_truth.loc["panicle_length_cm", "expected"] == 20.5
    metrics = agreement_table(pairs)
    assert set(metrics.reference) == {"manual", "truth"}
    scatter(pairs, metrics, str(tmp_path / "scatter.png"))
    assert (tmp_path / "scatter.png").stat().st_size > 10_000  # one panel per trait and reference


def test_metrics_over_the_unflagged_values_leave_the_flagged_out(tmp_path):
    """B's tiller length carries a flag and is 10 cm out: over all values the rRMSE shows it, over
    the unflagged ones (what a user keeps who drops flagged traits) it does not."""
    table = pd.DataFrame({"sample": ["A", "B", "C"], "landrace": ["L1", "L2", "L3"],
                          "tiller_length_cm": [100.0, 120.0, 90.0],
                          "tiller_length_cm_flags": [None, "leaf_touches_panicle", ""]})
    table.to_csv(tmp_path / "t.tsv", sep="\t", index=False)
    pairs = collect_pairs(str(tmp_path / "t.tsv"), {"A": 101.0, "B": 110.0, "C": 90.0}, {})
    assert pairs.set_index("sample")["flagged"].to_dict() == {"A": False, "B": True, "C": False}
    metrics = agreement_table(pairs).set_index("subset")
    assert metrics.loc["all", "n"] == 3 and metrics.loc["unflagged", "n"] == 2
    assert metrics.loc["unflagged", "rmse"] == pytest.approx(np.sqrt(0.5))
    assert metrics.loc["all", "rmse"] > 5.0
    scatter(pairs, agreement_table(pairs), str(tmp_path / "scatter.png"))  # the flagged point drawn hollow


def test_r2_is_undefined_when_all_references_are_equal():
    reference = np.full(3, 0.1 + 0.2)  # equal up to rounding
    a = agreement(np.array([0.29, 0.31, 0.30]), reference + [0, 1e-17, 0], "x_cm", "truth", "cm")
    assert np.isnan(a.r2) and a.rmse > 0
