"""Rule grain_landrace_table: grain traits averaged per landrace, with how many grains counted."""

from cereal3d.grains.landraces import LandraceMeanRules, landrace_means
from cereal3d.grains.table import read_grain_table
from cereal3d.io import script_logger, write_tsv

log = script_logger(snakemake.log[0], "grain_landrace_table")  # noqa: F821 (snakemake injects it)
rules = LandraceMeanRules.from_config(snakemake.params.cfg)  # noqa: F821
source = snakemake.input.table  # noqa: F821
table = landrace_means(read_grain_table(source), rules, source)
write_tsv(snakemake.output.tsv, table)  # noqa: F821
few = table[table["n_grains"] < rules.min_grains]
log.info("%d landraces, grains counted per landrace: median %g (fill: %s); %d with fewer than %d "
         "grains get NA: %s", len(table), table["n_grains"].median(), rules.fill, len(few),
         rules.min_grains, ", ".join(f"{r.landrace} ({r.n_grains})" for r in few.itertuples()) or "none")
