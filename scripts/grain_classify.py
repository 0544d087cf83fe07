"""Rule grain_classify: one task's cross-validated figures, importances, figures and models."""

from pathlib import Path

from cereal3d.classify.figures import confusion_figure, roc_figure
from cereal3d.plotting import save_figure
from cereal3d.classify.persist import save_model
from cereal3d.classify.run import ClassifySettings, classify_task
from cereal3d.classify.tasks import configured_traits
from cereal3d.grains.table import read_grain_table
from cereal3d.io import atomic_directory, script_logger, write_tsv

log = script_logger(snakemake.log[0], "grain_classify")  # noqa: F821 (snakemake injects it)
cfg, task = snakemake.params.cfg, snakemake.wildcards.task  # noqa: F821
source = snakemake.input.table  # noqa: F821
settings = ClassifySettings.from_config(cfg, configured_traits(cfg),
                                       snakemake.threads)  # noqa: F821
result = classify_task(read_grain_table(source, snakemake.params.skip_scans), task, settings, source)
log.info("task %s: %d grains on %d scans, classes %s; left out: %d flagged, %d missing a trait",
         task, len(result.data.y), len(set(result.data.groups)), ", ".join(result.data.classes),
         result.data.n_flagged_left_out, result.data.n_incomplete_left_out)
if not result.data.grouped:
    log.warning("task %s: folds NOT grouped by scan (%s): its figures may hold plate effects; "
                "every row of cv_metrics.tsv is flagged not_grouped", task,
                result.data.not_grouped_because)
write_tsv(snakemake.output.metrics, result.metrics)  # noqa: F821
write_tsv(snakemake.output.importance, result.importance)  # noqa: F821
for preset, confusion, roc in zip(settings.models.presets, snakemake.output.confusion,  # noqa: F821
                                  snakemake.output.roc):  # noqa: F821
    save_figure(confusion_figure(result, preset, settings.models.models), confusion, fit="bbox")
    save_figure(roc_figure(result, preset, settings.models.models), roc, fit="bbox")
atomic_directory(lambda tmp: [save_model(tmp / f"{m.model}_{m.preset}.joblib", m)
                              for m in result.models], Path(snakemake.output.models))  # noqa: F821
for row in result.metrics.itertuples():
    log.info("%s %s (%s folds): accuracy %.1f +- %.1f %%, F1 %.3f, AUC %.3f", row.model,
             row.preset, row.folds, row.accuracy_pct, row.accuracy_sd_pct, row.f1, row.auc)
