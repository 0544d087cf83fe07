"""Rule validate_scale (demo only): the depth-frame scale against the simulated truth."""

from pathlib import Path

import pycolmap

from cereal3d.io import read_json, script_logger, write_json
from cereal3d.evaluation.scale import scale_error

smk = snakemake  # noqa: F821 (snakemake injects it)
log = script_logger(smk.log[0], "validate_scale")
sample = smk.wildcards.sample
reconstruction = pycolmap.Reconstruction(smk.input.sparse)
cameras_json = Path(smk.input.truth) / "cameras.json"
error = scale_error(read_json(smk.input.scale), reconstruction, cameras_json)
write_json(smk.output.json, {"sample": sample, **error.to_dict()})
log.info(
    "sample %s: scale error %+.3f%% (estimated %.6g, true %.6g mm per SfM unit), CI covers "
    "truth: %s",
    sample, 100 * error.error_rel, error.estimated_mm_per_sfm_unit, error.true_mm_per_sfm_unit,
    error.ci_covers_truth,
)
