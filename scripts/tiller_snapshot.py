"""Rule tiller_snapshot: one image of what the tiller stage measured on a sample (model, organs, skeleton)."""

import numpy as np
import open3d as o3d

from cereal3d.io import script_logger
from cereal3d.tiller.figures import snapshot_figure

log = script_logger(snakemake.log[0], "tiller_snapshot")  # noqa: F821 (snakemake injects it)


def points_and_rgb(path: str) -> tuple[np.ndarray, np.ndarray]:
    cloud = o3d.io.read_point_cloud(path)
    points = np.asarray(cloud.points)
    rgb = np.asarray(cloud.colors) * 255 if cloud.has_colors() else np.full_like(points, 128)
    return points, rgb


sample = snakemake.wildcards.sample  # noqa: F821
model, organs, skeleton = (points_and_rgb(snakemake.input[k]) for k in ("model", "organs", "skeleton"))  # noqa: F821
snapshot_figure(snakemake.output.png, sample, model, organs, skeleton)  # noqa: F821
log.info("sample %s: snapshot of %d model points, %d skeleton points", sample, len(model[0]), len(skeleton[0]))
