"""Rule gwas_phenotypes: the cleaned per-landrace phenotype table, and every value it dropped."""

from cereal3d.gwas.phenotypes import CleaningRules, assemble, read_numeric_table
from cereal3d.gwas.plink import read_fam
from cereal3d.io import script_logger, write_tsv

log = script_logger(snakemake.log[0], "gwas_phenotypes")  # noqa: F821 (snakemake injects it)
inputs, traits = snakemake.input, list(snakemake.params.traits)  # noqa: F821
rules = CleaningRules.from_config(snakemake.params.cfg)  # noqa: F821
fam_ids = read_fam(inputs.fam)["iid"].tolist()

sources = {}
for name in ("measured", "external"):
    if name in inputs.keys():
        path = inputs[name]
        sources[name] = read_numeric_table(path, traits, rules.missing_values, rules.physical_ranges)
        sources[f"{name}_source"] = path
        log.info("%s phenotypes: %s (%d rows)", name, path, len(sources[name]))
table = assemble(traits, fam_ids, rules, **sources)

for row in table.dropped.itertuples():
    log.info("dropped %s %s %s = %s: %s", row.landrace, row.sample, row.trait, row.value, row.reason)
for trait in traits:
    log.info("%s: %d landraces with a value (%d from the captures), %d values dropped", trait,
             table.values[trait].notna().sum(), table.n_from_measured[trait],
             (table.dropped["trait"] == trait).sum())
write_tsv(snakemake.output.table, table.values)  # noqa: F821
write_tsv(snakemake.output.dropped, table.dropped)  # noqa: F821
