"""Rule gwas_summary: one row per trait (status, n, SNPs, pve, se, lambda_GC, hits, loci, genes), the
skipped traits with the reason they did not reach GEMMA."""

import pandas as pd

from cereal3d.gwas.screen import read_screen
from cereal3d.gwas.summary import summary_row, summary_table
from cereal3d.io import read_json, script_logger, write_tsv

log = script_logger(snakemake.log[0], "gwas_summary")  # noqa: F821 (snakemake injects it)
inputs = snakemake.input  # noqa: F821
analysed = {}
for fit, leads, candidates in zip(inputs.fits, inputs.leads, inputs.candidates):
    row = summary_row(read_json(fit), pd.read_csv(leads, sep="\t"), pd.read_csv(candidates, sep="\t"))
    analysed[row["trait"]] = row
table = summary_table(read_screen(inputs.screen), analysed)
write_tsv(snakemake.output.summary, table)  # noqa: F821
for row in table.itertuples():
    if row.status == "analysed":
        log.info("%s: lambda_GC = %.3f, %d significant SNPs, %d loci", row.trait, row.lambda_gc,
                 row.significant_snps, row.loci)
    else:
        log.warning("%s: SKIPPED (%s)", row.trait, row.reason)
