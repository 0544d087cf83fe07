"""Rule model: the actual-size models: dense cloud and sparse model scaled to mm."""

from cereal3d.io import read_json, script_logger
from cereal3d.scale_model import scale_point_cloud, scale_sparse_model

log = script_logger(snakemake.log[0], "model")  # noqa: F821 (snakemake injects it)
sample = snakemake.wildcards.sample  # noqa: F821
mm_per_sfm_unit = read_json(snakemake.input.scale)["mm_per_sfm_unit"]  # noqa: F821
n_dense = scale_point_cloud(snakemake.input.dense, snakemake.output.ply, mm_per_sfm_unit)  # noqa: F821
n_sparse = scale_sparse_model(snakemake.input.sparse, snakemake.output.sparse, mm_per_sfm_unit)  # noqa: F821
log.info("sample %s: scaled by %.6g mm per SfM unit: %d dense points, %d sparse points",
         sample, mm_per_sfm_unit, n_dense, n_sparse)
