"""A synthetic structured-light scan of grains standing on the scanner's stage.

The scene, in stage coordinates (cereal3d.grains.stage; mm, z up from the plate): a plate, one
plasticine holder per grain (a flat-topped mound that hides the grain's bottom to a depth drawn per
grain), and the grains standing with their length axis vertical, each turned at random about that
axis and tilted by a few degrees. The reference sphere instead rests in a ring holder. The scanner
looks down at a fixed elevation from 8 turntable positions 45 deg apart; each view is an
orthographic grid of rays at the point spacing cast on the true meshes (Open3D RaycastingScene),
so occlusion by the holder, the plate and neighbours is real. Each point gets noise along the
surface normal and each view a small registration error; the merged views are thinned to one point
per point-spacing voxel (as the scanner's software fuses overlapping shots), a few outliers are added,
and the whole cloud is moved by a random rigid transform: the scanner's frame is not the stage's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import open3d as o3d
import pandas as pd
from scipy.spatial import cKDTree
from scipy.spatial.transform import Rotation

from cereal3d.grains.stage import GRID, SINGLE, StageLayout
from cereal3d.grains.traits import TRAIT_COLUMNS, traits_from_mesh
from cereal3d.simulate.grain_shapes import (
    SPHERE_MESH_SECTIONS,
    TRUTH_MESH_SECTIONS,
    GrainShape,
    UnfilledSpec,
    VarietySpec,
    draw_grain,
    grain_mesh,
    sphere,
)

#: Point labels of the truth's per-point array besides grain positions 1, 2, ...
STAGE_LABEL = 0
OUTLIER_LABEL = -1


@dataclass(frozen=True)
class ScannerConfig:
    point_spacing_mm: float
    noise_mm: float
    n_views: int
    elevation_deg: float
    registration_error_mm: float
    registration_error_deg: float
    outlier_fraction: float
    field_margin_mm: float


@dataclass(frozen=True)
class FixtureConfig:
    hidden_depth_mm: tuple[float, float]
    holder_height_mm: float
    holder_margin_mm: float
    holder_slope_mm: float
    tilt_max_deg: float


@dataclass(frozen=True)
class SphereConfig:
    radius_mm: float
    ring_inner_radius_mm: float
    ring_height_mm: float
    ring_wall_mm: float

    @property
    def hidden_depth_mm(self) -> float:
        """The sphere rests on the ring's inner top edge; below that it is hidden."""
        return self.radius_mm - math.sqrt(self.radius_mm**2 - self.ring_inner_radius_mm**2)


@dataclass(frozen=True)
class GrainScanSpec:
    """What one scan holds: a plate of one variety's grains (`variety` set) in the GRID layout,
    with the grain at the first position of each `touching_pairs` pair moved to touch the grain at
    the second, or the reference sphere (`variety` None, `sphere` its ring) in the SINGLE layout."""

    variety_name: str
    variety: VarietySpec | None
    layout: StageLayout
    scanner: ScannerConfig
    fixture: FixtureConfig
    unfilled: UnfilledSpec
    sphere: SphereConfig | None = None
    touching_pairs: tuple[tuple[int, int], ...] = ()
    touching_gap_mm: float = 0.0

    @property
    def layout_name(self) -> str:
        return GRID if self.variety is not None else SINGLE


@dataclass(frozen=True, eq=False)
class GrainScan:
    points_mm: np.ndarray  # (n, 3) float32, scanner frame
    point_labels: np.ndarray  # (n,) int16: grain position, STAGE_LABEL or OUTLIER_LABEL
    truth: pd.DataFrame  # one row per object: position, pose, label and the 25 true traits
    stage_to_scanner: np.ndarray  # (4, 4)


@dataclass(eq=False)
class _Placed:
    """An object on the stage: its mesh in stage coordinates and its truth record."""

    position: int
    vertices: np.ndarray  # stage frame
    triangles: np.ndarray
    record: dict[str, Any]


def simulate_grain_scan(spec: GrainScanSpec, rng: np.random.Generator) -> GrainScan:
    """The merged cloud of one scan and its truth (see the module doc)."""
    placed = _place_sphere(spec) if spec.variety is None else _place_grains(spec, rng)
    holders = (
        [_ring_holder(spec.sphere)]
        if spec.variety is None
        else [_holder(p.vertices, spec.fixture) for p in placed]
    )
    lo, hi = _field_of_view(placed, spec.scanner.field_margin_mm)
    stage = [_plate(lo, hi), *holders]
    points, true_hits, labels, rays = _scan(placed, stage, lo, hi, spec.scanner, rng)
    points, labels, rays = _thin(
        points, true_hits, labels, rays, spec.scanner.point_spacing_mm, rng
    )
    points, labels = _add_outliers(points, labels, rays, lo, hi, spec.scanner.outlier_fraction, rng)
    transform = _random_rigid(rng)
    points = points @ transform[:3, :3].T + transform[:3, 3]
    truth = pd.DataFrame([p.record for p in placed])
    return GrainScan(points.astype(np.float32), labels.astype(np.int16), truth, transform)


