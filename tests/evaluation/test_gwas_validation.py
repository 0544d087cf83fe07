"""The GWAS against planted QTLs: a QTL is found only by a locus within the window on its chromosome."""

from __future__ import annotations

import pandas as pd

from cereal3d.evaluation.gwas import qtl_recovery

WINDOW_BP = 200_000


def _inputs():
    qtl = pd.DataFrame({"trait": ["grain_l_mm", "grain_w_mm", "grain_w_mm"], "qtl_id": ["ql", "qw1", "qw2"],
                        "chrom": [3, 7, 9], "pos": [1_000_000, 5_000_000, 2_000_000],
                        "variance_fraction": [0.5, 0.3, 0.1]})
    summary = pd.DataFrame({"trait": ["grain_l_mm", "grain_w_mm", "grain_h_mm"],
                            "status": ["analysed", "analysed", "skipped"], "lambda_gc": [1.01, 0.98, None]})
    leads = {"grain_l_mm": pd.DataFrame({"chrom": [3, 5], "snp": ["a", "b"], "pos": [1_150_000, 400], "p": [1e-9, 1e-7]}),
             "grain_w_mm": pd.DataFrame({"chrom": [9], "snp": ["c"], "pos": [5_000_000], "p": [1e-8]})}
    assoc = {"grain_l_mm": pd.DataFrame({"chr": [3, 3], "ps": [1_150_000, 1_000_000], "p_wald": [1e-9, 1e-6]}),
             "grain_w_mm": pd.DataFrame({"chr": [7, 9], "ps": [5_100_000, 5_000_000], "p_wald": [1e-4, 1e-8]})}
    return qtl, summary, leads, assoc


def test_a_qtl_is_found_by_a_lead_within_the_window_on_its_own_chromosome():
    qtl, traits = qtl_recovery(*_inputs(), WINDOW_BP)
    found = qtl.set_index("qtl_id")
    assert bool(found.loc["ql", "found"]) and found.loc["ql", "distance_bp"] == 150_000
    assert found.loc["ql", "lead_p"] == 1e-9
    # qw1: no lead near it (the one at 5 Mb lies on chromosome 9), the window's lowest p reported
    assert not found.loc["qw1", "found"] and found.loc["qw1", "min_p_in_window"] == 1e-4
    assert not found.loc["qw2", "found"]
    per_trait = traits.set_index("trait")
    assert per_trait.loc["grain_l_mm", ["planted", "found", "loci", "loci_elsewhere"]].tolist() == [1, 1, 2, 1]
    assert per_trait.loc["grain_w_mm", ["planted", "found", "loci", "loci_elsewhere"]].tolist() == [2, 0, 1, 1]
    assert per_trait.loc["grain_h_mm", "status"] == "skipped" and per_trait.loc["grain_h_mm", "loci"] == 0
