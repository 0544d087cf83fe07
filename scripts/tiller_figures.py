"""Rule tiller_figures: the batch's tiller trait distributions and their correlations."""

import pandas as pd

from cereal3d.io import script_logger
from cereal3d.tiller.figures import correlation_figure, distributions_figure, trait_columns

log = script_logger(snakemake.log[0], "tiller_figures")  # noqa: F821 (snakemake injects it)
table = pd.read_csv(snakemake.input.table, sep="\t", keep_default_na=False, na_values=[""])  # noqa: F821
distributions_figure(snakemake.output.distributions, table)  # noqa: F821
correlation_figure(snakemake.output.correlations, table)  # noqa: F821
log.info("%d samples, traits with values: %s", len(table), ", ".join(trait_columns(table)))
