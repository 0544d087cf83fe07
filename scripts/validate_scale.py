"""Rule validate_scale (demo only): the depth-frame scale against the simulated truth."""

from pathlib import Path

import pycolmap

from cereal3d.io import read_json, script_logger, write_json
from cereal3d.validate_scale import scale_error

log = script_logger(snakemake.log[0], "validate_scale")  # noqa: F821 (snakemake injects it)
sample = snakemake.wildcards.sample  # noqa: F821
reconstruction = pycolmap.Reconstruction(snakemake.input.sparse)  # noqa: F821
error = scale_error(read_json(snakemake.input.scale), reconstruction,  # noqa: F821
                    Path(snakemake.input.truth) / "cameras.json")  # noqa: F821
write_json(snakemake.output.json, {"sample": sample, **error.to_dict()})  # noqa: F821
log.info("sample %s: scale error %+.3f%% (estimated %.6g, true %.6g mm per SfM unit), CI covers "
         "truth: %s", sample, 100 * error.error_rel, error.estimated_mm_per_sfm_unit,
         error.true_mm_per_sfm_unit, error.ci_covers_truth)
