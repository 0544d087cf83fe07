"""Rule tiller: the tiller traits of one sample, from its actual-size model and/or CloudCompare picks."""

import numpy as np
import open3d as o3d

from cereal3d.errors import InputError
from cereal3d.io import script_logger
from cereal3d.tiller.landmarks import read_picked_points
from cereal3d.tiller import TillerParams, measure_sample
from cereal3d.tiller.measure import failed_sample
from cereal3d.tiller.export import (landmark_edges, write_organs_ply, write_skeleton_ply,
                                    write_traits_json)

log = script_logger(snakemake.log[0], "tiller")  # noqa: F821 (snakemake injects it)
sample, landrace = snakemake.wildcards.sample, snakemake.params.landrace  # noqa: F821
cfg = snakemake.params.cfg  # noqa: F821
picks_path = snakemake.params.landmarks  # noqa: F821
if cfg["mode"] == "landmarks" and not picks_path:
    raise InputError(f"sample {sample}", "tiller.mode is 'landmarks' but the sample sheet gives no landmarks file",
                     "fill its landmarks column, or set tiller.mode: auto")
cloud = o3d.io.read_point_cloud(snakemake.input.model)  # noqa: F821
points = np.asarray(cloud.points)
colors = np.asarray(cloud.colors) if cloud.has_colors() else np.zeros_like(points)
picks = read_picked_points(picks_path) if picks_path else None
try:
    result = measure_sample(points, colors, picks, set(cfg["landmark_traits"]),
                            TillerParams.from_config(cfg["auto"]), f"sample {sample}")
except InputError as error:
    if cfg["on_error"] != "flag":
        raise
    log.error("%s (tiller.on_error is 'flag': every trait left empty and flagged)", error)
    result = failed_sample(str(error))
write_traits_json(snakemake.output.traits, sample, landrace, result.traits, result.landmarks,  # noqa: F821
                  {"model": snakemake.input.model, "landmarks_file": picks_path, "qc": result.qc})  # noqa: F821
if result.auto is not None:
    write_organs_ply(snakemake.output.organs, result.auto.points_mm, result.auto.point_organ)  # noqa: F821
    edges = result.auto.skeleton_edges
else:  # picks only, or a failed sample: the model unlabelled, the skeleton through the picks
    write_organs_ply(snakemake.output.organs, points, np.zeros(len(points), np.uint8))  # noqa: F821
    edges = landmark_edges(result.landmarks)
write_skeleton_ply(snakemake.output.skeleton, edges, cfg["skeleton_step_mm"])  # noqa: F821
log.info("sample %s: %s", sample, ", ".join(
    f"{name}={t.value:.2f} {t.unit} ({t.method}{'; ' + ';'.join(t.flags) if t.flags else ''})"
    if t.value is not None else f"{name}=NA ({';'.join(t.flags)})" for name, t in result.traits.items()))
