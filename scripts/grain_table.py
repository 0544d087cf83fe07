"""Rule grain_table: every scan's grains in one table, with the sheet's labels joined on."""

from cereal3d.grains.table import grain_table
from cereal3d.io import script_logger, write_tsv

log = script_logger(snakemake.log[0], "grain_table")  # noqa: F821 (snakemake injects it)
table = grain_table(list(snakemake.input.traits), snakemake.params.sheet)  # noqa: F821
write_tsv(snakemake.output.tsv, table)  # noqa: F821
log.info("%d grains of %d scans written to %s", len(table), table["scan"].nunique(), snakemake.output.tsv)  # noqa: F821
