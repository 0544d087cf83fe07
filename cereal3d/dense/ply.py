"""Coloured point clouds as binary PLY, in the layout COLMAP's fused.ply uses (x y z nx ny nz
red green blue), so both backends' outputs open the same way in CloudCompare, MeshLab and Open3D."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from cereal3d.dense.fusion import DenseCloud
from cereal3d.io import atomic_path
from cereal3d.verify import check_ply

VERTEX = np.dtype([
    ("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("nx", "<f4"), ("ny", "<f4"), ("nz", "<f4"),
    ("red", "u1"), ("green", "u1"), ("blue", "u1"),
])


def write_cloud_ply(path: str | os.PathLike, cloud: DenseCloud) -> None:
    """Write `cloud` atomically as binary little-endian PLY, checked complete before it is kept."""
    data = np.zeros(len(cloud), VERTEX)
    for i, axis in enumerate("xyz"):
        data[axis] = cloud.xyz[:, i]
        data[f"n{axis}"] = cloud.normals[:, i]
    for i, channel in enumerate(("red", "green", "blue")):
        data[channel] = cloud.rgb[:, i]
    header = (
        "ply\nformat binary_little_endian 1.0\ncomment cereal3d dense cloud (SfM units)\n"
        f"element vertex {len(cloud)}\n"
        + "".join(f"property {'float' if t.kind == 'f' else 'uchar'} {name}\n"
                  for name, (t, _) in VERTEX.fields.items())
        + "end_header\n"
    )
    with atomic_path(path, check_ply(len(cloud))) as tmp:
        with open(tmp, "wb") as handle:
            handle.write(header.encode("ascii"))
            handle.write(data.tobytes())


def ply_vertex_count(path: str | os.PathLike) -> int:
    """The vertex count in a PLY header."""
    with open(path, "rb") as handle:
        for raw in handle:
            line = raw.decode("ascii", "replace").strip()
            if line.startswith("element vertex"):
                return int(line.split()[2])
            if line == "end_header":
                break
    raise ValueError(f"{Path(path)}: no 'element vertex' line in the PLY header")
