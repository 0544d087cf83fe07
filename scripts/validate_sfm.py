"""Rule validate_sfm (demo): SfM camera centres vs the simulated truth after a similarity transform."""

from pathlib import Path

import pycolmap

from cereal3d.io import script_logger, write_json
from cereal3d.evaluation.sfm import camera_centre_error, model_camera_centres, read_true_cameras

log = script_logger(snakemake.log[0], "validate_sfm")  # noqa: F821 (snakemake injects it)
reconstruction = pycolmap.Reconstruction(snakemake.input.sparse)  # noqa: F821
error = camera_centre_error(
    model_camera_centres(reconstruction),
    read_true_cameras(Path(snakemake.input.cameras) / "cameras.json"),  # noqa: F821
)
write_json(
    snakemake.output.json, {"sample": snakemake.wildcards.sample, **error.to_dict()}
)  # noqa: F821
log.info(
    "sample %s: camera centres %.4f %% (RMS) / %.4f %% (max) of the capture radius %.1f mm",
    snakemake.wildcards.sample,  # noqa: F821
    100 * error.rms_fraction_of_radius,
    100 * error.max_fraction_of_radius,
    error.capture_radius_mm,
)
