"""Rule validate_gwas: each planted QTL of the demo found by the GWAS or not, per trait the loci elsewhere."""

from pathlib import Path

import pandas as pd

from cereal3d.evaluation.gwas import qtl_recovery
from cereal3d.io import script_logger, write_tsv

log = script_logger(snakemake.log[0], "validate_gwas")  # noqa: F821 (snakemake injects it)
inputs = snakemake.input  # noqa: F821


def by_trait(paths: list[str]) -> dict[str, pd.DataFrame]:
    """results/gwas/{trait}/<file> tables by trait."""
    return {Path(path).parent.name: pd.read_csv(path, sep="\t") for path in paths}


qtl, traits = qtl_recovery(pd.read_csv(inputs.qtl, sep="\t"), pd.read_csv(inputs.summary, sep="\t"),
                           by_trait(inputs.leads), by_trait(inputs.assoc), snakemake.params.window_bp)  # noqa: F821
write_tsv(snakemake.output.qtl, qtl)  # noqa: F821
write_tsv(snakemake.output.traits, traits)  # noqa: F821
for row in qtl.itertuples():
    log.info("%s %s (chr %s:%d, %.0f %% of the variance): %s", row.trait, row.qtl_id, row.chrom, row.pos,
             100 * row.variance_fraction, f"found, lead {row.lead_snp} {row.distance_bp:+d} bp, p = {row.lead_p:.2e}"
             if row.found else f"not found (lowest p within the window {row.min_p_in_window:.2e})")
log.info("%d of %d planted QTLs found; %d loci elsewhere", int(qtl["found"].sum()), len(qtl),
         int(traits["loci_elsewhere"].sum()))
