"""A grain's closed surface from its visible points, the part hidden in its fixture completed.

The surface is a star-shaped radial function about the grain's centre, taken in the grain's
normalised frame (coordinates divided by its approximate half-extents, so that the grain is about a
unit sphere and every direction carries a similar share of points; a linear map keeps a star-shaped
surface star-shaped). Each vertex of a latitude-longitude grid of directions gets its radius from a
local linear fit of the radii of its `fit_neighbours` nearest points in direction, refitted once
without points beyond 3 robust SDs: unbiased on a sloping surface, robust to stray points, and
local enough to keep dents and a wheat crease (a convex hull would bridge them and over-estimate S
and V).

The grain stands upright with its bottom hidden below the stage (in its fixture) and just above it
(the points within `above_plane_mm` of the plane are the stage's). Its hidden part is the mirror
image of its top about the mid-height plane: the grid is symmetric about its equator, so a hidden
vertex takes the radius of its mirror vertex. With the fixture depth known, the bottom is at
-fixture_depth_mm and the mid-height is halfway between it and the fitted top (two passes: the top
from the first); without it, the mid-height is taken where the visible horizontal section is widest
(flagged bottom_extrapolated). Vertices seen neither directly nor through their mirror are filled
from their grid neighbours.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from scipy.spatial import cKDTree

from cereal3d.grains.params import GrainParams

#: Neighbours farther than this (radians, in the normalised frame) do not inform a vertex.
_MAX_ANGLE = 0.35
#: A vertex whose direction lies this close (normalised height) above the cut counts as hidden.
_CUT_MARGIN = 0.02


@dataclasses.dataclass(frozen=True)
class GrainSurface:
    """A closed, outward-oriented triangle mesh in the stage frame (mm) and how it was made."""

    vertices_mm: np.ndarray
    triangles: np.ndarray
    coverage: float  # share of the visible part's vertices informed by points
    bottom_mm: float  # height of the bottom tip (below the plane when hidden in a fixture)
    bottom_extrapolated: bool  # no fixture depth given: the bottom placed by the widest section


def sphere_grid(n_azimuth: int, n_polar: int) -> tuple[np.ndarray, np.ndarray]:
    """Unit directions (rows: the two poles, then rings from the top down) and outward triangles.

    Ring i (0..n_polar-2) sits at polar angle (i + 1) pi / n_polar, so ring i and ring
    n_polar-2-i mirror each other about the equator.
    """
    polar = np.arange(1, n_polar) * np.pi / n_polar
    azimuth = np.arange(n_azimuth) * 2 * np.pi / n_azimuth
    p, a = np.meshgrid(polar, azimuth, indexing="ij")
    rings = np.stack([np.sin(p) * np.cos(a), np.sin(p) * np.sin(a), np.cos(p)], axis=-1).reshape(-1, 3)
    directions = np.vstack([[0.0, 0.0, 1.0], [0.0, 0.0, -1.0], rings])
    ring = lambda i, j: 2 + i * n_azimuth + (j % n_azimuth)  # noqa: E731 (index of a ring vertex)
    j = np.arange(n_azimuth)
    faces = [np.stack([np.zeros(n_azimuth, int), ring(0, j), ring(0, j + 1)], axis=1),
             np.stack([np.ones(n_azimuth, int), ring(n_polar - 2, j + 1), ring(n_polar - 2, j)], axis=1)]
    for i in range(n_polar - 2):
        faces.append(np.stack([ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)], axis=1))
        faces.append(np.stack([ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)], axis=1))
    return directions, np.vstack(faces)


def mirror_index(n_azimuth: int, n_polar: int) -> np.ndarray:
    """For each grid vertex, the index of its mirror image about the equator."""
    rings = np.arange((n_polar - 1) * n_azimuth).reshape(n_polar - 1, n_azimuth)[::-1].ravel() + 2
    return np.concatenate([[1, 0], rings])


def complete_grain(points: np.ndarray, fixture_depth_mm: float | None, params: GrainParams) -> GrainSurface:
    """The closed surface of one upright grain from its points in the stage frame (z = 0: plane)."""
    directions, triangles = sphere_grid(params.mesh_azimuth, params.mesh_polar)
    mirror = mirror_index(params.mesh_azimuth, params.mesh_polar)
    centre_xy, axes_xy = _horizontal_frame(points)
    local = np.column_stack([(points[:, :2] - centre_xy) @ axes_xy.T, points[:, 2]])
    half_xy = 0.5 * (np.percentile(local[:, :2], 99.5, axis=0) - np.percentile(local[:, :2], 0.5, axis=0))
    top = float(np.percentile(local[:, 2], 99.9))
    cut = params.above_plane_mm
    extrapolated = fixture_depth_mm is None
    bottom = -fixture_depth_mm if fixture_depth_mm is not None else cut - 0.5 * (top - cut)
    for _ in range(2):
        half = np.array([*half_xy, 0.5 * (top - bottom)])
        centre_z = 0.5 * (top + bottom)
        radius, seen = _radial_fit(local - [0.0, 0.0, centre_z], half, directions, params.fit_neighbours)
        hidden = directions[:, 2] * half[2] + centre_z < cut + _CUT_MARGIN * half[2]
        radius, seen = np.where(hidden, radius[mirror], radius), np.where(hidden, seen[mirror], seen)
        radius = _fill_unseen(radius, seen, params.mesh_azimuth, params.mesh_polar)
        vertices = directions * radius[:, None] * half + [0.0, 0.0, centre_z]
        top = float(vertices[:, 2].max())
        if extrapolated:
            bottom = 2 * _widest_height(vertices, ~hidden & seen, params) - top
    coverage = float(seen[~hidden].mean()) if (~hidden).any() else 0.0
    world = np.column_stack([vertices[:, :2] @ axes_xy + centre_xy, vertices[:, 2]])
    return GrainSurface(world, triangles, coverage, float(vertices[:, 2].min()), extrapolated)


def _horizontal_frame(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Centre and principal axes (rows) of the grain's footprint seen from above."""
    centre = points[:, :2].mean(axis=0)
    _, vectors = np.linalg.eigh(np.cov((points[:, :2] - centre).T))
    axes = vectors[:, ::-1].T
    if np.linalg.det(axes) < 0:
        axes[1] *= -1
    return centre, axes


