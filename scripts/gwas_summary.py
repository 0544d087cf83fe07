"""Rule gwas_summary: one row per trait (n, SNPs, pve, se, lambda_GC, hits, loci, genes, boundary)."""

import pandas as pd

from cereal3d.gwas.summary import summary_row
from cereal3d.io import read_json, script_logger, write_tsv

log = script_logger(snakemake.log[0], "gwas_summary")  # noqa: F821 (snakemake injects it)
inputs = snakemake.input  # noqa: F821
rows = [
    summary_row(read_json(fit), pd.read_csv(leads, sep="\t"), pd.read_csv(candidates, sep="\t"))
    for fit, leads, candidates in zip(inputs.fits, inputs.leads, inputs.candidates)
]
table = pd.DataFrame(rows)
write_tsv(snakemake.output.summary, table)  # noqa: F821
for row in table.itertuples():
    log.info("%s: lambda_GC = %.3f, %d significant SNPs, %d loci", row.trait, row.lambda_gc,
             row.significant_snps, row.loci)
