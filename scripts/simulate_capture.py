"""Rule simulate_capture: render one demo tiller capture (phone photos, RGB-D frame, truth)."""

from pathlib import Path

import pandas as pd

from cereal3d.errors import InputError
from cereal3d.io import script_logger
from cereal3d.simulate.capture import INPUT_TRAITS, CaptureConfig, write_capture

log = script_logger(snakemake.log[0], "simulate_capture")  # noqa: F821 (snakemake injects it)
sample = snakemake.wildcards.sample  # noqa: F821
landrace = snakemake.params.landrace  # noqa: F821
table_path = snakemake.input.truth_traits  # noqa: F821

table = pd.read_csv(table_path, sep="\t", dtype={"landrace": str}).set_index("landrace")
if landrace not in table.index:
    raise InputError(
        table_path,
        f"no true trait values for landrace {landrace} (demo sample {sample})",
        "use a landrace of the simulated population in config/samples.tsv",
    )
traits = {name: float(table.loc[landrace, name]) for name in INPUT_TRAITS}
cfg = CaptureConfig.from_config(snakemake.params.cfg)  # noqa: F821
truth = write_capture(
    Path(snakemake.output.images).parent,
    traits,
    landrace,
    sample,
    cfg,  # noqa: F821
    snakemake.params.seed,
    progress=log.info,
)  # noqa: F821
log.info(
    "sample %s (landrace %s): %d phone images, %d depth frames; true traits %s",
    sample,
    landrace,
    cfg.n_images,
    cfg.depth_camera.n_frames,
    ", ".join(f"{k} {v:.2f}" for k, v in truth["traits"].items()),
)
