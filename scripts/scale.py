"""Rule scale: mm per SfM unit from the depth frames (KDE peak of SfM depth / sensor depth); a
capture without depth frames gets a scale.json that says its model stays in SfM units."""

import pycolmap

from cereal3d.io import read_json, script_logger, write_json
from cereal3d.scale.outputs import (
    NO_DEPTH_NOTE, measure_scale, plot_scale, plot_unscaled, scale_summary, unscaled_summary,
)

smk = snakemake  # noqa: F821 (snakemake injects it)
log = script_logger(smk.log[0], "scale")
sample = smk.wildcards.sample
manifest = read_json(smk.input.manifest)
if manifest["depth_input"] is None:
    write_json(smk.output.json, unscaled_summary(sample))
    plot_unscaled(sample, smk.output.plot)
    log.warning("sample %s: %s; no traits in mm are measured on it", sample, NO_DEPTH_NOTE)
else:
    reconstruction = pycolmap.Reconstruction(smk.input.sparse)
    result = measure_scale(reconstruction, manifest["depth_frames"], smk.params.cfg, sample)
    summary = scale_summary(result)
    write_json(smk.output.json, summary)
    plot_scale(result, smk.output.plot)
    log.info(
        "sample %s: %.6g mm per SfM unit (%.0f%% CI %.6g-%.6g, width %.3f%%), %d of %d points "
        "used, rejected %s, flags %s",
        sample, summary["mm_per_sfm_unit"], 100 * summary["ci"]["level"],
        summary["ci"]["low_mm_per_sfm_unit"], summary["ci"]["high_mm_per_sfm_unit"],
        100 * summary["ci"]["width_rel"], summary["n_used"], summary["n_observed"],
        summary["n_rejected"], summary["flags"] or "none",
    )
