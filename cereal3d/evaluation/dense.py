"""Accuracy of dense clouds against synthetic truth.

Validation code: it may read ground truth (processing code never does). The measures follow the
issue's targets: the fraction of the true stem centreline that has a dense point within a radius
(is the whole thin stem there?), and the median distance from the dense points near the tiller to
the true surface (is it there without fattening?). A stem 4 mm or more across has its surface
2 mm or more from its axis, so an exact cloud fails "a point within 2 mm of the axis" and a
fattened one passes it; the coverage is therefore also given as a point within the radius of the
stem's surface (`surface_fraction_within`), the measure the tests hold the backend to. Points farther than `near_mm` from the mesh
(the wall, the frame) are not the tiller's and are left out of the median, but counted.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import open3d as o3d
import pycolmap
from scipy.spatial import cKDTree

from cereal3d.io import read_json
from cereal3d.evaluation.sfm import (
    model_camera_centres, read_true_cameras, similarity_transform,
)


@dataclass(frozen=True)
class DenseAccuracy:
    centreline_fraction_within: float  # of centreline samples with a dense point within radius
    centreline_radius_mm: float
    surface_fraction_within: float  # ... with a dense point within radius of the stem's surface
    median_distance_mm: float  # dense points within near_mm of the mesh, to the mesh
    p90_distance_mm: float
    n_points_near: int
    n_points: int


def sample_polyline(points: np.ndarray, spacing_mm: float) -> np.ndarray:
    """Points every `spacing_mm` along a polyline (N x 3)."""
    out = [points[:1]]
    for a, b in zip(points[:-1], points[1:]):
        n = max(int(np.ceil(np.linalg.norm(b - a) / spacing_mm)), 1)
        out.append(a + (b - a) * (np.arange(1, n + 1) / n)[:, None])
    return np.concatenate(out)


def mesh_distances_mm(points_mm: np.ndarray, vertices: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    scene = o3d.t.geometry.RaycastingScene()
    scene.add_triangles(
        o3d.core.Tensor(np.ascontiguousarray(vertices, np.float32)),
        o3d.core.Tensor(np.ascontiguousarray(triangles, np.uint32)),
    )
    query = o3d.core.Tensor(np.ascontiguousarray(points_mm, np.float32))
    return scene.compute_distance(query).numpy().astype(float)


def dense_accuracy(
    points_mm: np.ndarray, centreline_mm: np.ndarray, vertices: np.ndarray, triangles: np.ndarray,
    radius_mm: float = 2.0, near_mm: float = 10.0, spacing_mm: float = 0.5,
) -> DenseAccuracy:
    """The issue's two dense measures for a cloud already in the truth frame (mm)."""
    samples = sample_polyline(np.asarray(centreline_mm, float), spacing_mm)
    stem_radius = mesh_distances_mm(samples, vertices, triangles)  # from the axis to the surface
    if len(points_mm):
        gap, _ = cKDTree(np.asarray(points_mm, float)).query(samples)
        distance = mesh_distances_mm(points_mm, vertices, triangles)
    else:
        gap, distance = np.full(len(samples), np.inf), np.zeros(0)
    near = distance[distance <= near_mm]
    return DenseAccuracy(
        centreline_fraction_within=float(np.mean(gap <= radius_mm)),
        centreline_radius_mm=radius_mm,
        surface_fraction_within=float(np.mean(gap <= stem_radius + radius_mm)),
        median_distance_mm=float(np.median(near)) if len(near) else float("nan"),
        p90_distance_mm=float(np.percentile(near, 90)) if len(near) else float("nan"),
        n_points_near=int(len(near)),
        n_points=int(len(points_mm)),
    )


def stem_centreline_mm(landmarks: dict[str, list[float]]) -> np.ndarray:
    """The true stem axis: stem base, nodes from the base up, panicle base (internodes are
    straight in the simulated tiller, so this polyline is the axis)."""
    nodes = sorted((k for k in landmarks if k.startswith("node_")), key=lambda k: -int(k[5:]))
    return np.array([landmarks["stem_base"], *(landmarks[k] for k in nodes), landmarks["panicle_base"]])


def to_truth_frame(points_sfm: np.ndarray, reconstruction: pycolmap.Reconstruction,
                   truth_dir: str | Path) -> np.ndarray:
    """Points in SfM units put in the truth frame (mm) of a simulated capture, by the similarity
    that best aligns the SfM camera centres with the true ones (this applies the true scale)."""
    true = read_true_cameras(Path(truth_dir) / "cameras.json")
    model = model_camera_centres(reconstruction)
    names = sorted(set(model) & set(true.centres))
    scale, rotation, translation = similarity_transform(
        np.array([model[n] for n in names]), np.array([true.centres[n] for n in names])
    )
    return scale * np.asarray(points_sfm, float) @ rotation.T + translation


def capture_dense_accuracy(
    cloud_sfm: np.ndarray, reconstruction: pycolmap.Reconstruction, truth_dir: str | Path,
    radius_mm: float = 2.0, near_mm: float = 10.0,
) -> DenseAccuracy:
    """Accuracy of a dense cloud (SfM units) of a simulated capture, put in the truth frame
    (`to_truth_frame`), against the stem axis and the tiller mesh."""
    truth_dir = Path(truth_dir)
    points_mm = to_truth_frame(cloud_sfm, reconstruction, truth_dir)
    mesh = o3d.io.read_triangle_mesh(str(truth_dir / "tiller_mesh.ply"))
    landmarks = read_json(truth_dir / "landmarks.json")
    return dense_accuracy(
        points_mm, stem_centreline_mm(landmarks), np.asarray(mesh.vertices),
        np.asarray(mesh.triangles), radius_mm, near_mm,
    )
