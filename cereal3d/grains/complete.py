"""A grain's closed surface from its visible points, the part hidden in its fixture completed.

The surface is a star-shaped radial function about the grain's centre, taken in the grain's
normalised frame (coordinates divided by its approximate half-extents, so that the grain is about a
unit sphere and every direction carries a similar share of points; a linear map keeps a star-shaped
surface star-shaped). Each vertex of a latitude-longitude grid of directions gets its radius from a
local quadratic fit of the radii of its nearest points in direction, refitted once without points
beyond 3 robust SDs: robust to stray points, and local enough to keep dents and a wheat crease (a
convex hull would bridge them and over-estimate S and V). The fit is quadratic because in the
normalised frame a grain's sections are flatter than the unit circle: the radius has a minimum
across the middle of each broad face, and a linear fit there returns the neighbourhood's mean,
outside the surface (w and h came out ~0.7 % wide on noise-free scans). A quadratic fit is unbiased
there but noisier, so away from the tips it takes `_WIDE` times `fit_neighbours` points; at a tip
(a blunt cap meeting steep sides, not a quadric over a wide neighbourhood) it keeps
`fit_neighbours`. A vertex counts as seen only when its points surround it (else its fit is an
extrapolation; a thin grain's tip is such a case, with few points near the axis in direction).

The grain stands upright with its bottom hidden below the stage (in its fixture) and just above it
(its holder's, see support.py). The grain's axis is fitted first (grains stand a few degrees off
vertical). Its hidden part is the mirror image of its top about a plane across the axis: the grid
is symmetric about its equator, so a hidden vertex (below the support, or unseen in the lower half)
is its mirror vertex reflected, about the plane halfway between the surface's top and the bottom
tip (so that the mirrored top lands on the bottom tip). The bottom tip lies `fixture_depth_mm`
below the support when the sheet gives the depth, and else where a fitted profile (Profile) of the
visible part places it (flagged bottom_extrapolated). With the depth known, the profile also
fits a taper (one end fuller, as a maize kernel's crown), and the mirrored vertices are drawn in
or out by the taper's ratio between their height and the height they mirror.
Vertices seen neither directly nor through their mirror are filled from their grid neighbours;
the radii are then Taubin-smoothed over the grid (`smooth_passes`): the scanner's noise left in
each vertex's fit would otherwise widen the extents (the largest of many noisy vertices) and
roughen the surface (more area).
"""

from __future__ import annotations

import dataclasses

import numpy as np
from scipy.optimize import least_squares
from scipy.spatial import cKDTree

from cereal3d.grains.params import GrainParams

#: Neighbours farther than this (radians, in the normalised frame) do not inform a vertex.
_MAX_ANGLE = 0.35
#: A vertex is seen when its neighbours surround it: their mean offset from it (in the tangent
#: plane) is below this share of their RMS offset; else its fit would be an extrapolation.
_SURROUNDED = 0.5
#: Away from the tips a vertex's quadratic fit takes this many times `fit_neighbours` points: the
#: scanner's noise left in each vertex widens the extents (the largest of many vertices along a
#: blunt grain's long, flat sides and tip cap), and more points per fit leave less of it.
_WIDE = 3.0
#: A vertex whose direction lies this close (normalised height) above the cut counts as hidden.
_CUT_MARGIN = 0.02
#: Vertices whose direction is this close to the axis (cosine) lie on a tip: a blunt cap meeting
#: steep sides, which a quadratic fits only over the nearest `fit_neighbours` points.
_TIP_CAP = 0.9
#: Height of the slices whose median distance from the axis gives the grain's profile (mm).
_SLICE_MM = 0.2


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


def complete_grain(points: np.ndarray, support_mm: float, fixture_depth_mm: float | None,
                   params: GrainParams) -> GrainSurface:
    """The closed surface of one upright grain from its points in the stage frame (z = 0: plane),
    standing in a support whose top is at `support_mm` (0: the plate)."""
    directions, triangles = sphere_grid(params.mesh_azimuth, params.mesh_polar)
    mirror = mirror_index(params.mesh_azimuth, params.mesh_polar)
    cut = support_mm + params.above_plane_mm
    base, axes = grain_frame(points, cut)
    local = (points - base) @ axes.T  # z along the grain's axis, 0 where it leaves its support
    half_xy = 0.5 * (np.percentile(local[:, :2], 99.5, axis=0) - np.percentile(local[:, :2], 0.5, axis=0))
    bottom = None if fixture_depth_mm is None else -params.above_plane_mm - fixture_depth_mm
    profile = fit_profile(local, 0.0, bottom)
    half = np.array([*half_xy, profile.half_length_mm])
    radius, seen = _radial_fit(local - [0.0, 0.0, profile.centre_mm], half, directions, params.fit_neighbours)
    heights = directions[:, 2] * half[2] + profile.centre_mm
    hidden = (heights < _CUT_MARGIN * half[2]) | (~seen & (directions[:, 2] < 0))
    radius = _fill_unseen(radius, seen | hidden, params.mesh_azimuth, params.mesh_polar)
    radius = _smooth(radius, params.mesh_azimuth, params.mesh_polar, params.smooth_passes)
    vertices = directions * radius[:, None] * half + [0.0, 0.0, profile.centre_mm]
    mid_height = 0.5 * (vertices[~hidden, 2].max() + profile.centre_mm - profile.half_length_mm)
    source = vertices[mirror[hidden]]
    vertices[hidden] = profile.tapered(mirrored(source, mid_height), source[:, 2])
    coverage = float(seen[~hidden].mean()) if (~hidden).any() else 0.0
    world = vertices @ axes + base
    return GrainSurface(world, triangles, coverage, float(world[:, 2].min()), fixture_depth_mm is None)


