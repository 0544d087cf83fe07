"""Rule scale: mm per SfM unit from the depth frames (KDE peak of SfM depth / sensor depth)."""

import pycolmap

from cereal3d.errors import InputError
from cereal3d.io import read_json, script_logger, write_json
from cereal3d.scale_outputs import measure_scale, plot_scale, scale_summary

log = script_logger(snakemake.log[0], "scale")  # noqa: F821 (snakemake injects it)
sample = snakemake.wildcards.sample  # noqa: F821
manifest = read_json(snakemake.input.manifest)  # noqa: F821
reconstruction = pycolmap.Reconstruction(snakemake.input.sparse)  # noqa: F821
try:
    result = measure_scale(reconstruction, manifest["depth_frames"], snakemake.params.cfg, sample)  # noqa: F821
except InputError as error:
    log.error("%s", error)  # into the rule's log too, where the failed job points the user
    raise
summary = scale_summary(result)
write_json(snakemake.output.json, summary)  # noqa: F821
plot_scale(result, snakemake.output.plot)  # noqa: F821
log.info(
    "sample %s: %.6g mm per SfM unit (%.0f%% CI %.6g-%.6g, width %.3f%%), %d of %d points used, "
    "rejected %s, flags %s",
    sample, summary["mm_per_sfm_unit"], 100 * summary["ci"]["level"],
    summary["ci"]["low_mm_per_sfm_unit"], summary["ci"]["high_mm_per_sfm_unit"],
    100 * summary["ci"]["width_rel"], summary["n_used"], summary["n_observed"],
    summary["n_rejected"], summary["flags"] or "none",
)
