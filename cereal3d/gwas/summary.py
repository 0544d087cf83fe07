"""The GWAS summary table: one row per trait."""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

SUMMARY_COLUMNS = ["trait", "n", "snps", "pve", "se_pve", "lambda_gc", "significant_snps",
                   "suggestive_snps", "loci", "candidate_genes", "known_genes", "reml_boundary"]


def summary_row(fit: dict[str, Any], leads: pd.DataFrame, candidates: pd.DataFrame) -> dict[str, Any]:
    """A trait's row; se(pve) is left empty at the REML boundary, where it means nothing."""
    known = candidates.loc[candidates["known"].astype(bool), "known_symbol"] if len(candidates) else []
    return {
        "trait": fit["trait"], "n": fit["n_individuals"], "snps": fit["n_snps"], "pve": fit["pve"],
        "se_pve": np.nan if fit["reml_boundary"] else fit["se_pve"], "lambda_gc": fit["lambda_gc"],
        "significant_snps": fit["n_significant_snps"], "suggestive_snps": fit["n_suggestive_snps"],
        "loci": len(leads), "candidate_genes": len(candidates),
        "known_genes": ";".join(dict.fromkeys(known)), "reml_boundary": fit["reml_boundary"],
    }
