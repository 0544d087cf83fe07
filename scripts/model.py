"""Rule model: the actual-size models: dense cloud and sparse model scaled to mm."""

from cereal3d.io import read_json, script_logger
from cereal3d.scale.model import mm_per_sfm_unit_of, scale_point_cloud, scale_sparse_model

smk = snakemake  # noqa: F821 (snakemake injects it)
log = script_logger(smk.log[0], "model")
mm_per_sfm_unit = mm_per_sfm_unit_of(read_json(smk.input.scale), smk.wildcards.sample)
n_dense = scale_point_cloud(smk.input.dense, smk.output.ply, mm_per_sfm_unit)
n_sparse = scale_sparse_model(smk.input.sparse, smk.output.sparse, mm_per_sfm_unit)
log.info(
    "sample %s: scaled by %.6g mm per SfM unit: %d dense points, %d sparse points",
    smk.wildcards.sample, mm_per_sfm_unit, n_dense, n_sparse,
)
