"""Rule dense: SfM model + staged images -> results/dense/{sample}/fused.ply and dense.json."""

from cereal3d.dense.run import reconstruct_dense
from cereal3d.io import script_logger, write_json

log = script_logger(snakemake.log[0], "dense")
summary = reconstruct_dense(
    sample=snakemake.wildcards.sample,
    sparse_dir=snakemake.input.sparse,
    image_dir=snakemake.input.images,
    fused_ply=snakemake.output.ply,
    cfg=snakemake.params.cfg,
    threads=snakemake.threads,
    log=log,
)
write_json(snakemake.output.json, summary)
