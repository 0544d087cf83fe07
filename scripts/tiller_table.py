"""Rule tiller_table: one row per sample with every tiller trait (units in the names) and its flags."""

from cereal3d.io import script_logger, write_tsv
from cereal3d.tiller.export import traits_table

log = script_logger(snakemake.log[0], "tiller_table")  # noqa: F821 (snakemake injects it)
table = traits_table(list(snakemake.input.traits))  # noqa: F821
write_tsv(snakemake.output.tsv, table)  # noqa: F821
log.info("%d samples written to %s", len(table), snakemake.output.tsv)  # noqa: F821
