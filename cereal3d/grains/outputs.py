"""The grain stage's files: the labelled cloud (PLY with a `grain` scalar field), the traits table
and the layout figure (the segmentation seen from above, each grain numbered by its position)."""

from __future__ import annotations

import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from cereal3d.io import atomic_path  # noqa: E402
from cereal3d.plotting import save_figure  # noqa: E402

_PLY_DTYPE = np.dtype([("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("grain", "<i4")])


def write_labelled_ply(path: str | os.PathLike, points: np.ndarray, labels: np.ndarray) -> None:
    """Binary little-endian PLY of the points with an int vertex property `grain` (0: not a grain,
    else the layout position), which CloudCompare shows as a scalar field; read back to verify."""
    vertices = np.empty(len(points), dtype=_PLY_DTYPE)
    for axis, name in enumerate("xyz"):
        vertices[name] = points[:, axis]
    vertices["grain"] = labels
    header = ("ply\nformat binary_little_endian 1.0\ncomment cereal3d grains: grain = layout position, 0 = none\n"
              f"element vertex {len(points)}\nproperty float x\nproperty float y\nproperty float z\n"
              "property int grain\nend_header\n").encode("ascii")
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as handle:
            handle.write(header)
            handle.write(vertices.tobytes())
        if not np.array_equal(read_labelled_ply(tmp)[1], labels):
            raise OSError(f"{path}: the labels read back differ from those written")


def read_labelled_ply(path: str | os.PathLike) -> tuple[np.ndarray, np.ndarray]:
    """Points (n, 3) and grain labels (n,) of a PLY written by write_labelled_ply."""
    data = open(path, "rb").read()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    count = int(next(line for line in data[:end].decode("ascii").splitlines()
                     if line.startswith("element vertex")).split()[2])
    vertices = np.frombuffer(data, dtype=_PLY_DTYPE, count=count, offset=end)
    return np.column_stack([vertices["x"], vertices["y"], vertices["z"]]).astype(float), vertices["grain"].astype(int)


def layout_figure(path: str | os.PathLike, stage_points: np.ndarray, stage_labels: np.ndarray,
                  sites_xy_mm: np.ndarray, traits: pd.DataFrame, title: str, max_points: int = 60000) -> None:
    """The scan seen from above: stage grey, each grain coloured and numbered by its position,
    positions without a measured grain marked with a red cross and their flag."""
    rng = np.random.default_rng(0)
    keep = rng.permutation(len(stage_points))[:max_points]
    points, labels = stage_points[keep], stage_labels[keep]
    fig, ax = plt.subplots(figsize=(8, 7))
    ax.scatter(points[labels == 0, 0], points[labels == 0, 1], s=0.2, c="0.8", rasterized=True)
    grains = labels > 0
    ax.scatter(points[grains, 0], points[grains, 1], s=0.5, c=labels[grains] % 10, cmap="tab10",
               vmin=0, vmax=9, rasterized=True)
    for (x, y), row in zip(sites_xy_mm, traits.itertuples(index=False)):
        failed = not np.isfinite(row.l_mm)
        if failed:
            ax.plot(x, y, "x", color="red", ms=12, mew=2)
        ax.annotate(str(row.position) + (f"\n{row.flags}" if row.flags else ""), (x, y), xytext=(6, 6),
                    textcoords="offset points", fontsize=8, color="red" if failed else "black")
    ax.set_aspect("equal")
    ax.set_xlabel("stage x (mm)")
    ax.set_ylabel("stage y (mm)")
    ax.set_title(title)
    save_figure(fig, path, fit="bbox")
