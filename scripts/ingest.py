"""Rule ingest: check every input file of one capture and stage the usable images for COLMAP."""

from pathlib import Path

from cereal3d.ingest.capture import IngestParams, check_usable, stage_capture
from cereal3d.io import script_logger, write_json

log = script_logger(snakemake.log[0], "ingest")  # noqa: F821 (snakemake injects it)
sample = snakemake.wildcards.sample  # noqa: F821
params = IngestParams.from_config(snakemake.params.cfg)  # noqa: F821
staging = Path(snakemake.output.images)  # noqa: F821

manifest = stage_capture(
    sample, Path(snakemake.input.images), Path(snakemake.input.depth), staging, params  # noqa: F821
)
for record in manifest["files"]:
    if record["status"] == "rejected":
        log.info("rejected %s: %s (%s)", record["path"], record["reason"], record["detail"])
check_usable(manifest, params)
write_json(snakemake.output.manifest, manifest)  # noqa: F821
groups = manifest["groups"]
log.info(
    "sample %s: %d phone images and %d depth frames accepted, %d files rejected",
    sample,
    groups["phone"]["accepted"],
    len(manifest["depth_frames"]),
    sum(r["status"] == "rejected" for r in manifest["files"]),
)
