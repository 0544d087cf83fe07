"""Rule scale: mm per SfM unit from the depth frames (KDE peak of SfM depth / sensor depth)."""

import pycolmap

from cereal3d.io import read_json, script_logger, write_json
from cereal3d.scale.outputs import measure_scale, plot_scale, scale_summary

smk = snakemake  # noqa: F821 (snakemake injects it)
log = script_logger(smk.log[0], "scale")
sample = smk.wildcards.sample
depth_frames = read_json(smk.input.manifest)["depth_frames"]
reconstruction = pycolmap.Reconstruction(smk.input.sparse)
result = measure_scale(reconstruction, depth_frames, smk.params.cfg, sample)
summary = scale_summary(result)
write_json(smk.output.json, summary)
plot_scale(result, smk.output.plot)
log.info(
    "sample %s: %.6g mm per SfM unit (%.0f%% CI %.6g-%.6g, width %.3f%%), %d of %d points used, "
    "rejected %s, flags %s",
    sample, summary["mm_per_sfm_unit"], 100 * summary["ci"]["level"],
    summary["ci"]["low_mm_per_sfm_unit"], summary["ci"]["high_mm_per_sfm_unit"],
    100 * summary["ci"]["width_rel"], summary["n_used"], summary["n_observed"],
    summary["n_rejected"], summary["flags"] or "none",
)
