"""Lead SNPs and candidate genes: clump significant SNPs into loci, list the genes around each lead.

A locus is a window of +-`window_kb` around its lead (the lowest p-value left); every significant
SNP within the window joins the locus; the next lead is the lowest p-value not yet in a locus.
Candidate genes are the GFF3 genes overlapping the lead's window, those in an optional known-genes
table marked.
"""

from __future__ import annotations

import os
import re

import numpy as np
import pandas as pd

from cereal3d.errors import InputError
from cereal3d.gwas.plink import has_position

LEAD_COLUMNS = ["locus", "chrom", "snp", "pos", "p", "beta", "se", "af", "n_significant_snps",
                "window_start", "window_end", "n_candidate_genes", "known_genes"]
CANDIDATE_COLUMNS = ["locus", "lead_snp", "gene_id", "name", "chrom", "start", "end",
                     "distance_to_lead_bp", "known", "known_symbol"]


def normalise_chrom(name: object) -> str:
    """'chr01', 'Chr1', '1' -> '1': PLINK numbers chromosomes, GFF3 files name them."""
    text = str(name).strip()
    return re.sub(r"^(chr|chromosome)?0*", "", text, flags=re.IGNORECASE) or text


def normalise_chroms(names: pd.Series) -> pd.Series:
    """`normalise_chrom` over a column, once per distinct name."""
    text = names.astype(str)
    return text.map({name: normalise_chrom(name) for name in text.unique()})


def clump(assoc: pd.DataFrame, p_column: str, p_threshold: float, window_kb: float) -> pd.DataFrame:
    """Loci from an association table (columns chr, rs, ps, beta, se, af and `p_column`).

    SNPs without a position (`has_position`) have no window and join no locus; the caller
    reports them (`unplaced_hits`).
    """
    window_bp = int(round(1000 * window_kb))
    placed = assoc[has_position(assoc["chr"], assoc["ps"])]
    hits = placed[placed[p_column] < p_threshold].sort_values([p_column, "chr", "ps"])
    chrom = normalise_chroms(hits["chr"]).to_numpy()
    pos = hits["ps"].to_numpy()
    free = np.ones(len(hits), dtype=bool)
    leads = []
    for i in range(len(hits)):
        if not free[i]:
            continue
        members = free & (chrom == chrom[i]) & (np.abs(pos - pos[i]) <= window_bp)
        free &= ~members
        row = hits.iloc[i]
        leads.append({
            "locus": len(leads) + 1, "chrom": chrom[i], "snp": row["rs"], "pos": int(pos[i]),
            "p": row[p_column], "beta": row["beta"], "se": row["se"], "af": row["af"],
            "n_significant_snps": int(members.sum()),
            "window_start": max(1, int(pos[i]) - window_bp), "window_end": int(pos[i]) + window_bp,
        })
    return pd.DataFrame(leads, columns=LEAD_COLUMNS[:-2])


def unplaced_hits(assoc: pd.DataFrame, p_column: str, p_threshold: float) -> pd.DataFrame:
    """The SNPs beyond `p_threshold` that have no position, so no locus: best first."""
    unplaced = assoc[~has_position(assoc["chr"], assoc["ps"])]
    return unplaced[unplaced[p_column] < p_threshold].sort_values(p_column)


def candidate_genes(leads: pd.DataFrame, genes: pd.DataFrame, known: pd.DataFrame | None) -> pd.DataFrame:
    """Genes overlapping each lead's window; `known` (gene_id, symbol) marks literature genes."""
    symbols = {} if known is None else dict(zip(known["gene_id"], known["symbol"]))
    rows = []
    for lead in leads.itertuples():
        near = genes[(genes["chrom"] == lead.chrom) & (genes["end"] >= lead.window_start)
                     & (genes["start"] <= lead.window_end)]
        for gene in near.itertuples():
            inside = gene.start <= lead.pos <= gene.end
            distance = 0 if inside else int(min(abs(gene.start - lead.pos), abs(gene.end - lead.pos)))
            rows.append({
                "locus": lead.locus, "lead_snp": lead.snp, "gene_id": gene.gene_id, "name": gene.name,
                "chrom": gene.chrom, "start": gene.start, "end": gene.end,
                "distance_to_lead_bp": distance, "known": gene.gene_id in symbols,
                "known_symbol": symbols.get(gene.gene_id, ""),
            })
    table = pd.DataFrame(rows, columns=CANDIDATE_COLUMNS)
    return table.sort_values(["locus", "distance_to_lead_bp", "start"], ignore_index=True)


def annotate_leads(leads: pd.DataFrame, candidates: pd.DataFrame) -> pd.DataFrame:
    """Add the number of candidate genes and the known genes (';'-joined) to each lead."""
    per_locus = candidates.groupby("locus")
    counts = per_locus.size()
    known = candidates.loc[candidates["known"].astype(bool)].groupby("locus")["known_symbol"].agg(";".join)
    return leads.assign(
        n_candidate_genes=leads["locus"].map(counts).fillna(0).astype(int),
        known_genes=leads["locus"].map(known).fillna(""),
    )[LEAD_COLUMNS]


def lead_label(locus: int, candidates: pd.DataFrame) -> str:
    """The name a Manhattan plot shows for a lead: its known genes, else the nearest gene."""
    here = candidates[candidates["locus"] == locus]
    known = here.loc[here["known"].astype(bool), "known_symbol"].tolist()
    if known:
        return ", ".join(known)
    return str(here.iloc[0]["name"]) if len(here) else ""


def read_gff3_genes(path: str | os.PathLike) -> pd.DataFrame:
    """The `gene` features of a GFF3 file: gene_id, name, chrom (normalised), start, end."""
    table = pd.read_csv(path, sep="\t", comment="#", header=None, dtype=str,
                        names=["seqid", "source", "type", "start", "end", "score", "strand",
                               "phase", "attributes"])
    table = table[table["type"] == "gene"]
    if table.empty:
        raise InputError(str(path), "holds no 'gene' features",
                         "give a GFF3 gene annotation (gwas.annotation)")
    attributes = table["attributes"].fillna("")
    ids = attributes.str.extract(r"(?:^|;)ID=([^;]+)")[0]
    names = attributes.str.extract(r"(?:^|;)Name=([^;]+)")[0]
    return pd.DataFrame({
        "gene_id": ids.str.replace(r"^gene:", "", regex=True).to_numpy(),
        "name": names.fillna(ids).to_numpy(),
        "chrom": normalise_chroms(table["seqid"]).to_numpy(),
        "start": table["start"].astype(int).to_numpy(),
        "end": table["end"].astype(int).to_numpy(),
    })


def read_known_genes(path: str | os.PathLike) -> pd.DataFrame:
    """A known-genes table: at least gene_id and symbol columns (TSV)."""
    table = pd.read_csv(path, sep="\t", dtype=str).fillna("")
    missing = [c for c in ("gene_id", "symbol") if c not in table.columns]
    if missing:
        raise InputError(str(path), f"lacks column(s) {', '.join(missing)}",
                         "give a TSV with gene_id and symbol columns (gwas.known_genes)")
    return table
