"""Rule grain_predict: label the grains of the configured scans with one saved model of a task."""

from pathlib import Path

from cereal3d.classify.persist import load_model
from cereal3d.classify.predict import predict_grains
from cereal3d.classify.tasks import configured_traits
from cereal3d.grains.table import read_grain_table
from cereal3d.errors import InputError
from cereal3d.io import script_logger, write_tsv

log = script_logger(snakemake.log[0], "grain_predict")  # noqa: F821 (snakemake injects it)
cfg, task = snakemake.params.cfg["predict"], snakemake.wildcards.task  # noqa: F821
source = snakemake.input.table  # noqa: F821
model_path = Path(snakemake.input.models) / f"{cfg['model']}_{cfg['preset']}.joblib"  # noqa: F821
saved = load_model(model_path, configured_traits(snakemake.params.cfg))  # noqa: F821
grains = read_grain_table(source)
if cfg["scans"]:
    unknown = sorted(set(cfg["scans"]) - set(grains["scan"]))
    if unknown:
        raise InputError(source, f"scan(s) {', '.join(unknown)} not in the table",
                         "fix classify.predict.scans")
    grains = grains[grains["scan"].isin(cfg["scans"])]
predictions = predict_grains(saved, grains, source)
write_tsv(snakemake.output.predictions, predictions)  # noqa: F821
log.info("task %s: %d grains of %d scans labelled by %s (%s); counts: %s", task, len(predictions),
         grains["scan"].nunique(), saved.model, saved.preset,
         predictions[f"predicted_{task}"].value_counts().to_dict())