def _place_grains(spec: GrainScanSpec, rng: np.random.Generator) -> list[_Placed]:
    variety, fixture = spec.variety, spec.fixture
    placed = []
    for cell in spec.layout.positions(GRID).itertuples():
        filled = bool(rng.random() >= variety.unfilled_fraction)
        shape = draw_grain(variety, filled, spec.unfilled, rng)
        vertices, triangles = grain_mesh(shape, TRUTH_MESH_SECTIONS)
        hidden = float(rng.uniform(*fixture.hidden_depth_mm))
        tilt = float(rng.uniform(0, fixture.tilt_max_deg))
        turn = float(rng.uniform(0, 360))
        standing = _stand(vertices, turn, tilt, float(rng.uniform(0, 360)))
        standing += [cell.x_mm, cell.y_mm, fixture.holder_height_mm - hidden - standing[:, 2].min()]
        record = _record(cell, spec, shape, filled, hidden, tilt, turn, vertices, triangles)
        placed.append(_Placed(cell.position, standing, triangles, record))
    for mover, neighbour in spec.touching_pairs:
        _touch(placed[mover - 1], placed[neighbour - 1], spec.touching_gap_mm, spec.layout.pitch_mm)
    return placed


def _stand(
    vertices: np.ndarray, turn_deg: float, tilt_deg: float, tilt_azimuth_deg: float
) -> np.ndarray:
    """Grain frame (x length, y width, z thickness) to stage: length up, turned, then tilted."""
    upright = vertices[:, [1, 2, 0]]  # y -> stage x, z -> stage y, x (length) -> stage z
    turned = Rotation.from_euler("z", turn_deg, degrees=True)
    axis = np.array(
        [math.cos(math.radians(tilt_azimuth_deg)), math.sin(math.radians(tilt_azimuth_deg)), 0.0]
    )
    tilted = Rotation.from_rotvec(axis * math.radians(tilt_deg))
    return (tilted * turned).apply(upright)


def _record(
    cell: Any,
    spec: GrainScanSpec,
    shape: GrainShape,
    filled: bool,
    hidden: float,
    tilt: float,
    turn: float,
    vertices: np.ndarray,
    triangles: np.ndarray,
) -> dict[str, Any]:
    variety = spec.variety
    return {
        "position": cell.position,
        "row": cell.row,
        "column": cell.column,
        "species": variety.species,
        "variety": spec.variety_name,
        "subspecies": variety.subspecies,
        "filled": "filled" if filled else "unfilled",
        "hidden_depth_mm": hidden,
        "tilt_deg": tilt,
        "turn_deg": turn,
        "x_mm": cell.x_mm,
        "y_mm": cell.y_mm,
        "touching": 0,
        "crease_depth": shape.crease_depth,
        "dent_depth": shape.dent_depth,
        **traits_from_mesh(vertices, triangles),
    }


def _touch(mover: _Placed, neighbour: _Placed, gap_mm: float, pitch_mm: float) -> None:
    """Move `mover` (and its record) towards `neighbour` until their surfaces are `gap_mm` apart."""
    start = mover.vertices.mean(axis=0)
    direction = neighbour.vertices.mean(axis=0) - start
    direction[2] = 0.0
    direction /= np.linalg.norm(direction)
    tree = cKDTree(neighbour.vertices)
    near, far = 0.0, pitch_mm  # gap > gap_mm at `near`, the grains overlap at `far`
    for _ in range(25):  # to 1e-6 of the pitch
        middle = (near + far) / 2
        # neighbours farther than gap + 1 mm do not matter: the bound prunes the tree search
        gap = tree.query(mover.vertices + middle * direction, distance_upper_bound=gap_mm + 1.0)[
            0
        ].min()
        near, far = (middle, far) if gap > gap_mm else (near, middle)
    mover.vertices += near * direction
    mover.record["x_mm"] += near * direction[0]
    mover.record["y_mm"] += near * direction[1]
    mover.record["touching"] = neighbour.position
    neighbour.record["touching"] = mover.position


