"""cereal3d: photos and scans of cereal organs to measured traits and genes.

The library holds all of the workflow's logic; the Snakemake rules call it through thin scripts.
"""

__version__ = "0.1.0"
