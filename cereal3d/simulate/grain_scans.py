"""A synthetic structured-light scan of the objects on the scanner's stage (grain_stage).

The scanner looks down at a fixed elevation from 8 turntable positions 45 deg apart; each view is
an orthographic grid of rays at the point spacing cast on the true meshes of the grains, their
holders and the plate (Open3D RaycastingScene), so occlusion by the holder, the plate and
neighbours is real. Each point gets noise along the surface normal and each view a small
registration error; the merged views are thinned to one point per point-spacing voxel (as the
scanner's software fuses overlapping shots), a few outliers are added, and the whole cloud is moved
by a random rigid transform: the scanner's frame is not the stage's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import open3d as o3d
import pandas as pd
from scipy.spatial.transform import Rotation

from cereal3d.grains.stage import GRID, SINGLE, StageLayout
from cereal3d.simulate.grain_shapes import UnfilledSpec, VarietySpec
from cereal3d.simulate.grain_stage import (
    FixtureConfig,
    Mesh,
    Placed,
    SphereConfig,
    TouchingConfig,
    field_of_view,
    grain_holder,
    place_grains,
    place_sphere,
    plate,
    ring_holder,
)

#: Point labels of the truth's per-point array besides grain positions 1, 2, ...
STAGE_LABEL = 0
OUTLIER_LABEL = -1


@dataclass(frozen=True)
class ScannerConfig:
    """The demo.grains.scanner section: spacing, noise, views, registration error, outliers."""

    point_spacing_mm: float
    noise_mm: float
    n_views: int
    elevation_deg: float
    registration_error_mm: float
    registration_error_deg: float
    outlier_fraction: float
    field_margin_mm: float


@dataclass(frozen=True)
class GrainScanSpec:
    """What one scan holds: a plate of one variety's grains (`variety` set) at the positions of
    `grid` (the GRID layout, a grid of its own `RxC`, or a single grain), with `touching` pairs if set, or the reference sphere (`variety` None, `sphere` its ring) in
    the SINGLE layout."""

    variety_name: str
    variety: VarietySpec | None
    layout: StageLayout
    scanner: ScannerConfig
    fixture: FixtureConfig
    unfilled: UnfilledSpec
    sphere: SphereConfig | None = None
    touching: TouchingConfig | None = None
    grid: str = GRID  # a plate's positions: GRID, a grid of its own (RxC) or one grain (SINGLE)

    @property
    def layout_name(self) -> str:
        return self.grid if self.variety is not None else SINGLE


@dataclass(frozen=True, eq=False)
class GrainScan:
    """A simulated scan: the cloud as the scanner writes it, and what only the truth knows."""

    points_mm: np.ndarray  # (n, 3) float32, scanner frame
    point_labels: np.ndarray  # (n,) int16: grain position, STAGE_LABEL or OUTLIER_LABEL
    truth: pd.DataFrame  # one row per object: position, pose, label and the 25 true traits
    stage_to_scanner: np.ndarray  # (4, 4)


def simulate_grain_scan(spec: GrainScanSpec, rng: np.random.Generator) -> GrainScan:
    """The merged cloud of one scan and its truth (see the module doc)."""
    if spec.variety is None:
        placed = place_sphere(spec.variety_name, spec.sphere)
        holders = [ring_holder(spec.sphere)]
    else:
        placed = place_grains(
            spec.variety_name,
            spec.variety,
            spec.layout.positions(spec.grid),
            spec.layout.pitch_mm,
            spec.fixture,
            spec.unfilled,
            spec.touching,
            rng,
        )
        holders = [grain_holder(p.vertices, spec.fixture) for p in placed]
    lo, hi = field_of_view(placed, spec.scanner.field_margin_mm)
    stage = [plate(lo, hi), *holders]
    points, true_hits, labels, rays = _scan(placed, stage, lo, hi, spec.scanner, rng)
    points, labels, rays = _thin(
        points, true_hits, labels, rays, spec.scanner.point_spacing_mm, rng
    )
    points, labels = _add_outliers(points, labels, rays, lo, hi, spec.scanner.outlier_fraction, rng)
    transform = _random_rigid(rng)
    points = points @ transform[:3, :3].T + transform[:3, 3]
    truth = pd.DataFrame([p.record for p in placed])
    return GrainScan(points.astype(np.float32), labels.astype(np.int16), truth, transform)


def _scan(
    placed: list[Placed],
    stage: list[Mesh],
    lo: np.ndarray,
    hi: np.ndarray,
    scanner: ScannerConfig,
    rng: np.random.Generator,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Points (with noise along the surface normal and each view's registration error), the true
    hits they came from, labels and ray directions of all views."""
    scene = o3d.t.geometry.RaycastingScene()
    label_of = {}
    for label, (vertices, triangles) in [
        (p.position, (p.vertices, p.triangles)) for p in placed
    ] + [(STAGE_LABEL, mesh) for mesh in stage]:
        gid = scene.add_triangles(
            o3d.core.Tensor(vertices.astype(np.float32)),
            o3d.core.Tensor(triangles.astype(np.uint32)),
        )
        label_of[gid] = label
    lookup = np.full(max(label_of) + 2, OUTLIER_LABEL, np.int64)
    for gid, label in label_of.items():
        lookup[gid] = label
    centre = (lo + hi) / 2
    corners = np.array(
        [[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
    )
    first = rng.uniform(0, 360)
    views = []
    for k in range(scanner.n_views):
        direction = _view_direction(first + k * 360 / scanner.n_views, scanner.elevation_deg)
        origins = _ray_grid(direction, centre, corners, scanner.point_spacing_mm, rng)
        rays = np.hstack([origins, np.broadcast_to(direction, origins.shape)]).astype(np.float32)
        hits = scene.cast_rays(o3d.core.Tensor(rays))
        t = hits["t_hit"].numpy()
        ok = np.isfinite(t)
        true_hits = origins[ok] + t[ok, None] * direction
        normals = hits["primitive_normals"].numpy()[ok].astype(float)
        normals /= np.linalg.norm(normals, axis=1, keepdims=True)
        noisy = true_hits + rng.normal(0, scanner.noise_mm, (len(normals), 1)) * normals
        labels = lookup[hits["geometry_ids"].numpy()[ok].astype(np.int64)]
        views.append(
            (
                _registration_error(noisy, centre, scanner, rng),
                true_hits,
                labels,
                np.broadcast_to(direction, true_hits.shape),
            )
        )
    return tuple(np.concatenate(part) for part in zip(*views))


def _view_direction(azimuth_deg: float, elevation_deg: float) -> np.ndarray:
    """The unit direction of a view's rays: looking down at the stage from `azimuth_deg`."""
    az, el = math.radians(azimuth_deg), math.radians(elevation_deg)
    return -np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)])


