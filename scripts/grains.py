"""Rule grains: one scan's grains segmented, matched to the layout, completed and measured."""

from cereal3d.errors import InputError
from cereal3d.grains.measure import measure_scan
from cereal3d.grains.outputs import layout_figure, write_labelled_ply
from cereal3d.grains.params import GrainParams
from cereal3d.grains.read import check_units, layout_extent_mm, read_scan
from cereal3d.grains.stage import StageLayout
from cereal3d.io import script_logger, write_json, write_tsv

log = script_logger(snakemake.log[0], "grains")  # noqa: F821 (snakemake injects it)
scan, cfg = snakemake.wildcards.scan, snakemake.params.cfg  # noqa: F821
what = f"scan {scan}"
try:
    params = GrainParams.from_config(cfg["measure"])
    stage = StageLayout.from_config(cfg["layout"])
    layout = stage.positions(snakemake.params.layout)  # noqa: F821
    points = read_scan(snakemake.input.scan, what, params.min_scan_points)  # noqa: F821
    check_units(points, layout_extent_mm(layout[["x_mm", "y_mm"]].to_numpy(), stage.pitch_mm), what)
    result = measure_scan(points, layout, params, scan, snakemake.params.fixture_depth_mm)  # noqa: F821
except InputError as error:
    log.error("%s", error)
    raise
write_labelled_ply(snakemake.output.ply, points, result.point_labels)  # noqa: F821
write_tsv(snakemake.output.traits, result.traits)  # noqa: F821
write_json(snakemake.output.qc, {"scan": scan, "input": snakemake.input.scan, **result.qc})  # noqa: F821
layout_figure(snakemake.output.figure, result.stage_points, result.stage_labels,  # noqa: F821
              result.match.sites_xy_mm, result.traits, f"scan {scan}: grains by layout position")
flagged = result.traits[result.traits["flags"] != ""]
log.info("scan %s: %d of %d positions measured; %d extra objects; flagged: %s", scan,
         int(result.traits["l_mm"].notna().sum()), len(result.traits), len(result.qc["extra_objects"]),
         ", ".join(f"{p}:{f}" for p, f in zip(flagged["position"], flagged["flags"])) or "none")
