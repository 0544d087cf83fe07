"""Hand-built tiller scenes with known landmarks, sampled like a multi-view-stereo cloud.

Tests and the bench need clouds whose answers are known exactly and which look like what the
reconstruction chain delivers: a thickened, noisy, holed point sampling of the tiller surface in
front of a marker wall, with the clamp and T-frame pole, stray points and an arbitrary rigid frame.
Nothing on the processing path uses this module.

Plant frame: the stem base at the origin, the stem along +z towards the panicle. Scene frame (mm):
the wall is the plane z = 0 facing +z, y is up, and the tiller hangs panicle-down from a clamp at
the origin-above, `distance_to_wall_mm` in front of the wall.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from cereal3d.landmarks import Landmarks

ORGAN_COLOURS: dict[str, tuple[int, int, int]] = {
    "stem": (96, 150, 70),
    "node": (55, 85, 40),
    "sheath": (110, 160, 80),
    "blade": (80, 140, 60),
    "panicle": (200, 180, 95),
    "support": (90, 90, 95),
}


#: Half length and half width of a spikelet (a prolate ellipsoid).
SPIKELET_RADII_MM = (3.5, 1.5)


@dataclass(frozen=True)
class LeafSpec:
    """One leaf: its sheath from its node up to the collar, then its blade."""

    sheath_mm: float
    blade_mm: float
    width_mm: float
    angle_deg: float
    azimuth_deg: float
    droop_deg_per_100mm: float = 8.0
    twist_deg: float = 30.0


@dataclass(frozen=True)
class TillerSpec:
    """A tiller in the plant frame: internodes from the base up, the top one is the peduncle."""

    internodes_mm: tuple[float, ...] = (70.0, 110.0, 150.0, 190.0, 300.0)
    bends_deg: tuple[float, ...] = (0.0, 3.0, -4.0, 3.0, -2.0)
    stem_radius_mm: float = 2.2
    node_radius_mm: float = 3.0
    sheath_radius_mm: float = 3.0
    leaves: tuple[LeafSpec, ...] = (
        LeafSpec(sheath_mm=200.0, blade_mm=290.0, width_mm=16.0, angle_deg=25.0, azimuth_deg=0.0),
        LeafSpec(sheath_mm=160.0, blade_mm=380.0, width_mm=13.0, angle_deg=35.0, azimuth_deg=140.0),
        LeafSpec(sheath_mm=120.0, blade_mm=400.0, width_mm=12.0, angle_deg=45.0, azimuth_deg=250.0),
    )
    panicle_mm: float = 210.0
    n_branches: int = 10
    branch_angle_deg: float = 22.0
    angle_arm_mm: float = 20.0


@dataclass(frozen=True)
class CloudNoise:
    """How far the sampled cloud departs from the surface, as MVS output does."""

    density_per_mm2: float = 0.8
    wall_density_per_mm2: float = 0.02
    noise_mm: float = 0.3
    thickening_mm: float = 1.0
    n_holes: int = 12
    hole_radius_mm: float = 4.0
    outlier_fraction: float = 0.01
    colour_noise: float = 12.0


@dataclass(frozen=True)
class SceneSpec:
    tiller: TillerSpec = field(default_factory=TillerSpec)
    noise: CloudNoise = field(default_factory=CloudNoise)
    distance_to_wall_mm: float = 200.0
    wall: bool = True
    support: bool = True
    rigid_transform: bool = True


@dataclass(frozen=True)
class SyntheticScene:
    points_mm: np.ndarray
    colors: np.ndarray  # uint8 RGB
    organ: np.ndarray  # organ name per point ("wall", "outlier", ...)
    landmarks: Landmarks


# ---------------------------------------------------------------------------------- primitives


def _frame(direction: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors perpendicular to `direction` and to each other."""
    d = direction / np.linalg.norm(direction)
    helper = np.array([1.0, 0.0, 0.0]) if abs(d[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(d, helper)
    u /= np.linalg.norm(u)
    return u, np.cross(d, u)


def _tube(rng: np.random.Generator, centre: np.ndarray, radius: np.ndarray, density: float) -> np.ndarray:
    """Points on a tube of varying radius around a polyline (M x 3, radius M)."""
    seg = np.diff(centre, axis=0)
    seg_len = np.linalg.norm(seg, axis=1)
    area = 2 * np.pi * 0.5 * (radius[1:] + radius[:-1]) * seg_len
    n = rng.poisson(area * density)
    idx = np.repeat(np.arange(len(seg)), n)
    t = rng.random(len(idx))
    theta = rng.random(len(idx)) * 2 * np.pi
    out = np.empty((len(idx), 3))
    for i in np.unique(idx):
        sel = idx == i
        u, v = _frame(seg[i])
        r = radius[i] + t[sel] * (radius[i + 1] - radius[i])
        base = centre[i] + t[sel, None] * seg[i]
        out[sel] = base + r[:, None] * (np.cos(theta[sel])[:, None] * u + np.sin(theta[sel])[:, None] * v)
    return out


def _ribbon(rng: np.random.Generator, centre: np.ndarray, across: np.ndarray, half_width: np.ndarray,
            density: float) -> np.ndarray:
    """Points on a ribbon: a centreline, a unit across-direction and a half width per vertex."""
    seg_len = np.linalg.norm(np.diff(centre, axis=0), axis=1)
    area = (half_width[1:] + half_width[:-1]) * seg_len
    n = rng.poisson(area * density)
    idx = np.repeat(np.arange(len(seg_len)), n)
    t = rng.random(len(idx))[:, None]
    c = centre[idx] + t * (centre[idx + 1] - centre[idx])
    a = across[idx] + t * (across[idx + 1] - across[idx])
    w = half_width[idx] + t[:, 0] * (half_width[idx + 1] - half_width[idx])
    return c + a * (w * (2 * rng.random(len(idx)) - 1))[:, None]


def _ellipsoids(rng: np.random.Generator, centres: np.ndarray, axes: np.ndarray, radii: tuple[float, float],
                density: float) -> np.ndarray:
    """Points on prolate ellipsoids (spikelets) with long axis `axes[i]`."""
    a, b = radii
    area = 4 * np.pi * ((2 * (a * b) ** 1.6 + b**3.2) / 3) ** (1 / 1.6)
    chunks = []
    for c, ax in zip(centres, axes):
        m = rng.poisson(area * density)
        d = rng.normal(size=(m, 3))
        d /= np.linalg.norm(d, axis=1, keepdims=True)
        u, v = _frame(ax)
        w = ax / np.linalg.norm(ax)
        chunks.append(c + d[:, :1] * a * w + d[:, 1:2] * b * u + d[:, 2:3] * b * v)
    return np.concatenate(chunks) if chunks else np.empty((0, 3))


def _rotation(axis: np.ndarray, angle_rad: float) -> np.ndarray:
    k = axis / np.linalg.norm(axis)
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(angle_rad) * kx + (1 - np.cos(angle_rad)) * kx @ kx


def _arc_polyline(start: np.ndarray, direction: np.ndarray, bend_axis: np.ndarray, length: float,
                  curvature_deg_per_mm: float, step: float = 2.0) -> np.ndarray:
    """A planar curve from `start`, turning about `bend_axis` at a constant rate."""
    n = max(2, int(np.ceil(length / step)) + 1)
    s = np.linspace(0.0, length, n)
    pts = [start]
    d = direction / np.linalg.norm(direction)
    for i in range(1, n):
        rot = _rotation(bend_axis, np.radians(curvature_deg_per_mm * (s[i] - s[i - 1])))
        d = rot @ d
        pts.append(pts[-1] + d * (s[i] - s[i - 1]))
    return np.array(pts)


# ---------------------------------------------------------------------------------- the tiller


@dataclass(frozen=True)
class _Part:
    points: np.ndarray
    organ: str


def _stem_axis(spec: TillerSpec) -> tuple[np.ndarray, list[np.ndarray]]:
    """Node positions from the base up (base, node_N .. node_1, panicle_base) and internode directions."""
    pts = [np.zeros(3)]
    dirs = []
    d = np.array([0.0, 0.0, 1.0])
    for length, bend in zip(spec.internodes_mm, spec.bends_deg):
        d = _rotation(np.array([1.0, 0.3, 0.0]), np.radians(bend)) @ d
        dirs.append(d)
        pts.append(pts[-1] + d * length)
    return np.array(pts), dirs


def _point_on_axis(axis_pts: np.ndarray, start_index: int, distance: float) -> np.ndarray:
    """The point `distance` along the stem polyline from vertex `start_index` (towards the panicle)."""
    remaining = distance
    for i in range(start_index, len(axis_pts) - 1):
        seg = axis_pts[i + 1] - axis_pts[i]
        length = np.linalg.norm(seg)
        if remaining <= length:
            return axis_pts[i] + seg * remaining / length
        remaining -= length
    return axis_pts[-1]


def _axis_direction_at(axis_pts: np.ndarray, start_index: int, distance: float) -> np.ndarray:
    remaining = distance
    for i in range(start_index, len(axis_pts) - 1):
        seg = axis_pts[i + 1] - axis_pts[i]
        length = np.linalg.norm(seg)
        if remaining <= length:
            return seg / length
        remaining -= length
    return (axis_pts[-1] - axis_pts[-2]) / np.linalg.norm(axis_pts[-1] - axis_pts[-2])


def _densify(polyline: np.ndarray, step: float = 2.0) -> np.ndarray:
    out = [polyline[0]]
    for a, b in zip(polyline[:-1], polyline[1:]):
        n = max(1, int(np.ceil(np.linalg.norm(b - a) / step)))
        out.extend(a + (b - a) * t for t in np.linspace(0, 1, n + 1)[1:])
    return np.array(out)


def tiller_parts(rng: np.random.Generator, spec: TillerSpec, density: float) -> tuple[list[_Part], Landmarks]:
    """Surface samples of each organ of the tiller, and its landmarks, in the plant frame."""
    axis_pts, dirs = _stem_axis(spec)
    n_nodes = len(spec.internodes_mm) - 1
    landmarks: Landmarks = {"stem_base": axis_pts[0].copy()}
    for k in range(1, n_nodes + 1):
        landmarks[f"node_{k}"] = axis_pts[n_nodes + 1 - k].copy()
    landmarks["panicle_base"] = axis_pts[-1].copy()
    parts: list[_Part] = []
    stem_line = _densify(axis_pts)
    parts.append(_Part(_tube(rng, stem_line, np.full(len(stem_line), spec.stem_radius_mm), density), "stem"))
    for k in range(1, n_nodes + 1):
        c = landmarks[f"node_{k}"]
        d = dirs[n_nodes - k]
        ring = np.array([c - d * 2.0, c, c + d * 2.0])
        parts.append(_Part(_tube(rng, ring, np.array([spec.stem_radius_mm, spec.node_radius_mm,
                                                       spec.stem_radius_mm]), density), "node"))
    for number, leaf in enumerate(spec.leaves, start=1):
        name = "flag_leaf" if number == 1 else f"leaf{number}"
        node_index = n_nodes + 1 - number
        sheath_line = np.array([_point_on_axis(axis_pts, node_index, s)
                                for s in np.linspace(2.5, leaf.sheath_mm, 40)])
        parts.append(_Part(_tube(rng, sheath_line, np.full(40, spec.sheath_radius_mm), density), "sheath"))
        up = _axis_direction_at(axis_pts, node_index, leaf.sheath_mm)
        u, v = _frame(up)
        az = np.radians(leaf.azimuth_deg)
        radial = np.cos(az) * u + np.sin(az) * v
        # The blade leaves from the sheath's surface, as on a plant (and in cereal3d.simulate.tiller):
        # its line meets the stem's axis a sheath radius over tan(angle) below the collar.
        collar = _point_on_axis(axis_pts, node_index, leaf.sheath_mm) + radial * spec.sheath_radius_mm
        bend_axis = np.cross(up, radial)
        blade_dir = _rotation(bend_axis, np.radians(leaf.angle_deg)) @ up
        centre = _arc_polyline(collar, blade_dir, bend_axis, leaf.blade_mm, leaf.droop_deg_per_100mm / 100.0)
        s = np.linspace(0, 1, len(centre))
        tangent = np.gradient(centre, axis=0)
        tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
        across = np.array([_rotation(t, np.radians(leaf.twist_deg) * si) @ bend_axis
                           for t, si in zip(tangent, s)])
        half = 0.5 * leaf.width_mm * np.clip(np.minimum(s / 0.04, (1 - s) / 0.35), 0, 1) ** 0.7
        half = np.maximum(half, 0.8)
        half[-1] = 0.3
        parts.append(_Part(_ribbon(rng, centre, across, half, density), "blade"))
        arm = spec.angle_arm_mm
        landmarks[f"{name}_collar"] = collar
        landmarks[f"{name}_blade"] = centre[int(round(arm / (leaf.blade_mm / (len(centre) - 1))))]
        landmarks[f"{name}_stem"] = collar + arm * up
        landmarks[f"{name}_tip"] = centre[-1]
    parts.extend(_panicle(rng, spec, axis_pts[-1], dirs[-1], density, landmarks))
    return [_hide_stem_in_sheaths(part, axis_pts, spec) for part in parts], landmarks


def _hide_stem_in_sheaths(part: _Part, axis_pts: np.ndarray, spec: TillerSpec) -> _Part:
    """Drop the stem (and node) surface wrapped by a sheath: no camera sees it."""
    if part.organ not in ("stem", "node"):
        return part
    from cereal3d.tiller.polyline import arc_length, project_on_polyline

    s, _ = project_on_polyline(axis_pts, part.points)
    node_s = arc_length(axis_pts)
    n_nodes = len(spec.internodes_mm) - 1
    hidden = np.zeros(len(s), bool)
    for number, leaf in enumerate(spec.leaves, start=1):
        start = node_s[n_nodes + 1 - number]
        hidden |= (s > start + 2.5) & (s < start + leaf.sheath_mm)
    return _Part(part.points[~hidden], part.organ)


def _panicle(rng: np.random.Generator, spec: TillerSpec, base: np.ndarray, direction: np.ndarray,
             density: float, landmarks: Landmarks) -> list[_Part]:
    """A dough-stage panicle: a rachis, primary branches along it, spikelets on both, and an apical
    spikelet whose apex is the tip (as in cereal3d.simulate.tiller; a bare rachis end, 1 mm thick,
    left the hand-built panicles about 3 % short)."""
    u, v = _frame(direction)
    rachis = _arc_polyline(base, direction, u, spec.panicle_mm, 0.02)
    landmarks["panicle_tip"] = rachis[-1].copy()
    pieces = [_tube(rng, rachis, np.full(len(rachis), 1.0), density)]
    spikelet_centres, spikelet_axes = [], []
    golden = np.radians(137.5)
    for i in range(spec.n_branches):
        frac = 0.68 * i / max(1, spec.n_branches - 1)
        start_idx = int(frac * (len(rachis) - 1))
        start = rachis[start_idx]
        length = spec.panicle_mm * (0.45 - 0.3 * i / max(1, spec.n_branches - 1))
        az = golden * i
        radial = np.cos(az) * u + np.sin(az) * v
        bend = np.cross(direction, radial)
        bdir = _rotation(bend, np.radians(spec.branch_angle_deg)) @ direction
        branch = _arc_polyline(start, bdir, bend, length, -spec.branch_angle_deg / length * 0.8)
        pieces.append(_tube(rng, branch, np.full(len(branch), 0.6), density))
        for j in range(len(branch) // 4, len(branch), 4):
            spikelet_centres.append(branch[j] + radial * 2.0)
            spikelet_axes.append(branch[min(j + 1, len(branch) - 1)] - branch[j - 1])
    for j in range(len(rachis) * 2 // 3, len(rachis) - 2, 4):
        spikelet_centres.append(rachis[j] + u * 2.0)
        spikelet_axes.append(rachis[j + 1] - rachis[j - 1])
    apical_axis = (rachis[-1] - rachis[-2]) / np.linalg.norm(rachis[-1] - rachis[-2])
    spikelet_centres.append(rachis[-1] - apical_axis * SPIKELET_RADII_MM[0])
    spikelet_axes.append(apical_axis)
    pieces.append(_ellipsoids(rng, np.array(spikelet_centres), np.array(spikelet_axes), SPIKELET_RADII_MM, density))
    return [_Part(np.concatenate(pieces), "panicle")]


# ---------------------------------------------------------------------------------- the scene


def _support_parts(rng: np.random.Generator, clamp_centre: np.ndarray, density: float) -> list[_Part]:
    """The clamp (a box above the stem base) and the T-frame pole beside the tiller."""
    pieces = []
    half = np.array([18.0, 20.0, 14.0])
    centre = clamp_centre + np.array([0.0, half[1], 0.0])
    for axis in range(3):
        for sign in (-1, 1):
            others = [a for a in range(3) if a != axis]
            area = 4 * half[others[0]] * half[others[1]]
            m = rng.poisson(area * density)
            p = np.empty((m, 3))
            p[:, axis] = sign * half[axis]
            for o in others:
                p[:, o] = (2 * rng.random(m) - 1) * half[o]
            pieces.append(p + centre)
    arm_y = centre[1] + half[1] + 10.0
    pole_x = clamp_centre[0] + 160.0
    bar = np.array([[clamp_centre[0], arm_y, clamp_centre[2]], [pole_x, arm_y, clamp_centre[2]]])
    pieces.append(_tube(rng, _densify(bar, 5.0), np.full(len(_densify(bar, 5.0)), 10.0), density * 0.5))
    pole = np.array([[pole_x, arm_y + 20.0, clamp_centre[2]], [pole_x, arm_y - 1300.0, clamp_centre[2]]])
    pole = _densify(pole, 5.0)
    pieces.append(_tube(rng, pole, np.full(len(pole), 12.0), density * 0.5))
    hanger = _densify(np.array([[clamp_centre[0], arm_y, clamp_centre[2]], centre + [0, half[1], 0]]), 2.0)
    pieces.append(_tube(rng, hanger, np.full(len(hanger), 4.0), density))
    return [_Part(np.concatenate(pieces), "support")]


def _wall(rng: np.random.Generator, density: float, extent_y: tuple[float, float]) -> tuple[np.ndarray, np.ndarray]:
    """The marker wall at z = 0: 200 mm squares of random bright colours."""
    x0, x1, y0, y1 = -500.0, 500.0, extent_y[0], extent_y[1]
    m = rng.poisson((x1 - x0) * (y1 - y0) * density)
    p = np.column_stack([x0 + (x1 - x0) * rng.random(m), y0 + (y1 - y0) * rng.random(m), np.zeros(m)])
    cell = (np.floor(p[:, 0] / 200.0) * 7 + np.floor(p[:, 1] / 200.0) * 13).astype(int)
    palette = rng.integers(30, 255, size=(64, 3))
    return p, palette[cell % 64].astype(float)


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    a, b, c, d = q
    return np.array([
        [a * a + b * b - c * c - d * d, 2 * (b * c - a * d), 2 * (b * d + a * c)],
        [2 * (b * c + a * d), a * a - b * b + c * c - d * d, 2 * (c * d - a * b)],
        [2 * (b * d - a * c), 2 * (c * d + a * b), a * a - b * b - c * c + d * d],
    ])


def hanging_pose(distance_to_wall_mm: float) -> tuple[np.ndarray, np.ndarray]:
    """Rotation and translation from the plant frame to the scene (stem base up, panicle down)."""
    rotation = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])  # plant +z -> scene -y
    return rotation, np.array([0.0, 0.0, distance_to_wall_mm])


def thicken(rng: np.random.Generator, points: np.ndarray, noise: CloudNoise) -> np.ndarray:
    """MVS-like error: Gaussian noise plus a uniform thickening of the surface."""
    jitter = rng.normal(scale=noise.noise_mm, size=points.shape)
    direction = rng.normal(size=points.shape)
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    return points + jitter + direction * (noise.thickening_mm * (rng.random(len(points)) - 0.5))[:, None]


def make_scene(rng: np.random.Generator, spec: SceneSpec = SceneSpec()) -> SyntheticScene:
    """A full scene: tiller (+ optional wall, clamp and pole), noise, holes, outliers, rigid frame."""
    noise = spec.noise
    parts, landmarks = tiller_parts(rng, spec.tiller, noise.density_per_mm2)
    rotation, translation = hanging_pose(spec.distance_to_wall_mm)
    pts, cols, organ = [], [], []
    for part in parts:
        p = part.points @ rotation.T + translation
        pts.append(p)
        cols.append(np.tile(ORGAN_COLOURS[part.organ], (len(p), 1)).astype(float))
        organ.append(np.full(len(p), part.organ, dtype=object))
    tiller = np.concatenate(pts)
    keep = np.ones(len(tiller), bool)
    for centre in tiller[rng.choice(len(tiller), noise.n_holes, replace=False)]:
        keep &= np.linalg.norm(tiller - centre, axis=1) > noise.hole_radius_mm
    points, colors, organs = tiller[keep], np.concatenate(cols)[keep], np.concatenate(organ)[keep]
    landmarks = {k: v @ rotation.T + translation for k, v in landmarks.items()}
    extra_p, extra_c, extra_o = [], [], []
    if spec.support:
        for part in _support_parts(rng, landmarks["stem_base"], noise.density_per_mm2):
            extra_p.append(part.points)
            extra_c.append(np.tile(ORGAN_COLOURS["support"], (len(part.points), 1)).astype(float))
            extra_o.append(np.full(len(part.points), "support", dtype=object))
    if spec.wall:
        low = points[:, 1].min() - 150.0
        wall_p, wall_c = _wall(rng, noise.wall_density_per_mm2, (low, 250.0))
        extra_p.append(wall_p)
        extra_c.append(wall_c)
        extra_o.append(np.full(len(wall_p), "wall", dtype=object))
    if extra_p:
        points = np.concatenate([points, *extra_p])
        colors = np.concatenate([colors, *extra_c])
        organs = np.concatenate([organs, *extra_o])
    points = thicken(rng, points, noise)
    n_out = int(noise.outlier_fraction * len(points))
    lo, hi = points.min(axis=0), points.max(axis=0)
    outliers = lo + (hi - lo) * rng.random((n_out, 3))
    points = np.concatenate([points, outliers])
    colors = np.concatenate([colors, rng.integers(0, 255, size=(n_out, 3))])
    organs = np.concatenate([organs, np.full(n_out, "outlier", dtype=object)])
    colors = np.clip(colors + rng.normal(scale=noise.colour_noise, size=colors.shape), 0, 255).astype(np.uint8)
    if spec.rigid_transform:
        rot = random_rotation(rng)
        shift = rng.uniform(-500, 500, size=3)
        points = points @ rot.T + shift
        landmarks = {k: v @ rot.T + shift for k, v in landmarks.items()}
    order = rng.permutation(len(points))
    return SyntheticScene(points[order], colors[order], organs[order], landmarks)


# ---------------------------------------------------------------------------------- from the simulator


def sample_surfaces(rng: np.random.Generator, surfaces, density_per_mm2: dict[str, float] | float,
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Area-uniform points on simulator surfaces (cereal3d.simulate.scene.Surface), with their albedo.

    `density_per_mm2` is one density, or one per surface name (0 or missing leaves a surface out).
    Returns points (mm), RGB in [0, 1] and the surface name of each point.
    """
    from cereal3d.simulate.scene import SurfaceHits

    pts, cols, names = [], [], []
    for surface in surfaces:
        rho = density_per_mm2 if isinstance(density_per_mm2, float) else density_per_mm2.get(surface.name, 0.0)
        if rho <= 0 or len(surface.triangles) == 0:
            continue
        v = np.asarray(surface.vertices, float)[np.asarray(surface.triangles)]
        area = 0.5 * np.linalg.norm(np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0]), axis=1)
        n = rng.poisson(area * rho)
        tri = np.repeat(np.arange(len(area)), n)
        u, w = rng.random(len(tri)), rng.random(len(tri))
        flip = u + w > 1
        u[flip], w[flip] = 1 - u[flip], 1 - w[flip]
        p = v[tri, 0] * (1 - u - w)[:, None] + v[tri, 1] * u[:, None] + v[tri, 2] * w[:, None]
        hits = SurfaceHits(p, tri, np.column_stack([u, w]), np.full(len(tri), 0.5))
        pts.append(p)
        cols.append(np.clip(np.asarray(surface.colour(hits), float), 0, 1))
        names.append(np.full(len(p), surface.name, dtype=object))
    return np.concatenate(pts), np.concatenate(cols), np.concatenate(names)


def visible_from(points: np.ndarray, scene, centres: np.ndarray, min_views: int, tolerance_mm: float = 0.5
                 ) -> np.ndarray:
    """Points seen (first hit along the ray) from at least `min_views` of the camera centres, as
    multi-view stereo needs; hidden surfaces (the stem inside a sheath) are not reconstructed."""
    import open3d as o3d

    seen = np.zeros(len(points), int)
    for c in centres:
        d = points - c
        dist = np.linalg.norm(d, axis=1)
        rays = np.hstack([np.broadcast_to(c, points.shape), d / dist[:, None]]).astype(np.float32)
        t_hit = scene.raycasting.cast_rays(o3d.core.Tensor(rays))["t_hit"].numpy()
        seen += t_hit >= dist - tolerance_mm
    return seen >= min_views


def simulated_scene_cloud(rng: np.random.Generator, traits: dict[str, float], capture_cfg: dict,
                          noise: CloudNoise = CloudNoise(), n_views: int = 12) -> SyntheticScene:
    """An MVS-like cloud of a demo capture's scene (cereal3d.simulate): the tiller, wall, floor
    patch and T-frame sampled where cameras on a 180-degree arc see them, thickened, holed, with
    outliers and a random rigid transform; landmarks from the simulator."""
    from cereal3d.simulate.capture import CaptureConfig, build_capture_scene

    cs = build_capture_scene(traits, CaptureConfig.from_config(capture_cfg), rng)
    tiller_names = {s.name for s in cs.tiller.surfaces}
    density = {s.name: noise.density_per_mm2 for s in cs.scene.surfaces if s.name in tiller_names}
    density.update({"clamp": noise.density_per_mm2, "frame_bar": noise.density_per_mm2,
                    "frame_pole": noise.wall_density_per_mm2 * 10, "marker_wall": noise.wall_density_per_mm2,
                    "floor": noise.wall_density_per_mm2})
    pts, cols, names = sample_surfaces(rng, cs.scene.surfaces, density)
    marks = cs.tiller.landmarks
    top, tip = marks["stem_base"], marks["panicle_tip"]
    mid = 0.5 * (top + tip)
    radius = 1.2 * np.linalg.norm(top - tip)
    angles = np.linspace(-np.pi / 2, np.pi / 2, n_views)
    heights = mid[2] + np.linspace(-0.4, 0.4, n_views) * np.linalg.norm(top - tip)
    centres = np.column_stack([mid[0] + radius * np.sin(angles), cs.wall_distance_mm + radius * np.cos(angles), heights])
    keep = visible_from(pts, cs.scene, centres, 2)
    # the dense cloud covers the rig around the tiller, not the whole wall and floor
    box_lo = np.r_[np.minimum(top, tip)[0] - 400, -50.0, np.minimum(top, tip)[2] - 300]
    box_hi = np.r_[np.maximum(top, tip)[0] + 400, cs.wall_distance_mm + 400, np.maximum(top, tip)[2] + 300]
    keep &= np.all((pts >= box_lo) & (pts <= box_hi), axis=1)
    pts, cols, names = pts[keep], cols[keep], names[keep]
    is_tiller = np.isin(names, list(tiller_names))
    holes = np.ones(len(pts), bool)
    tiller_idx = np.flatnonzero(is_tiller)
    for centre in pts[rng.choice(tiller_idx, min(noise.n_holes, len(tiller_idx)), replace=False)]:
        holes &= np.linalg.norm(pts - centre, axis=1) > noise.hole_radius_mm
    pts, cols, names = pts[holes], cols[holes], names[holes]
    pts = thicken(rng, pts, noise)
    n_out = int(noise.outlier_fraction * len(pts))
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    pts = np.concatenate([pts, lo + (hi - lo) * rng.random((n_out, 3))])
    cols = np.concatenate([cols * 255, rng.integers(0, 255, size=(n_out, 3))])
    names = np.concatenate([names, np.full(n_out, "outlier", dtype=object)])
    cols = np.clip(cols + rng.normal(scale=noise.colour_noise, size=cols.shape), 0, 255).astype(np.uint8)
    rot, shift = random_rotation(rng), rng.uniform(-500, 500, size=3)
    pts = pts @ rot.T + shift
    landmarks = {k: rot @ np.asarray(v, float) + shift for k, v in marks.items()}
    order = rng.permutation(len(pts))
    return SyntheticScene(pts[order], cols[order], names[order], landmarks)
