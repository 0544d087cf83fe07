"""Rule gwas_phenotypes: the cleaned per-landrace phenotype table, every value it dropped, which traits
go to GEMMA (and why not), and their GEMMA -p files."""

from pathlib import Path

from cereal3d.gwas.gemma import write_phenotype
from cereal3d.gwas.phenotypes import CleaningRules, aligned, assemble, read_numeric_table
from cereal3d.gwas.plink import read_fam
from cereal3d.gwas.screen import SKIPPED, screen_table, screen_trait
from cereal3d.io import atomic_path, script_logger, write_tsv

log = script_logger(snakemake.log[0], "gwas_phenotypes")  # noqa: F821 (snakemake injects it)
inputs, traits = snakemake.input, list(snakemake.params.traits)  # noqa: F821
rules = CleaningRules.from_config(snakemake.params.cfg)  # noqa: F821
fam_ids = read_fam(inputs.fam)["iid"].tolist()
log.info("outliers: %s (gwas.phenotypes.outliers; GEMMA itself drops none)", rules.outlier_rule())

sources = {}
for name in ("measured", "grains", "external"):
    if name in inputs.keys():
        path = inputs[name]
        sources[name] = read_numeric_table(path, traits, rules.missing_values, rules.physical_ranges)
        sources[f"{name}_source"] = path
        log.info("%s phenotypes: %s (%d rows)", name, path, len(sources[name]))
table = assemble(traits, fam_ids, rules, **sources)

for row in table.dropped.itertuples():
    log.info("dropped %s %s %s = %s: %s", row.landrace, row.sample, row.trait, row.value, row.reason)
for trait in traits:
    log.info("%s: %d landraces with a value (%d measured here), %d values dropped", trait,
             table.values[trait].notna().sum(), table.n_from_measured[trait],
             (table.dropped["trait"] == trait).sum())
write_tsv(snakemake.output.table, table.values)  # noqa: F821
write_tsv(snakemake.output.dropped, table.dropped)  # noqa: F821

gemma_inputs = Path(snakemake.output.gemma)  # noqa: F821
gemma_inputs.mkdir(parents=True, exist_ok=True)
screens = []
for trait in traits:
    values = aligned(table.values, trait, fam_ids)
    screens.append(screen_trait(trait, values, snakemake.params.min_individuals))  # noqa: F821
    if screens[-1].status == SKIPPED:
        log.warning("%s: SKIPPED, not sent to GEMMA: %s", trait, screens[-1].reason)
        continue
    with atomic_path(gemma_inputs / f"{trait}.txt") as tmp:
        write_phenotype(tmp, values)
write_tsv(snakemake.output.screen, screen_table(screens))  # noqa: F821
