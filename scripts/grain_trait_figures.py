"""Rule grain_trait_figures: the trait correlation heatmap and filled-vs-unfilled per variety."""

from cereal3d.classify.figures import correlation_figure, filled_figure
from cereal3d.plotting import save_figure
from cereal3d.classify.tasks import check_traits, configured_traits
from cereal3d.grains.table import read_grain_table
from cereal3d.io import script_logger

log = script_logger(snakemake.log[0], "grain_trait_figures")  # noqa: F821 (snakemake injects it)
cfg, source = snakemake.params.cfg, snakemake.input.table  # noqa: F821
grains = read_grain_table(source, snakemake.params.skip_scans)
traits = configured_traits(cfg)
check_traits(grains, traits, source)
if cfg["exclude_flagged"]:
    grains = grains[grains["flags"] == ""]
save_figure(correlation_figure(grains, traits), snakemake.output.correlation, fit="bbox")  # noqa: F821
save_figure(filled_figure(grains, cfg["figure_traits"]), snakemake.output.filled, fit="bbox")  # noqa: F821
log.info("trait figures from %d grains", len(grains))
