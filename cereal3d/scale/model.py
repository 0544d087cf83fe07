"""Actual-size models: the dense cloud and the sparse model scaled from SfM units to mm.

Scaling is about the SfM origin with no rotation, so the mm models stay in the SfM frame (a
point's mm coordinates are its SfM coordinates times mm_per_sfm_unit) and overlay each other.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import open3d as o3d
import pycolmap

from cereal3d.errors import InputError
from cereal3d.io import atomic_directory, atomic_path
from cereal3d.verify import check_colmap_model, check_ply


def mm_per_sfm_unit_of(scale_summary: dict, sample: str) -> float:
    """The scale from a scale.json; a sample without one (no depth frame) has no model in mm."""
    value = scale_summary.get("mm_per_sfm_unit")
    if value is None:
        raise InputError(
            f"sample {sample}",
            f"{scale_summary.get('note', 'no scale')}: it has no size in mm, so no model in mm "
            f"and no tiller traits (its dense cloud in SfM units: results/dense/{sample}/fused.ply)",
            "add a depth frame to the sample's depth column, or give a model already in mm in "
            "the sheet's model column",
        )
    return float(value)


def scale_point_cloud(source: str | Path, target: str | Path, mm_per_sfm_unit: float) -> int:
    """Write the PLY at `source` scaled to mm as a binary PLY at `target` (CloudCompare opens it).

    Colours, normals (directions, unchanged by a uniform scale) and any other per-point
    attributes are kept. Returns the number of points. Open3D reports success on a write cut
    short (disk full), so the file is read back before it takes its name.
    """
    cloud = o3d.t.io.read_point_cloud(str(source))
    if "positions" not in cloud.point or len(cloud.point.positions) == 0:
        raise InputError(
            str(source),
            "the dense cloud has no points",
            "check the dense reconstruction's log (logs/dense/) and rerun it",
        )
    positions = cloud.point.positions.numpy().astype(np.float64) * mm_per_sfm_unit
    cloud.point.positions = o3d.core.Tensor(positions.astype(np.float32))
    with atomic_path(target, check_ply(len(positions))) as tmp:
        if not o3d.t.io.write_point_cloud(str(tmp), cloud, write_ascii=False):
            raise OSError(f"Open3D could not write {target}")
    return len(positions)


def scaled_reconstruction(source: str | Path, mm_per_sfm_unit: float) -> pycolmap.Reconstruction:
    """The COLMAP model at `source` with its world scaled to mm (poses and points)."""
    reconstruction = pycolmap.Reconstruction(str(source))
    reconstruction.transform(pycolmap.Sim3d(mm_per_sfm_unit, pycolmap.Rotation3d(), np.zeros(3)))
    return reconstruction


def scale_sparse_model(source: str | Path, target: str | Path, mm_per_sfm_unit: float) -> int:
    """Write the scaled COLMAP binary model to the folder `target`, read back with its counts
    (pycolmap reports success on a cut write); returns its point count."""
    reconstruction = scaled_reconstruction(source, mm_per_sfm_unit)
    atomic_directory(lambda folder: reconstruction.write_binary(str(folder)), Path(target),
                     check_colmap_model(reconstruction.num_images(), reconstruction.num_points3D()))
    return reconstruction.num_points3D()
