"""Rule simulate_grain_scan: one demo grain scan, its truth, labels and manual measurements."""

from cereal3d.io import script_logger
from cereal3d.simulate.grain_batch import write_grain_scan

log = script_logger(snakemake.log[0], "simulate_grains")  # noqa: F821 (snakemake injects it)
scan = snakemake.wildcards.demo_scan  # noqa: F821
row = write_grain_scan(snakemake.params.outdir, scan, snakemake.params.spec, snakemake.params.seed)  # noqa: F821
log.info("demo grain scan %s written: %s", scan, row["ply"])