def _radial_fit(points: np.ndarray, half: np.ndarray, directions: np.ndarray,
                k: int) -> tuple[np.ndarray, np.ndarray]:
    """Radius (normalised) of each grid direction by a robust local linear fit; and whether seen."""
    q = points / half
    rho = np.linalg.norm(q, axis=1)
    unit = q / rho[:, None]
    k = min(k, len(points))
    angle_chord, index = cKDTree(unit).query(directions, k=k)
    seen = angle_chord[:, min(k - 1, k // 2)] < 2 * np.sin(_MAX_ANGLE / 2)
    # Tangent coordinates of each neighbour's direction about the vertex's direction.
    e1 = np.cross(directions, np.where(np.abs(directions[:, 2:3]) < 0.9, [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]))
    e1 /= np.linalg.norm(e1, axis=1, keepdims=True)
    e2 = np.cross(directions, e1)
    offsets = unit[index] - directions[:, None, :]
    design = np.stack([np.ones(index.shape), np.einsum("vkd,vd->vk", offsets, e1),
                       np.einsum("vkd,vd->vk", offsets, e2)], axis=-1)
    values = rho[index]
    weights = np.ones(index.shape)
    for _ in range(2):
        coef = _weighted_lstsq(design, values, weights)
        residual = values - np.einsum("vkc,vc->vk", design, coef)
        scale = 1.4826 * np.median(np.abs(residual), axis=1, keepdims=True) + 1e-9
        weights = (np.abs(residual) <= 3 * scale).astype(float)
    return coef[:, 0], seen


def _weighted_lstsq(design: np.ndarray, values: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """Per-vertex weighted least squares, design (v, k, c), values and weights (v, k)."""
    wd = design * weights[..., None]
    normal = np.einsum("vkc,vkd->vcd", wd, design) + 1e-9 * np.eye(design.shape[2])
    rhs = np.einsum("vkc,vk->vc", wd, values)
    return np.linalg.solve(normal, rhs[..., None])[..., 0]


def _fill_unseen(radius: np.ndarray, seen: np.ndarray, n_azimuth: int, n_polar: int) -> np.ndarray:
    """Radii of unseen vertices as the mean of their seen (or already filled) ring neighbours."""
    grid = radius[2:].reshape(n_polar - 1, n_azimuth).copy()
    known = seen[2:].reshape(n_polar - 1, n_azimuth).copy()
    poles = radius[:2].copy()
    if not known.any():
        return np.ones_like(radius)
    while not known.all():
        total, count = np.zeros_like(grid), np.zeros_like(grid)
        for shift_ring, shift_az in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            moved = np.roll(np.where(known, grid, 0.0), (shift_ring, shift_az), axis=(0, 1))
            moved_known = np.roll(known, (shift_ring, shift_az), axis=(0, 1))
            if shift_ring:  # no wrap from the last ring to the first
                edge = 0 if shift_ring > 0 else -1
                moved[edge], moved_known[edge] = 0.0, False
            total += moved
            count += moved_known
        grow = ~known & (count > 0)
        grid[grow] = total[grow] / count[grow]
        known |= grow
    for pole, ring in ((0, 0), (1, -1)):
        if not seen[pole]:
            poles[pole] = grid[ring].mean()
    return np.concatenate([poles, grid.ravel()])


def _widest_height(vertices: np.ndarray, usable: np.ndarray, params: GrainParams) -> float:
    """Height of the ring whose horizontal section (shoelace area) is largest among usable rings."""
    rings = vertices[2:].reshape(params.mesh_polar - 1, params.mesh_azimuth, 3)
    ok = usable[2:].reshape(params.mesh_polar - 1, params.mesh_azimuth).all(axis=1)
    x, y = rings[..., 0], rings[..., 1]
    area = 0.5 * np.abs(np.sum(x * np.roll(y, -1, axis=1) - np.roll(x, -1, axis=1) * y, axis=1))
    area[~ok] = -1.0
    return float(rings[np.argmax(area), :, 2].mean())