def grain_frame(points: np.ndarray, cut_mm: float) -> tuple[np.ndarray, np.ndarray]:
    """Base point (where the axis leaves the support) and axes (rows x, y, z; z up the grain).

    The axis is the line through the centroids of horizontal slices over the well-seen middle of
    the visible part (from a quarter above the cut to a tenth below the top): grains stand a few
    degrees off vertical, and the hidden part is mirrored about a plane across the axis.
    """
    z = points[:, 2]
    top = float(np.percentile(z, 99.9))
    edges = np.linspace(cut_mm + 0.25 * (top - cut_mm), top - 0.1 * (top - cut_mm), 9)
    which = np.digitize(z, edges) - 1
    rows = [(points[which == k].mean(axis=0), (which == k).sum()) for k in range(len(edges) - 1)
            if (which == k).sum() >= 10]
    if len(rows) >= 3:
        centroids = np.array([c for c, _ in rows])
        slope_x, x0 = np.polyfit(centroids[:, 2], centroids[:, 0], 1)
        slope_y, y0 = np.polyfit(centroids[:, 2], centroids[:, 1], 1)
    else:
        (x0, y0), slope_x, slope_y = points[:, :2].mean(axis=0), 0.0, 0.0
    axis = np.array([slope_x, slope_y, 1.0]) / np.linalg.norm([slope_x, slope_y, 1.0])
    base = np.array([x0 + slope_x * cut_mm, y0 + slope_y * cut_mm, cut_mm])
    across = (points - base) - np.outer((points - base) @ axis, axis)
    _, vectors = np.linalg.eigh(np.cov(across.T))
    x_axis = vectors[:, 2] - (vectors[:, 2] @ axis) * axis
    x_axis /= np.linalg.norm(x_axis)
    return base, np.stack([x_axis, np.cross(axis, x_axis), axis])


@dataclasses.dataclass(frozen=True)
class Profile:
    """The grain's size along its axis: r(z) = R (1 - u^2)^(p/2) (1 + t u), with
    u = (z - centre) / half_length.

    Sections of rice, wheat and maize grains scale roughly so from tip to tip (a blunt tip for p
    below 1), which lets the visible part place the hidden tip. Without the tip's place the taper
    t is 0: it trades off against the hidden tip's place and made the fit unstable on the visible
    80-90 % of a grain; with the fixture depth fixing the tip, the taper is well determined.
    """

    centre_mm: float
    half_length_mm: float
    exponent: float
    taper: float  # t in the factor (1 + t u): one end fuller; 0 unless the bottom tip is known

    def size(self, z: np.ndarray) -> np.ndarray:
        u = self._u(z)
        return (1 - u**2) ** (self.exponent / 2) * (1 + self.taper * u)

    def tapered(self, vertices: np.ndarray, from_heights_mm: np.ndarray) -> np.ndarray:
        """Mirrored vertices (grain frame) with their distance from the axis scaled from the size at
        the height they were mirrored from to the size at their own height."""
        scale = (1 + self.taper * self._u(vertices[:, 2])) / (1 + self.taper * self._u(from_heights_mm))
        return np.column_stack([vertices[:, :2] * scale[:, None], vertices[:, 2]])

    def _u(self, z: np.ndarray) -> np.ndarray:
        return np.clip((z - self.centre_mm) / self.half_length_mm, -1.0, 1.0)


def mirrored(vertices: np.ndarray, mid_height_mm: float) -> np.ndarray:
    """Points (grain frame) reflected about the plane across the axis at `mid_height_mm`."""
    return np.column_stack([vertices[:, :2], 2 * mid_height_mm - vertices[:, 2]])