def _place_sphere(spec: GrainScanSpec) -> list[_Placed]:
    ring = spec.sphere
    shape = sphere(ring.radius_mm)
    vertices, triangles = grain_mesh(shape, SPHERE_MESH_SECTIONS)
    centre_z = ring.ring_height_mm + ring.radius_mm - ring.hidden_depth_mm
    record = {
        "position": 1,
        "row": 1,
        "column": 1,
        "species": "reference",
        "variety": spec.variety_name,
        "subspecies": "",
        "filled": "",
        "hidden_depth_mm": ring.hidden_depth_mm,
        "tilt_deg": 0.0,
        "turn_deg": 0.0,
        "x_mm": 0.0,
        "y_mm": 0.0,
        "touching": 0,
        "crease_depth": 0.0,
        "dent_depth": 0.0,
        **traits_from_mesh(vertices, triangles),
    }
    return [_Placed(1, vertices + [0.0, 0.0, centre_z], triangles, record)]


def _holder(
    grain: np.ndarray, fixture: FixtureConfig, n_around: int = 64
) -> tuple[np.ndarray, np.ndarray]:
    """A flat-topped mound around a grain's base: top at holder_height over the grain's footprint
    plus holder_margin, falling to the plate over holder_slope (a cosine)."""
    centre = grain[grain[:, 2] <= grain[:, 2].min() + 0.2, :2].mean(axis=0)
    low = grain[:, 2] <= fixture.holder_height_mm + 0.5
    top_radius = np.linalg.norm(grain[low, :2] - centre, axis=1).max() + fixture.holder_margin_mm
    fall = np.linspace(0, 1, 9)
    radii = np.r_[np.linspace(0, top_radius, 4), top_radius + fall[1:] * fixture.holder_slope_mm]
    heights = np.r_[
        np.full(4, fixture.holder_height_mm),
        fixture.holder_height_mm * 0.5 * (1 + np.cos(math.pi * fall[1:])),
    ]
    heights[-1] = -0.01  # the rim sinks just below the plate
    return _surface_of_revolution(centre, radii, heights, n_around)


def _ring_holder(ring: SphereConfig, n_around: int = 256) -> tuple[np.ndarray, np.ndarray]:
    """The sphere's ring: inner wall, flat top and outer wall."""
    inner, outer, top = (
        ring.ring_inner_radius_mm,
        ring.ring_inner_radius_mm + ring.ring_wall_mm,
        ring.ring_height_mm,
    )
    radii = np.array([inner, inner, outer, outer])
    heights = np.array([-0.01, top, top, -0.01])
    return _surface_of_revolution(np.zeros(2), radii, heights, n_around)


def _surface_of_revolution(
    centre: np.ndarray, radii: np.ndarray, heights: np.ndarray, n_around: int
) -> tuple[np.ndarray, np.ndarray]:
    """The profile (radii[k], heights[k]) turned about the vertical through `centre`."""
    angle = np.linspace(0, 2 * math.pi, n_around, endpoint=False)
    ring = np.arange(n_around)
    step = (ring + 1) % n_around
    vertices = np.concatenate(
        [
            np.c_[
                centre[0] + r * np.cos(angle), centre[1] + r * np.sin(angle), np.full(n_around, z)
            ]
            for r, z in zip(radii, heights)
        ]
    )
    faces = []
    for k in range(len(radii) - 1):
        a, b = k * n_around, (k + 1) * n_around
        faces += [np.c_[a + ring, b + ring, a + step], np.c_[a + step, b + ring, b + step]]
    return vertices, np.vstack(faces)


def _plate(lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    corners = np.array(
        [[lo[0], lo[1], 0.0], [hi[0], lo[1], 0.0], [hi[0], hi[1], 0.0], [lo[0], hi[1], 0.0]]
    )
    return corners, np.array([[0, 1, 2], [0, 2, 3]])


def _field_of_view(placed: list[_Placed], margin_mm: float) -> tuple[np.ndarray, np.ndarray]:
    """The scanned box: the objects' extent plus a margin around them on the plate."""
    allv = np.concatenate([p.vertices for p in placed])
    lo = np.r_[allv[:, :2].min(axis=0) - margin_mm, 0.0]
    hi = np.r_[allv[:, :2].max(axis=0) + margin_mm, allv[:, 2].max()]
    return lo, hi


def _scan(
    placed: list[_Placed],
    stage: list[tuple[np.ndarray, np.ndarray]],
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
