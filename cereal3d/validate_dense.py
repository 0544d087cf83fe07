"""Accuracy of dense clouds against synthetic truth, and the small scene that checks them.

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

import cv2
import numpy as np
import open3d as o3d
import pycolmap
from scipy.spatial import cKDTree

from cereal3d.io import read_json
from cereal3d.simulate.camera import PinholeCamera, look_at
from cereal3d.simulate.render import RenderOptions, render, sensor_image
from cereal3d.simulate.scene import Scene, cylinder, marker_wall, uniform_colour
from cereal3d.validate_sfm import (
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


# ---------------------------------------------------------------- the thin-cylinder check scene


@dataclass(frozen=True)
class CylinderScene:
    """A rendered thin rod in front of the marker wall, with its true cameras as a COLMAP model."""

    reconstruction: pycolmap.Reconstruction
    image_dir: Path
    axis_mm: np.ndarray  # 2 x 3, rod axis end points
    radius_mm: float
    rod_vertices: np.ndarray
    rod_triangles: np.ndarray
    true_depth_mm: dict[str, np.ndarray]  # rendered z-depth per image (0 where nothing)
    rod_mask: dict[str, np.ndarray]  # pixels whose centre sees the rod


def ring_cameras(
    target: np.ndarray, distance_mm: float, azimuths_deg: np.ndarray, elevations_deg: np.ndarray,
    width: int, height: int, fx: float,
) -> list[PinholeCamera]:
    """Cameras on a sphere around `target`, in front of the wall (y > 0), looking at it."""
    cams = []
    for az, el in zip(np.radians(azimuths_deg), np.radians(elevations_deg)):
        offset = distance_mm * np.array([np.sin(az) * np.cos(el), np.cos(az) * np.cos(el), np.sin(el)])
        cams.append(look_at(target + offset, target, width, height, fx))
    return cams


def reconstruction_from_true_cameras(
    cameras: dict[str, PinholeCamera], depth_mm: dict[str, np.ndarray], points_mm: np.ndarray,
) -> pycolmap.Reconstruction:
    """A COLMAP model holding the true cameras and those of `points_mm` that at least two views see
    (a point is seen where the rendered depth at its pixel matches its depth)."""
    rec = pycolmap.Reconstruction()
    observations: dict[int, list[tuple[int, int]]] = {}
    for image_id, (name, cam) in enumerate(sorted(cameras.items()), start=1):
        rec.add_camera_with_trivial_rig(pycolmap.Camera(
            camera_id=image_id, model="PINHOLE", width=cam.width, height=cam.height,
            params=[cam.fx, cam.fy, cam.cx, cam.cy],
        ))
        uv, z = cam.project(points_mm)
        col, row = np.floor(uv[:, 0]).astype(int), np.floor(uv[:, 1]).astype(int)
        inside = (z > 0) & (col >= 0) & (col < cam.width) & (row >= 0) & (row < cam.height)
        seen = np.zeros(len(points_mm), bool)
        d = depth_mm[name]
        seen[inside] = np.abs(d[row[inside], col[inside]] - z[inside]) < 0.005 * z[inside]
        keypoints = uv[seen]
        image = pycolmap.Image(name=name, keypoints=keypoints, camera_id=image_id, image_id=image_id)
        rec.add_image_with_trivial_frame(image, pycolmap.Rigid3d(pycolmap.Rotation3d(cam.R), cam.t))
        for idx2d, idx3d in enumerate(np.nonzero(seen)[0]):
            observations.setdefault(int(idx3d), []).append((image_id, idx2d))
    for idx3d, obs in sorted(observations.items()):
        if len(obs) >= 2:
            track = pycolmap.Track([pycolmap.TrackElement(i, j) for i, j in obs])
            rec.add_point3D(points_mm[idx3d], track)
    return rec


def render_cylinder_scene(
    out_dir: str | Path, n_views: int = 8, width: int = 640, height: int = 480, fx: float = 640.0,
    radius_mm: float = 2.0, rod_to_wall_mm: float = 200.0, distance_mm: float = 420.0,
    n_wall_points: int = 1500, n_rod_points: int = 40, seed: int = 0,
) -> CylinderScene:
    """Render a vertical rod of `radius_mm` in front of the marker wall from `n_views` cameras on an
    arc (azimuth +-30 deg, alternating elevation), write the images, and return the model."""
    rng = np.random.default_rng(seed)
    out_dir = Path(out_dir)
    (out_dir / "images").mkdir(parents=True, exist_ok=True)
    wall = marker_wall(width_mm=800, height_mm=800, rng=rng)
    axis = np.array([[0.0, rod_to_wall_mm, 310.0], [0.0, rod_to_wall_mm, 490.0]])
    rod = cylinder(axis[0], axis[1], radius_mm, uniform_colour([0.36, 0.50, 0.22]), name="rod")
    scene = Scene((wall, rod))
    target = np.array([0.0, rod_to_wall_mm * 0.6, 400.0])
    azimuths = np.linspace(-30, 30, n_views)
    elevations = np.where(np.arange(n_views) % 2 == 0, 8.0, -8.0)
    options = RenderOptions(supersampling=3)
    cameras, depths, masks = {}, {}, {}
    for k, cam in enumerate(ring_cameras(target, distance_mm, azimuths, elevations, width, height, fx)):
        name = f"IMG_{k + 1:04d}.png"
        out = render(scene, cam, options)
        rgb = sensor_image(out.rgb, options, rng)
        cv2.imwrite(str(out_dir / "images" / name), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
        cameras[name], depths[name] = cam, out.depth_mm
        masks[name] = out.surface_index == scene.surface_names.index("rod")
    wall_points = np.column_stack([
        rng.uniform(-300, 300, n_wall_points), np.zeros(n_wall_points), rng.uniform(100, 700, n_wall_points)
    ])
    angle = rng.uniform(0, 2 * np.pi, n_rod_points)
    rod_points = np.column_stack([
        radius_mm * np.cos(angle), rod_to_wall_mm + radius_mm * np.sin(angle),
        rng.uniform(axis[0, 2], axis[1, 2], n_rod_points),
    ])
    rec = reconstruction_from_true_cameras(cameras, depths, np.concatenate([wall_points, rod_points]))
    return CylinderScene(
        rec, out_dir / "images", axis, radius_mm, rod.vertices, rod.triangles, depths, masks
    )
