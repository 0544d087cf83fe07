"""Rule simulate_grain_scan: one demo grain scan (cloud, labels, manual readings, truth)."""

from pathlib import Path

from cereal3d.errors import InputError
from cereal3d.grains.stage import StageLayout
from cereal3d.io import script_logger
from cereal3d.simulate.grain_batch import GrainDemoConfig, write_grain_scan

log = script_logger(snakemake.log[0], "simulate_grain_scan")  # noqa: F821 (snakemake injects it)
scan = snakemake.wildcards.scan  # noqa: F821
layout = StageLayout.from_config(snakemake.params.layout)  # noqa: F821
specs = GrainDemoConfig.from_config(snakemake.params.cfg, layout).scan_specs()  # noqa: F821
if scan not in specs:
    raise InputError(
        f"demo grain scan {scan}",
        "is not one of the demo batch's scans (" + ", ".join(specs) + ")",
        "list only those in the grain-scan sheet, or point its ply column at your own scans",
    )
row = write_grain_scan(
    Path(snakemake.output.ply).parent, scan, specs[scan], snakemake.params.seed
)  # noqa: F821
log.info(
    "scan %s: %s %s (%s), layout %s, written to %s",
    scan,
    row["species"],
    row["variety"],
    row["subspecies"] or "-",
    row["layout"],
    row["ply"],
)
