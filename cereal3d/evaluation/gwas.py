"""The GWAS against the demo's planted QTLs (population/truth/qtl.tsv): each QTL found or not.

A planted QTL is found when its trait was analysed and one of the trait's loci (leads.tsv: the
lead SNPs at `gwas.clump.threshold`) lies within the clump window of the planted position; the
table also gives the lowest p-value within that window, so a QTL just below the threshold shows
as such. Loci of a trait that lie near none of its QTLs are counted as loci elsewhere (false
positives, or QTLs in LD with a planted one further away than the window).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import pandas as pd

QTL_COLUMNS = ["trait", "qtl_id", "chrom", "pos", "variance_fraction", "status", "found",
               "lead_snp", "lead_pos", "distance_bp", "lead_p", "min_p_in_window"]
TRAIT_COLUMNS = ["trait", "status", "lambda_gc", "planted", "found", "loci", "loci_elsewhere"]


def qtl_recovery(qtl: pd.DataFrame, summary: pd.DataFrame, leads: Mapping[str, pd.DataFrame],
                 assoc: Mapping[str, pd.DataFrame], window_bp: int) -> tuple[pd.DataFrame, pd.DataFrame]:
    """(one row per planted QTL of a trait in `summary`, one row per trait of `summary`).

    `leads` and `assoc`: each analysed trait's leads.tsv and GEMMA association table.
    """
    status = summary.set_index("trait")["status"]
    rows = []
    for q in qtl[qtl["trait"].isin(status.index)].itertuples():
        row = {c: getattr(q, c) for c in QTL_COLUMNS[:5]} | {"status": status[q.trait], "found": False}
        if q.trait in leads:
            near = _near(leads[q.trait], "chrom", "pos", q.chrom, q.pos, window_bp)
            if len(near):
                best = near.loc[near["p"].idxmin()]
                row.update(found=True, lead_snp=best["snp"], lead_pos=int(best["pos"]),
                           distance_bp=int(best["pos"] - q.pos), lead_p=float(best["p"]))
            window = _near(assoc[q.trait], "chr", "ps", q.chrom, q.pos, window_bp)
            row["min_p_in_window"] = float(window["p_wald"].min()) if len(window) else np.nan
        rows.append(row)
    table = pd.DataFrame(rows).reindex(columns=QTL_COLUMNS)
    traits = []
    for trait, state in status.items():
        planted = qtl[qtl["trait"] == trait]
        loci = leads.get(trait, pd.DataFrame(columns=["chrom", "pos"]))
        elsewhere = sum(not len(_near(planted, "chrom", "pos", l.chrom, l.pos, window_bp))
                        for l in loci.itertuples())
        traits.append({"trait": trait, "status": state,
                       "lambda_gc": summary.set_index("trait").at[trait, "lambda_gc"],
                       "planted": len(planted), "found": int(table.loc[table["trait"] == trait, "found"].sum()),
                       "loci": len(loci), "loci_elsewhere": int(elsewhere)})
    return table, pd.DataFrame(traits, columns=TRAIT_COLUMNS)


def _near(table: pd.DataFrame, chrom: str, pos: str, at_chrom: int, at_pos: int, window_bp: int) -> pd.DataFrame:
    """The rows of `table` on chromosome `at_chrom` within `window_bp` of `at_pos`."""
    same = pd.to_numeric(table[chrom], errors="coerce") == int(at_chrom)
    return table[same & ((pd.to_numeric(table[pos], errors="coerce") - at_pos).abs() <= window_bp)]
