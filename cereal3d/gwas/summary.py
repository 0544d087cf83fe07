"""The GWAS summary table: one row per trait, analysed or skipped (with the reason)."""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

SUMMARY_COLUMNS = ["trait", "status", "reason", "n", "snps", "snps_without_position", "pve",
                   "se_pve", "lambda_gc", "significant_snps", "suggestive_snps", "loci",
                   "candidate_genes", "known_genes", "reml_boundary"]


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
