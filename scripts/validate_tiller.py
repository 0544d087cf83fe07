"""Rule validate_tiller: measured tiller traits against manual lengths and, for the demo, the truth."""

from cereal3d.io import script_logger, write_tsv
from cereal3d.evaluation.tiller import agreement_table, collect_pairs, scatter

log = script_logger(snakemake.log[0], "validate_tiller")  # noqa: F821 (snakemake injects it)
pairs = collect_pairs(snakemake.input.table, snakemake.params.manual,  # noqa: F821
                      snakemake.params.truth_files)  # noqa: F821
metrics = agreement_table(pairs)
write_tsv(snakemake.output.pairs, pairs)  # noqa: F821
write_tsv(snakemake.output.metrics, metrics)  # noqa: F821
scatter(pairs, metrics, snakemake.output.scatter)  # noqa: F821
for row in metrics.itertuples():
    log.info("%s vs %s (%s): n=%d rRMSE=%.2f%% MAPE=%.2f%% MAE=%.3f %s R2=%.3f", row.trait, row.reference,
             row.subset, row.n, row.rrmse_pct, row.mape_pct, row.mae, row.unit, row.r2)
