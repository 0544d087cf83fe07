"""Rule ingest: check every input file of one capture and stage the usable images for COLMAP."""

from pathlib import Path

from cereal3d.ingest.capture import IngestParams, check_usable, stage_capture
from cereal3d.io import script_logger, write_json

log = script_logger(snakemake.log[0], "ingest")  # noqa: F821 (snakemake injects it)
sample = snakemake.wildcards.sample  # noqa: F821
params = IngestParams.from_config(snakemake.params.cfg)  # noqa: F821
staging = Path(snakemake.output.images)  # noqa: F821
# depth and calibration are optional inputs: an empty list where the sheet leaves them empty
depth = Path(snakemake.input.depth[0]) if snakemake.input.depth else None  # noqa: F821
calibration = Path(snakemake.input.calibration[0]) if snakemake.input.calibration else None  # noqa: F821

manifest = stage_capture(
    sample, Path(snakemake.input.images), depth, staging, params, calibration  # noqa: F821
)
for record in manifest["files"]:
    if record["status"] == "rejected":
        log.info("rejected %s: %s (%s)", record["path"], record["reason"], record["detail"])
check_usable(manifest, params)
write_json(snakemake.output.manifest, manifest)  # noqa: F821
groups = manifest["groups"]
log.info(
    "sample %s: %d phone images and %d depth frames accepted%s, %d files rejected%s",
    sample,
    groups["phone"]["accepted"],
    len(manifest["depth_frames"]),
    "" if depth else " (no depth folder: SfM only, the model stays in SfM units)",
    sum(r["status"] == "rejected" for r in manifest["files"]),
    f", phone intrinsics from {calibration}" if calibration else "",
)
