"""Rule validate_grains: the grain table against the demo truth or the sheet's manual files."""

import pandas as pd

from cereal3d.evaluation.grains import metrics, paired, scatter_figure, sphere_errors
from cereal3d.io import script_logger, write_json, write_tsv

log = script_logger(snakemake.log[0], "validate_grains")  # noqa: F821 (snakemake injects it)
table = pd.read_csv(snakemake.input.table, sep="\t", keep_default_na=False, na_values=[""])  # noqa: F821
table["scan"] = table["scan"].astype(str)
references = {scan: pd.read_csv(path, sep="\t") for scan, refs in snakemake.params.references.items()  # noqa: F821
              for path in refs.values()}
pairs = paired(table, references)
result = metrics(pairs)
write_tsv(snakemake.output.pairs, pairs)  # noqa: F821
write_tsv(snakemake.output.metrics, result)  # noqa: F821
write_json(snakemake.output.sphere, sphere_errors(table, snakemake.params.sphere_radius_mm))  # noqa: F821
scatter_figure(snakemake.output.scatter, pairs)  # noqa: F821
for row in result[result["species"] == "all"].itertuples(index=False):
    log.info("%s: MAPE %.2f %%, RMSE %.4g, R2 %.3f (n = %d)", row.trait, row.mape_pct, row.rmse, row.r2, row.n)
