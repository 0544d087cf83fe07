"""Rule simulate_panel_grain_scan: one landrace's demo plate, its grains drawn from the population's truth."""

import pandas as pd

from cereal3d.io import script_logger
from cereal3d.simulate.grain_batch import write_panel_scan

log = script_logger(snakemake.log[0], "simulate_panel_grains")  # noqa: F821 (snakemake injects it)
scan, landrace = snakemake.wildcards.panel_scan, snakemake.params.landrace  # noqa: F821
truth = pd.read_csv(snakemake.input.truth_traits, sep="\t").set_index("landrace").loc[landrace]  # noqa: F821
spec = snakemake.params.demo.panel_spec(landrace, truth, snakemake.params.traits)  # noqa: F821
row = write_panel_scan(snakemake.params.outdir, scan, landrace, spec, snakemake.params.seed)  # noqa: F821
log.info("panel scan %s (landrace %s: grain length %.2f +- %.2f mm, width %.2f +- %.2f mm) written: %s",
         scan, landrace, *spec.variety.length_mm, *spec.variety.width_mm, row["ply"])
