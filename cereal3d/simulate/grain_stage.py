"""The objects on the scanner's stage for a synthetic scan, as true meshes in stage coordinates.

Stage coordinates as in cereal3d.grains.stage (mm, z up from the plate). Grains stand with their
length axis vertical in plasticine holders (flat-topped mounds that hide each grain's bottom to a
depth drawn per grain), each turned at random about its axis and tilted by a few degrees; a grain
may be moved off its position until it touches a neighbour. The reference sphere rests in a ring.
Each object carries its truth record: label, pose and the 25 traits of its whole true mesh.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd
from scipy.spatial import cKDTree
from scipy.spatial.transform import Rotation

from cereal3d.grains.traits import traits_from_mesh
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

#: A triangle mesh: vertices (n, 3) in mm and triangles (m, 3).
Mesh = tuple[np.ndarray, np.ndarray]


@dataclass(frozen=True)
class FixtureConfig:
    """The demo.grains.fixture section: holders, hidden depth and tilt (see config/README.md)."""

    hidden_depth_mm: tuple[float, float]
    holder_height_mm: float
    holder_margin_mm: float
    holder_slope_mm: float
    tilt_max_deg: float

    @property
    def nominal_depth_mm(self) -> float:
        """The depth a lab would write in the sheet: its holes' nominal depth, the middle of the
        range each grain's depth is drawn from (grains sit a little deeper or shallower)."""
        return 0.5 * (self.hidden_depth_mm[0] + self.hidden_depth_mm[1])


@dataclass(frozen=True)
class SphereConfig:
    """The demo.grains.sphere section: the reference sphere and its ring holder."""

    radius_mm: float
    ring_inner_radius_mm: float
    ring_height_mm: float
    ring_wall_mm: float

    @property
    def hidden_depth_mm(self) -> float:
        """The sphere rests on the ring's inner top edge; below that it is hidden."""
        return self.radius_mm - math.sqrt(self.radius_mm**2 - self.ring_inner_radius_mm**2)


@dataclass(frozen=True)
class TouchingConfig:
    """Pairs [moved, neighbour] of positions: the first grain is moved towards the second until
    their surfaces are `gap_mm` apart. `variety` names the plate's variety in the demo batch."""

    variety: str
    pairs: tuple[tuple[int, int], ...]
    gap_mm: float


@dataclass(eq=False)
class Placed:
    """An object on the stage: its mesh in stage coordinates and its truth record."""

    position: int
    vertices: np.ndarray  # stage frame
    triangles: np.ndarray
    record: dict[str, Any]


def place_grains(
    variety_name: str,
    variety: VarietySpec,
    positions: pd.DataFrame,
    pitch_mm: float,
    fixture: FixtureConfig,
    unfilled: UnfilledSpec,
    touching: TouchingConfig | None,
    rng: np.random.Generator,
) -> list[Placed]:
    """A plate of `variety`: one grain at each of the layout's `positions` (StageLayout.positions,
    `pitch_mm` apart), in position order."""
    placed = []
    for cell in positions.itertuples():
        filled = bool(rng.random() >= variety.unfilled_fraction)
        shape = draw_grain(variety, filled, unfilled, rng)
        vertices, triangles = grain_mesh(shape, TRUTH_MESH_SECTIONS)
        hidden = float(rng.uniform(*fixture.hidden_depth_mm))
        tilt = float(rng.uniform(0, fixture.tilt_max_deg))
        turn = float(rng.uniform(0, 360))
        standing = _stand(vertices, turn, tilt, float(rng.uniform(0, 360)))
        standing += [cell.x_mm, cell.y_mm, fixture.holder_height_mm - hidden - standing[:, 2].min()]
        record = _record(cell, variety_name, variety, shape, filled, hidden, tilt, turn)
        record.update(traits_from_mesh(vertices, triangles))
        placed.append(Placed(cell.position, standing, triangles, record))
    for mover, neighbour in touching.pairs if touching else ():
        _touch(placed[mover - 1], placed[neighbour - 1], touching.gap_mm, pitch_mm)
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
    variety_name: str,
    variety: VarietySpec,
    shape: GrainShape,
    filled: bool,
    hidden: float,
    tilt: float,
    turn: float,
) -> dict[str, Any]:
    """A grain's truth record before its traits."""
    return {
        "position": cell.position,
        "row": cell.row,
        "column": cell.column,
        "species": variety.species,
        "variety": variety_name,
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
    }


def _touch(mover: Placed, neighbour: Placed, gap_mm: float, pitch_mm: float) -> None:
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


def place_sphere(variety_name: str, ring: SphereConfig) -> list[Placed]:
    """The reference sphere resting in its ring at the origin (position 1 of the SINGLE layout)."""
    shape = sphere(ring.radius_mm)
    vertices, triangles = grain_mesh(shape, SPHERE_MESH_SECTIONS)
    centre_z = ring.ring_height_mm + ring.radius_mm - ring.hidden_depth_mm
    record = {
        "position": 1,
        "row": 1,
        "column": 1,
        "species": "reference",
        "variety": variety_name,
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
    return [Placed(1, vertices + [0.0, 0.0, centre_z], triangles, record)]


def grain_holder(grain: np.ndarray, fixture: FixtureConfig, n_around: int = 64) -> Mesh:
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


def ring_holder(ring: SphereConfig, n_around: int = 256) -> Mesh:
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
) -> Mesh:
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


def plate(lo: np.ndarray, hi: np.ndarray) -> Mesh:
    """The stage plate over the box from `lo` to `hi` (its x, y), at z = 0."""
    corners = np.array(
        [[lo[0], lo[1], 0.0], [hi[0], lo[1], 0.0], [hi[0], hi[1], 0.0], [lo[0], hi[1], 0.0]]
    )
    return corners, np.array([[0, 1, 2], [0, 2, 3]])


def field_of_view(placed: list[Placed], margin_mm: float) -> tuple[np.ndarray, np.ndarray]:
    """The scanned box: the objects' extent plus a margin around them on the plate."""
    allv = np.concatenate([p.vertices for p in placed])
    lo = np.r_[allv[:, :2].min(axis=0) - margin_mm, 0.0]
    hi = np.r_[allv[:, :2].max(axis=0) + margin_mm, allv[:, 2].max()]
    return lo, hi
