"""The rice reference genome's shape (IRGSP-1.0) and a synthetic gene annotation along it.

Only chromosome lengths come from the real assembly (Os-Nipponbare-Reference-IRGSP-1.0); the genes
are synthetic, named `Sim<chrom>g<number>` so that nobody mistakes them for RAP-DB loci.
"""

from __future__ import annotations

import os

import numpy as np
import pandas as pd

from cereal3d.io import atomic_path

#: IRGSP-1.0 pseudomolecule lengths in bp, chromosomes 1..12.
IRGSP1_CHROMOSOME_LENGTHS_BP: dict[int, int] = {
    1: 43_270_923,
    2: 35_937_250,
    3: 36_413_819,
    4: 35_502_694,
    5: 29_958_434,
    6: 31_248_787,
    7: 29_697_621,
    8: 28_443_022,
    9: 23_012_720,
    10: 23_207_287,
    11: 29_021_106,
    12: 27_531_856,
}
GENE_COLUMNS = ["gene_id", "chrom", "start", "end", "strand", "name"]


def gff3_seqid(chrom: int) -> str:
    """IRGSP-1.0 sequence names as its GFF3 files spell them (chr01 .. chr12)."""
    return f"chr{chrom:02d}"


def synthetic_genes(
    rng: np.random.Generator,
    intergenic_gap_kb: float,
    gene_length_kb: tuple[float, float],
    anchors: pd.DataFrame,
) -> pd.DataFrame:
    """Non-overlapping genes along every chromosome, one placed on each anchor (chrom, pos, name).

    Genes follow each other at exponential intergenic gaps (mean `intergenic_gap_kb`) with lengths uniform in
    `gene_length_kb`; any random gene that overlaps an anchored gene is removed, so every anchor
    position lies inside exactly one gene.
    """
    low_bp, high_bp = (1000 * v for v in gene_length_kb)
    rows = []
    for chrom, length_bp in IRGSP1_CHROMOSOME_LENGTHS_BP.items():
        n_max = int(length_bp / (1000 * intergenic_gap_kb) * 1.5) + 10
        gaps = rng.exponential(1000 * intergenic_gap_kb, n_max).astype(np.int64) + 1
        lengths = rng.uniform(low_bp, high_bp, n_max).astype(np.int64)
        ends = np.cumsum(gaps + lengths)  # each gene starts a gap after the previous one ends
        keep = ends < length_bp
        genes = pd.DataFrame({"chrom": chrom, "start": ends[keep] - lengths[keep] + 1,
                              "end": ends[keep], "strand": rng.choice(["+", "-"], keep.sum()),
                              "name": ""})
        anchored = _anchored_genes(rng, anchors[anchors["chrom"] == chrom], low_bp)
        for a in anchored.itertuples():
            genes = genes[(genes["end"] < a.start) | (genes["start"] > a.end)]
        rows.append(pd.concat([genes, anchored]).sort_values("start"))
    table = pd.concat(rows, ignore_index=True)
    table["gene_id"] = [
        gene_id(chrom, number)
        for chrom, number in zip(table["chrom"], table.groupby("chrom").cumcount().add(1) * 100)
    ]
    table["name"] = table["name"].where(table["name"] != "", table["gene_id"])
    return table[GENE_COLUMNS]


def gene_id(chrom: int, number: int) -> str:
    return f"Sim{chrom:02d}g{number:07d}"


def _anchored_genes(rng: np.random.Generator, anchors: pd.DataFrame, low_bp: float) -> pd.DataFrame:
    """A gene around each anchor (chrom, pos, name), reaching 200 bp to `low_bp` either side."""
    return pd.DataFrame({
        "chrom": anchors["chrom"].to_numpy(),
        "start": (anchors["pos"] - rng.integers(200, int(low_bp), len(anchors))).clip(lower=1).to_numpy(),
        "end": (anchors["pos"] + rng.integers(200, int(low_bp), len(anchors))).to_numpy(),
        "strand": rng.choice(["+", "-"], len(anchors)),
        "name": anchors["name"].to_numpy(),
    })


def add_anchored_genes(
    rng: np.random.Generator, genes: pd.DataFrame, gene_length_kb: tuple[float, float],
    anchors: pd.DataFrame,
) -> pd.DataFrame:
    """`genes` with a gene placed on each anchor (chrom, pos, name), as `synthetic_genes` places
    them; the random genes it overlaps are removed and every other gene keeps its ID (the new one
    is numbered between its neighbours, as annotations number genes added later)."""
    table = genes.copy()
    for a in _anchored_genes(rng, anchors, 1000 * gene_length_kb[0]).itertuples(index=False):
        overlap = (table["chrom"] == a.chrom) & (table["end"] >= a.start) & (table["start"] <= a.end)
        if (table.loc[overlap, "name"] != table.loc[overlap, "gene_id"]).any():
            raise ValueError(f"anchor {a.name} overlaps another anchored gene")
        table = table[~overlap]
        before = table[(table["chrom"] == a.chrom) & (table["start"] < a.start)]
        number = int(before["gene_id"].iloc[-1][-7:]) + 50 if len(before) else 50
        new = pd.DataFrame([{**a._asdict(), "gene_id": gene_id(a.chrom, number)}])
        table = pd.concat([table, new[GENE_COLUMNS]]).sort_values(["chrom", "start"], ignore_index=True)
    return table[GENE_COLUMNS]


def write_gff3(path: str | os.PathLike, genes: pd.DataFrame) -> None:
    """Write gene features as GFF3 (1-based, inclusive coordinates), atomically."""
    lines = ["##gff-version 3"]
    lines += [
        f"##sequence-region {gff3_seqid(c)} 1 {n}" for c, n in IRGSP1_CHROMOSOME_LENGTHS_BP.items()
    ]
    lines += [
        f"{gff3_seqid(g.chrom)}\tcereal3d.simulate\tgene\t{g.start}\t{g.end}\t.\t{g.strand}\t.\t"
        f"ID={g.gene_id};Name={g.name}"
        for g in genes.itertuples()
    ]
    with atomic_path(path) as tmp:
        tmp.write_text("\n".join(lines) + "\n")
