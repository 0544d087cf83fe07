"""Rule sfm: SIFT, pairing, matching and incremental mapping of one staged capture (pycolmap, CPU)."""

import shutil
from pathlib import Path

from cereal3d.io import atomic_directory, read_json, script_logger, write_json
from cereal3d.sfm.run import SfmParams, check_registration, run_sfm
from cereal3d.verify import check_colmap_model

log = script_logger(snakemake.log[0], "sfm")  # noqa: F821 (snakemake injects it)
sample = snakemake.wildcards.sample  # noqa: F821
params = SfmParams.from_config(snakemake.params.cfg)  # noqa: F821
image_dir = Path(snakemake.input.images)  # noqa: F821
sparse = Path(snakemake.output.sparse)  # noqa: F821
work_dir = sparse.parent / ".work"  # the COLMAP database; removed when done

try:
    manifest = read_json(snakemake.input.manifest)  # noqa: F821
    result = run_sfm(sample, image_dir, manifest, work_dir, params, snakemake.threads)  # noqa: F821
finally:
    shutil.rmtree(work_dir, ignore_errors=True)
summary = result.summary
log.info(
    "sample %s: %d/%d images registered (%s), depth frame registered: %s, %d pairs, "
    "reprojection error %s px, timings %s",
    sample,
    summary["registered"],
    summary["total"],
    ", ".join(f"{g} {v['registered']}/{v['total']}" for g, v in summary["groups"].items()),
    summary["depth_frame_registered"],
    summary["image_pairs"],
    summary["mean_reprojection_error_px"],
    summary["timings_s"],
)
check_registration(summary, image_dir, params)
model = result.reconstruction
atomic_directory(model.write, sparse, check_colmap_model(model.num_images(), model.num_points3D()))
write_json(snakemake.output.json, summary)  # noqa: F821