def fit_profile(local: np.ndarray, cut_mm: float, bottom_mm: float | None) -> Profile:
    """The grain's profile (see Profile) from the median distance of its points from its axis in
    slices along it; the bottom tip fixed at `bottom_mm` when the fixture depth is known."""
    z, distance = local[:, 2], np.linalg.norm(local[:, :2], axis=1)
    top = float(np.percentile(z, 99.9))
    edges = np.arange(cut_mm, top + _SLICE_MM, _SLICE_MM)
    which = np.digitize(z, edges) - 1
    slices = [(np.median(z[which == k]), np.median(distance[which == k]))
              for k in range(len(edges) - 1) if (which == k).sum() >= 8]
    centres, sizes = np.asarray(slices).T

    def unpack(x: np.ndarray) -> tuple[float, Profile]:
        radius, bottom, tip, exponent, taper = x
        if bottom_mm is None:
            taper = 0.0
        else:
            bottom = bottom_mm
        return radius, Profile(0.5 * (tip + bottom), 0.5 * (tip - bottom), exponent, taper)

    def residual(x: np.ndarray) -> np.ndarray:
        radius, profile = unpack(x)
        return radius * profile.size(centres) - sizes

    start = [float(sizes.max()), cut_mm - 0.15 * (top - cut_mm), top, 0.6, 0.0]
    lower = [0.0, cut_mm - (top - cut_mm), top - 1.0, 0.1, -0.8]
    upper = [np.inf, cut_mm, top + 1.0, 2.0, 0.8]
    fit = least_squares(residual, start, bounds=(lower, upper), loss="soft_l1", f_scale=0.05)
    return unpack(fit.x)[1]


def _radial_fit(points: np.ndarray, half: np.ndarray, directions: np.ndarray,
                k: int) -> tuple[np.ndarray, np.ndarray]:
    """Radius (normalised) of each grid direction by a robust local quadratic fit; and whether seen."""
    q = points / half
    rho = np.linalg.norm(q, axis=1)
    unit = q / rho[:, None]
    k = min(k, len(points))
    wide = min(int(_WIDE * k), len(points))
    angle_chord, index = cKDTree(unit).query(directions, k=wide)
    # Tangent coordinates of each neighbour's direction about the vertex's direction.
    e1 = np.cross(directions, np.where(np.abs(directions[:, 2:3]) < 0.9, [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]))
    e1 /= np.linalg.norm(e1, axis=1, keepdims=True)
    e2 = np.cross(directions, e1)
    offsets = unit[index] - directions[:, None, :]
    a, b = (offsets @ e1[:, :, None])[..., 0], (offsets @ e2[:, :, None])[..., 0]
    spread = np.sqrt(np.mean(a[:, :k] ** 2 + b[:, :k] ** 2, axis=1))
    lopsided = np.hypot(a[:, :k].mean(axis=1), b[:, :k].mean(axis=1)) > _SURROUNDED * spread
    seen = (angle_chord[:, 0] < 2 * np.sin(_MAX_ANGLE / 2)) & ~lopsided
    design = np.stack([np.ones(index.shape), a, b, a * a, a * b, b * b], axis=-1)
    values = rho[index]
    reach = np.ones(index.shape)
    reach[np.abs(directions[:, 2]) >= _TIP_CAP, k:] = 0.0
    middle = (reach.sum(axis=1).astype(int) - 1) // 2
    weights = reach
    for _ in range(2):
        coef = _weighted_lstsq(design, values, weights)
        residual = values - (design @ coef[..., None])[..., 0]
        ranked = np.sort(np.where(reach > 0, np.abs(residual), np.inf), axis=1)
        scale = 1.4826 * ranked[np.arange(len(ranked)), middle][:, None]
        weights = reach * (np.abs(residual) <= 3 * scale + 1e-9)
    return coef[:, 0], seen


def _weighted_lstsq(design: np.ndarray, values: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """Per-vertex weighted least squares, design (v, k, c), values and weights (v, k)."""
    wd = design * weights[..., None]
    normal = wd.transpose(0, 2, 1) @ design + 1e-9 * np.eye(design.shape[2])
    rhs = (wd * values[..., None]).sum(axis=1)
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


def _smooth(radius: np.ndarray, n_azimuth: int, n_polar: int, passes: int) -> np.ndarray:
    """Taubin smoothing of the ring radii over their 4 grid neighbours (no shrinkage of the whole)."""
    grid = radius[2:].reshape(n_polar - 1, n_azimuth).copy()
    for _ in range(passes):
        for weight in (0.5, -0.53):
            padded = np.vstack([grid[:1], grid, grid[-1:]])
            mean = 0.25 * (padded[:-2] + padded[2:] + np.roll(grid, 1, axis=1) + np.roll(grid, -1, axis=1))
            grid = grid + weight * (mean - grid)
    return np.concatenate([radius[:2], grid.ravel()])
