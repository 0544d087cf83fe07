"""The GWAS summary table: one row per trait, analysed or skipped (with the reason)."""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from cereal3d.gwas.gemma import LmmFit
from cereal3d.gwas.plink import has_position
from cereal3d.gwas.stats import bonferroni_threshold, lambda_gc

SUMMARY_COLUMNS = ["trait", "status", "reason", "n", "snps", "snps_without_position", "pve",
                   "se_pve", "lambda_gc", "significant_snps", "suggestive_snps", "loci",
                   "candidate_genes", "known_genes", "reml_boundary"]


def fit_record(trait: str, fit: LmmFit, assoc: pd.DataFrame, significance: dict[str, float],
               n_pcs: int) -> dict[str, Any]:
    """A trait's lmm.json: GEMMA's null-model fit, lambda_GC, the Bonferroni threshold over the SNPs
    tested, and how many SNPs pass it and the suggestive line, and how many have no position."""
    p_column = f"p_{fit.test}"
    p = assoc[p_column].to_numpy()
    bonferroni_p = bonferroni_threshold(significance["bonferroni_alpha"], fit.n_snps)
    return {
        "trait": trait, "test": fit.test, "n_individuals": fit.n_individuals, "n_snps": fit.n_snps,
        "pve": fit.pve, "se_pve": fit.se_pve, "reml_boundary": fit.reml_boundary,
        "p_column": p_column, "lambda_gc": lambda_gc(p), "bonferroni_p": bonferroni_p,
        "n_significant_snps": int((p < bonferroni_p).sum()),
        "n_suggestive_snps": int((-np.log10(p) >= significance["suggestive_log10p"]).sum()),
        "n_pcs": n_pcs,
        "n_snps_without_position": int((~has_position(assoc["chr"], assoc["ps"])).sum()),
    }


def summary_row(fit: dict[str, Any], leads: pd.DataFrame, candidates: pd.DataFrame) -> dict[str, Any]:
    """An analysed trait's row; se(pve) is left empty at the REML boundary, where it means nothing."""
    known = candidates.loc[candidates["known"].astype(bool), "known_symbol"] if len(candidates) else []
    return {
        "trait": fit["trait"], "status": "analysed", "reason": "", "n": fit["n_individuals"],
        "snps": fit["n_snps"], "snps_without_position": fit["n_snps_without_position"],
        "pve": fit["pve"], "se_pve": np.nan if fit["reml_boundary"] else fit["se_pve"],
        "lambda_gc": fit["lambda_gc"], "significant_snps": fit["n_significant_snps"],
        "suggestive_snps": fit["n_suggestive_snps"], "loci": len(leads),
        "candidate_genes": len(candidates), "known_genes": ";".join(dict.fromkeys(known)),
        "reml_boundary": fit["reml_boundary"],
    }


def summary_table(screen: pd.DataFrame, analysed: dict[str, dict[str, Any]]) -> pd.DataFrame:
    """All traits in the screen's order: analysed ones from their rows, skipped ones with their
    reason and their number of values, and nothing else (no statistics were computed)."""
    rows = [analysed[s.trait] if s.status == "analysed"
            else {"trait": s.trait, "status": s.status, "reason": s.reason, "n": s.n}
            for s in screen.itertuples()]
    return pd.DataFrame(rows, columns=SUMMARY_COLUMNS)