def _ray_grid(
    direction: np.ndarray,
    centre: np.ndarray,
    corners: np.ndarray,
    spacing: float,
    rng: np.random.Generator,
) -> np.ndarray:
    """Origins of parallel rays `spacing` apart covering the box, 1 m back along `direction`."""
    u = np.cross(direction, [0.0, 0.0, 1.0])
    u /= np.linalg.norm(u)
    v = np.cross(u, direction)
    a, b = (corners - centre) @ u, (corners - centre) @ v
    offset = rng.uniform(0, spacing, 2)
    ga = np.arange(a.min() + offset[0], a.max(), spacing)
    gb = np.arange(b.min() + offset[1], b.max(), spacing)
    ua, vb = np.meshgrid(ga, gb)
    return centre - 1000.0 * direction + ua.reshape(-1, 1) * u + vb.reshape(-1, 1) * v


def _registration_error(
    points: np.ndarray, centre: np.ndarray, scanner: ScannerConfig, rng: np.random.Generator
) -> np.ndarray:
    axis = rng.normal(size=3)
    turn = Rotation.from_rotvec(
        axis / np.linalg.norm(axis) * math.radians(rng.normal(0, scanner.registration_error_deg))
    )
    shift = rng.normal(0, scanner.registration_error_mm, 3)
    return turn.apply(points - centre) + centre + shift


def _thin(
    points: np.ndarray,
    true_hits: np.ndarray,
    labels: np.ndarray,
    rays: np.ndarray,
    voxel_mm: float,
    rng: np.random.Generator,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One point, drawn at random, per voxel of the point spacing that true hits fall in.

    Voxels are assigned by the true hit, not the noisy point, so a surface keeps one layer of
    points (about one per spacing squared, as a scanner's fused cloud) and noise is not multiplied
    into extra layers.
    """
    order = rng.permutation(len(points))
    origin = true_hits.min(axis=0) - rng.uniform(0, voxel_mm, 3)
    cells = np.floor((true_hits[order] - origin) / voxel_mm).astype(np.int64)
    span = cells.max(axis=0) + 1
    keys = (cells[:, 0] * span[1] + cells[:, 1]) * span[2] + cells[:, 2]
    keep = np.sort(order[~pd.Series(keys).duplicated().to_numpy()])
    return points[keep], labels[keep], rays[keep]


def _add_outliers(
    points: np.ndarray,
    labels: np.ndarray,
    rays: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
    fraction: float,
    rng: np.random.Generator,
) -> tuple[np.ndarray, np.ndarray]:
    """Half stray points in the scanned box, half points flung 0.5-3 mm along their rays."""
    n = int(round(fraction * len(points)))
    stray = rng.uniform(lo, hi + [0, 0, 5.0], size=(n // 2, 3))
    picked = rng.choice(len(points), n - n // 2, replace=False)
    reach = rng.uniform(0.5, 3.0, (len(picked), 1)) * rng.choice([-1.0, 1.0], (len(picked), 1))
    flung = points[picked] + rays[picked] * reach
    extra = np.vstack([stray, flung])
    order = rng.permutation(len(points) + len(extra))
    all_points = np.vstack([points, extra])[order]
    all_labels = np.r_[labels, np.full(len(extra), OUTLIER_LABEL)][order]
    return all_points, all_labels


def _random_rigid(rng: np.random.Generator) -> np.ndarray:
    transform = np.eye(4)
    transform[:3, :3] = Rotation.random(random_state=rng).as_matrix()
    transform[:3, 3] = rng.uniform(-200, 200, 3)
    return transform
