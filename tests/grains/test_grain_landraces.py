"""Grain traits per landrace: which grains count, the minimum count, and landraces the GWAS lacks."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from cereal3d.errors import InputError
from cereal3d.grains.landraces import LandraceMeanRules, landrace_means
from cereal3d.gwas.phenotypes import CleaningRules, assemble
from fixtures.defaults import default_config

RULES = LandraceMeanRules(("l_mm", "w_mm"), min_grains=3, fill="filled")


def _grains() -> pd.DataFrame:
    """L1: four filled grains (one flagged), one unfilled, one unlabelled; L2: two filled; a scan
    without landrace."""
    rows = [("s1", "L1", "filled", "", 7.0, 2.0), ("s1", "L1", "filled", "", 7.2, 2.2),
            ("s2", "L1", "filled", "", 7.4, 2.4), ("s2", "L1", "filled", "low_coverage", 9.9, 9.9),
            ("s2", "L1", "unfilled", "", 6.0, 1.0), ("s2", "L1", None, "", 5.0, 1.0),
            ("s3", "L2", "filled", "", 6.0, 3.0), ("s3", "L2", "filled", "", 6.2, 3.2),
            ("s4", None, "filled", "", 1.0, 1.0)]
    return pd.DataFrame(rows, columns=["scan", "landrace", "filled", "flags", "l_mm", "w_mm"])


def test_flagged_unfilled_and_unlabelled_grains_are_left_out_and_counted():
    table = landrace_means(_grains(), RULES, "grains.tsv").set_index("landrace")
    assert table.index.tolist() == ["L1", "L2"]  # the scan without landrace joins none
    l1 = table.loc["L1"]
    assert (l1["n_scans"], l1["n_grains"], l1["n_flagged"], l1["n_unfilled"], l1["n_fill_unknown"]) == (2, 3, 1, 1, 1)
    assert l1["grain_l_mm"] == pytest.approx(7.2) and l1["grain_w_mm"] == pytest.approx(2.2)


def test_a_landrace_with_fewer_grains_than_the_minimum_gets_na_with_its_count():
    l2 = landrace_means(_grains(), RULES, "grains.tsv").set_index("landrace").loc["L2"]
    assert l2["n_grains"] == 2 and np.isnan(l2["grain_l_mm"]) and np.isnan(l2["grain_w_mm"])


def test_fill_any_counts_every_unflagged_grain():
    rules = LandraceMeanRules(RULES.traits, min_grains=3, fill="any")
    l1 = landrace_means(_grains(), rules, "grains.tsv").set_index("landrace").loc["L1"]
    assert l1["n_grains"] == 5 and l1["grain_l_mm"] == pytest.approx((7.0 + 7.2 + 7.4 + 6.0 + 5.0) / 5)


def test_a_grain_landrace_missing_from_the_genotypes_is_named_with_its_table():
    means = landrace_means(_grains(), RULES, "grains.tsv")
    rules = CleaningRules.from_config(default_config()["gwas"]["phenotypes"])
    with pytest.raises(InputError, match=r"grain_landrace_traits.tsv.*1 landrace.*not in the genotype .fam: L2"):
        assemble(RULES.gwas_traits, ["L1", "L9"], rules, grains=means,
                 grains_source="results/tables/grain_landrace_traits.tsv")


def test_grain_traits_join_the_tiller_traits_per_landrace():
    means = landrace_means(_grains(), RULES, "grains.tsv")
    captures = pd.DataFrame({"landrace": ["L1", "L1", "L2"], "sample": ["a", "b", "c"],
                             "panicle_length_cm": [20.0, 22.0, 18.0]})
    rules = CleaningRules.from_config({**default_config()["gwas"]["phenotypes"], "outliers": {"method": "none", "threshold": 3}})
    traits = ["panicle_length_cm", *RULES.gwas_traits]
    table = assemble(traits, ["L2", "L1"], rules, measured=captures, grains=means).values.set_index("landrace")
    assert table.index.tolist() == ["L2", "L1"]  # .fam order
    assert table.loc["L1", "panicle_length_cm"] == 21.0 and table.loc["L1", "grain_l_mm"] == pytest.approx(7.2)
    assert table.loc["L2", "panicle_length_cm"] == 18.0 and np.isnan(table.loc["L2", "grain_l_mm"])
