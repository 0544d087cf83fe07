"""A rice tiller built from its trait values, with the named landmarks the traits are defined on.

The geometry is made so that the paper's definitions (cereal3d.tiller.landmarks.traits_from_landmarks)
applied to its landmarks give back the trait values it was built from: internodes are straight
between nodes (bends happen at nodes, so the stem polyline through the nodes is the stem), each
blade is straight for its first few cm (so the three-point collar angle is the blade's angle) and
the blade and panicle lengths are solved so that their straight base-to-tip distances are the
traits. Everything is built upright (stem base at the origin, +z up), then hung panicle-down from
the clamp by `hang`.

Organs (surface names): "stem" (internodes, swollen darker nodes), "<leaf>_sheath", "<leaf>_blade"
for leaf in flag_leaf (at node_1), leaf2 (node_2), leaf3 (node_3), and "panicle" (rachis, primary
branches and dough-stage spikelets).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace

import numpy as np
import open3d as o3d
from scipy.optimize import brentq

from cereal3d.tiller.landmarks import ANGLE_TRAITS, LEAVES, Landmarks
from cereal3d.simulate.scene import Surface, tube, vertex_colours

MM_PER_CM = 10.0
#: Distance (mm) from the collar of the landmark that gives the blade's direction and of the one on
#: the stem (at most a quarter of a short internode); both lie on straight parts of blade and stem.
ANGLE_ARM_MM = 25.0

# Colours of a living, dough-stage rice tiller (linear RGB albedo): weak texture, as real ones.
STEM_RGB = np.array([0.36, 0.50, 0.20])
NODE_RGB = np.array([0.30, 0.28, 0.12])
SHEATH_RGB = np.array([0.42, 0.56, 0.24])
BLADE_RGB = np.array([0.24, 0.44, 0.14])
BLADE_TIP_RGB = np.array([0.55, 0.52, 0.22])
PANICLE_RGB = np.array([0.66, 0.62, 0.28])
RACHIS_RGB = np.array([0.50, 0.55, 0.25])


@dataclass(frozen=True)
class TillerShape:
    """Shape settings that are not traits (config demo.capture.tiller); ranges are drawn per tiller."""

    n_nodes: int
    internode_decay: float  # each internode below the first is this fraction of the one above
    stem_diameter_mm: tuple[float, float]  # at the base, at the panicle base
    node_swelling: float  # node radius / stem radius
    node_bend_deg: float  # largest bend at a node
    sheath_fraction: tuple[float, float]  # sheath length / internode above its node
    blade_width_mm: tuple[float, float]  # flag leaf, widest; lower leaves are 10% wider each
    lower_leaf_length_ratio: tuple[float, float]  # leaf2 and leaf3 blade length / flag leaf length
    blade_straight_mm: float  # straight first part of every blade
    blade_droop_deg: tuple[
        float, float
    ]  # total sag of the blade after its straight part (towards gravity)
    blade_twist_deg: tuple[float, float]
    panicle_curvature_deg: tuple[float, float]
    primary_branches: tuple[int, int]
    spikelets_per_branch: tuple[int, int]
    spikelet_size_mm: tuple[float, float, float]  # length, width, thickness


@dataclass(frozen=True)
class LeafParams:
    node: int  # the node the sheath grows from (1 = node below the panicle)
    sheath_fraction: float
    blade_length_mm: float  # straight collar-to-tip distance
    blade_width_mm: float
    angle_deg: float  # blade to stem at the collar
    azimuth_deg: float  # direction of the blade around the stem
    droop_deg: float
    twist_deg: float


@dataclass(frozen=True)
class TillerParams:
    """Every number the geometry is built from (mm, degrees)."""

    internode_lengths_mm: tuple[float, ...]  # from the panicle down: first internode, ..., lowest
    bend_deg: tuple[float, ...]  # bend at node_1 .. node_N
    bend_azimuth_deg: tuple[float, ...]
    stem_diameter_mm: tuple[float, float]
    node_swelling: float
    leaves: dict[str, LeafParams]
    panicle_length_mm: float
    panicle_curvature_deg: float
    primary_branches: int
    spikelets_per_branch: int
    spikelet_size_mm: tuple[float, float, float]
    blade_straight_mm: float
    seed: int  # for the small organ-level jitter (branch angles, colour noise)

    @property
    def stem_length_mm(self) -> float:
        return float(sum(self.internode_lengths_mm))


@dataclass(frozen=True, eq=False)
class Tiller:
    surfaces: tuple[Surface, ...]
    landmarks: Landmarks
    params: TillerParams


def draw_tiller_params(
    traits: Mapping[str, float], shape: TillerShape, rng: np.random.Generator
) -> TillerParams:
    """Tiller parameters with the given trait values (cm, degrees) and the rest drawn from `shape`."""
    first = traits["first_internode_length_cm"] * MM_PER_CM
    stem = traits["stem_length_cm"] * MM_PER_CM
    rest = stem - first
    if rest < 10.0 * shape.n_nodes:
        raise ValueError(
            f"stem_length_cm {traits['stem_length_cm']} leaves {rest:.0f} mm below the first "
            f"internode for {shape.n_nodes} internodes; check the trait table"
        )
    weights = shape.internode_decay ** np.arange(shape.n_nodes)
    lengths = (first, *(rest * weights / weights.sum()))

    def u(pair: tuple[float, float]) -> float:
        """One draw from a (low, high) range of the shape settings."""
        return float(rng.uniform(*pair))

    flag_length = traits["flag_leaf_length_cm"] * MM_PER_CM
    width = u(shape.blade_width_mm)
    leaves = {}
    side = float(rng.choice([0.0, 180.0]))
    for k, leaf in enumerate(LEAVES):
        ratio = 1.0 if k == 0 else u(shape.lower_leaf_length_ratio)
        leaves[leaf] = LeafParams(
            node=k + 1,
            sheath_fraction=u(shape.sheath_fraction),
            blade_length_mm=flag_length * ratio,
            blade_width_mm=width * 1.1**k,
            angle_deg=float(traits[ANGLE_TRAITS[leaf]]),
            azimuth_deg=(side + 180.0 * k + rng.uniform(-15, 15)) % 360.0,
            droop_deg=u(shape.blade_droop_deg),
            twist_deg=u(shape.blade_twist_deg),
        )
    n = shape.n_nodes
    return TillerParams(
        internode_lengths_mm=tuple(float(x) for x in lengths),
        bend_deg=tuple(float(x) for x in rng.uniform(0.3, 1.0, n) * shape.node_bend_deg),
        bend_azimuth_deg=tuple(float(x) for x in rng.uniform(0, 360, n)),
        stem_diameter_mm=shape.stem_diameter_mm,
        node_swelling=shape.node_swelling,
        leaves=leaves,
        panicle_length_mm=traits["panicle_length_cm"] * MM_PER_CM,
        panicle_curvature_deg=u(shape.panicle_curvature_deg),
        primary_branches=int(
            rng.integers(shape.primary_branches[0], shape.primary_branches[1] + 1)
        ),
        spikelets_per_branch=int(
            rng.integers(shape.spikelets_per_branch[0], shape.spikelets_per_branch[1] + 1)
        ),
        spikelet_size_mm=shape.spikelet_size_mm,
        blade_straight_mm=shape.blade_straight_mm,
        seed=int(rng.integers(0, 2**31)),
    )


# ---------------------------------------------------------------- curves


def _rotate(vectors: np.ndarray, axis: np.ndarray, angle_rad: float) -> np.ndarray:
    """Rodrigues rotation of vectors (... x 3) about a unit axis."""
    axis = axis / np.linalg.norm(axis)
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    return (
        vectors * c
        + np.cross(axis, vectors) * s
        + np.outer(vectors @ axis, axis).reshape(vectors.shape) * (1 - c)
    )


def bent_curve(
    start: np.ndarray,
    direction: np.ndarray,
    bend_towards: np.ndarray,
    pieces: list[tuple[float, float]],
    step_mm: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Points and unit tangents of a planar curve of pieces (length mm, turn deg) of constant curvature.

    The curve starts at `start` along `direction` and turns towards `bend_towards` (a vector
    orthogonal to `direction`).
    """
    d = direction / np.linalg.norm(direction)
    axis = np.cross(d, bend_towards)
    axis /= np.linalg.norm(axis)
    points, tangents = [np.asarray(start, float)], [d]
    for length, turn_deg in pieces:
        n = max(1, int(np.ceil(length / step_mm)))
        ds, dturn = length / n, np.radians(turn_deg) / n
        for _ in range(n):
            mid = _rotate(tangents[-1], axis, dturn / 2)
            points.append(points[-1] + ds * mid)
            tangents.append(_rotate(tangents[-1], axis, dturn))
    return np.array(points), np.array(tangents)


def _solve_length(chord_of: Callable[[float], float], target_mm: float) -> float:
    """The free length for which a curve's straight base-to-tip distance is `target_mm`."""
    return float(brentq(lambda L: chord_of(L) - target_mm, 1e-3, 10.0 * target_mm, xtol=1e-6))


def _perpendicular(v: np.ndarray) -> np.ndarray:
    p = np.cross(v, [1.0, 0.0, 0.0] if abs(v[0]) < 0.9 else [0.0, 1.0, 0.0])
    return p / np.linalg.norm(p)


# ---------------------------------------------------------------- organs


def build_tiller(params: TillerParams) -> Tiller:
    """The upright tiller (stem base at the origin, +z up) and its landmarks."""
    rng = np.random.default_rng(params.seed)
    nodes_up, directions = _stem_axis(params)
    landmarks: Landmarks = {"stem_base": nodes_up[0]}
    n = len(params.internode_lengths_mm) - 1
    for k in range(1, n + 1):
        landmarks[f"node_{k}"] = nodes_up[n + 1 - k]
    landmarks["panicle_base"] = nodes_up[-1]
    surfaces = [_stem_surface(params, nodes_up, rng)]
    for leaf, lp in params.leaves.items():
        sheath, blade, marks = _leaf(params, lp, nodes_up, directions, rng)
        surfaces += [replace(sheath, name=f"{leaf}_sheath"), replace(blade, name=f"{leaf}_blade")]
        landmarks.update({f"{leaf}_{part}": xyz for part, xyz in marks.items()})
    panicle, tip = _panicle(params, nodes_up[-1], directions[-1], rng)
    surfaces.append(panicle)
    landmarks["panicle_tip"] = tip
    return Tiller(tuple(surfaces), landmarks, params)


def _stem_axis(params: TillerParams) -> tuple[np.ndarray, np.ndarray]:
    """Stem base, nodes from the base up, panicle base (N+2 x 3); and each internode's direction."""
    lengths = params.internode_lengths_mm[::-1]  # from the base up
    bends = params.bend_deg[::-1]
    azimuths = params.bend_azimuth_deg[::-1]
    points, dirs = [np.zeros(3)], []
    d = np.array([0.0, 0.0, 1.0])
    for i, length in enumerate(lengths):
        if i > 0:  # bend at the node below this internode
            a = np.radians(azimuths[i - 1])
            axis = np.cross(d, [np.cos(a), np.sin(a), 0.0])
            d = _rotate(d, axis / np.linalg.norm(axis), np.radians(bends[i - 1]))
        dirs.append(d)
        points.append(points[-1] + length * d)
    return np.array(points), np.array(dirs)


def _stem_radius(
    params: TillerParams, s: np.ndarray, node_s: np.ndarray, total: float
) -> np.ndarray:
    base, top = (d / 2 for d in params.stem_diameter_mm)
    r = base + (top - base) * s / total
    bump = (
        np.exp(-0.5 * ((s[:, None] - node_s[None, :]) / 2.0) ** 2).max(axis=1)
        if len(node_s)
        else 0 * s
    )
    return r * (1.0 + (params.node_swelling - 1.0) * bump)


def _stem_surface(
    params: TillerParams, axis_points: np.ndarray, rng: np.random.Generator
) -> Surface:
    seg = np.linalg.norm(np.diff(axis_points, axis=0), axis=1)
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    node_s = cum[1:-1]
    s = np.unique(
        np.concatenate(
            [np.arange(0, cum[-1], 6.0), cum, *(ns + np.arange(-8.0, 8.01, 1.0) for ns in node_s)]
        )
    )
    s = s[(s >= 0) & (s <= cum[-1])]
    idx = np.clip(np.searchsorted(cum, s, side="right") - 1, 0, len(seg) - 1)
    frac = (s - cum[idx]) / seg[idx]
    centre = axis_points[idx] + frac[:, None] * (axis_points[idx + 1] - axis_points[idx])
    radius = _stem_radius(params, s, node_s, cum[-1])
    segments = 16
    vertices, triangles = tube(centre, radius, segments)
    band = np.exp(-0.5 * ((s[:, None] - node_s[None, :]) / 2.5) ** 2).max(axis=1)[:, None]
    ring_rgb = (1 - band) * STEM_RGB + band * NODE_RGB
    ring_rgb *= 1.0 + 0.04 * _smooth_noise(rng, len(s), 12)[:, None]
    rgb = np.repeat(ring_rgb, segments, axis=0)
    rgb *= 1.0 + 0.03 * rng.standard_normal((len(rgb), 1))
    rgb = np.concatenate([rgb, ring_rgb[[0, -1]]])
    return Surface("stem", vertices, triangles, vertex_colours(rgb, triangles))


def _smooth_noise(rng: np.random.Generator, n: int, width: int) -> np.ndarray:
    """Low-frequency noise of unit scale along n samples (weak, realistic colour variation)."""
    raw = rng.standard_normal(n + 4 * width)
    kernel = np.exp(-0.5 * (np.arange(-2 * width, 2 * width + 1) / width) ** 2)
    smooth = np.convolve(raw, kernel / kernel.sum(), mode="same")[2 * width : 2 * width + n]
    return smooth / max(smooth.std(), 1e-9)


def _leaf(
    params: TillerParams,
    lp: LeafParams,
    axis_points: np.ndarray,
    dirs: np.ndarray,
    rng: np.random.Generator,
) -> tuple[Surface, Surface, dict[str, np.ndarray]]:
    """Sheath and blade of one leaf, and its collar / blade / stem / tip landmarks."""
    n = len(axis_points) - 2
    node_index = n + 1 - lp.node  # index into axis_points (base = 0)
    d = dirs[node_index]  # direction of the internode above the node
    internode = np.linalg.norm(axis_points[node_index + 1] - axis_points[node_index])
    arm = min(ANGLE_ARM_MM, 0.25 * internode)
    sheath_len = min(lp.sheath_fraction * internode, internode - 2 * arm)
    r_stem = params.stem_diameter_mm[0] / 2
    r_sheath = r_stem * (1.0 + 0.6 * (params.node_swelling - 1.0)) + 0.4
    ref = (
        np.array([1.0, 0.0, 0.0]) - d[0] * d
    )  # azimuth 0 points along +x: leaves spread in the x-z plane
    radial = _rotate(ref / np.linalg.norm(ref), d, np.radians(lp.azimuth_deg))
    tangential = np.cross(d, radial)
    s = np.linspace(0.0, sheath_len, max(2, int(sheath_len / 6.0)))
    sheath_axis = axis_points[node_index] + np.outer(s, d)
    taper = np.clip((sheath_len - s) / 15.0, 0.0, 1.0)  # closes onto the stem at the collar
    sheath_r = r_stem + (r_sheath - r_stem) * (0.4 + 0.6 * taper)
    sv, st = tube(sheath_axis, sheath_r, 14)
    srgb = np.repeat(
        SHEATH_RGB[None, :] * (1 + 0.04 * _smooth_noise(rng, len(s), 8))[:, None], 14, axis=0
    )
    srgb = np.concatenate([srgb, srgb[[0, -1]]])
    sheath = Surface("sheath", sv, st, vertex_colours(srgb, st))

    collar = axis_points[node_index] + sheath_len * d + radial * sheath_r[-1]
    blade_dir = np.cos(np.radians(lp.angle_deg)) * d + np.sin(np.radians(lp.angle_deg)) * radial
    # Beyond its straight part the blade sags with gravity; the tiller hangs panicle-down, so
    # gravity pulls towards the panicle end of the stem (+d in the upright frame).
    droop_towards = d - np.dot(d, blade_dir) * blade_dir
    if np.linalg.norm(droop_towards) < 1e-6:
        droop_towards = radial
    straight = params.blade_straight_mm

    def midline(rest_mm: float) -> tuple[np.ndarray, np.ndarray]:
        return bent_curve(
            collar, blade_dir, droop_towards, [(straight, 0.0), (rest_mm, lp.droop_deg)], 4.0
        )

    rest = _solve_length(lambda L: np.linalg.norm(midline(L)[0][-1] - collar), lp.blade_length_mm)
    points, tangents = midline(rest)
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))])
    u = arc / arc[-1]
    width = lp.blade_width_mm * (1 - u**2.5) ** 0.8 * (0.6 + 0.4 * np.clip(u / 0.15, 0, 1)) + 0.3
    side0 = tangential
    across = np.linspace(-1.0, 1.0, 7)
    rows, colours = [], []
    for i, (p, t) in enumerate(zip(points, tangents)):
        side = side0 - np.dot(side0, t) * t
        side /= np.linalg.norm(side)
        side = _rotate(side, t, np.radians(lp.twist_deg) * u[i])
        normal = np.cross(t, side)
        rows.append(
            p
            + np.outer(across * width[i] / 2, side)
            + np.outer(0.12 * width[i] * across**2, normal)
        )
        base_rgb = (1 - u[i] ** 3) * BLADE_RGB + u[i] ** 3 * BLADE_TIP_RGB
        vein = 1.0 + 0.06 * (np.abs(across) < 0.2) + 0.015 * np.cos(across * 9.0)
        colours.append(base_rgb[None, :] * vein[:, None])
    bv = np.concatenate(rows)
    m, k = len(points), len(across)
    i, j = np.meshgrid(np.arange(m - 1), np.arange(k - 1), indexing="ij")
    a = i * k + j
    bt = np.concatenate(
        [
            np.stack([a, a + 1, a + k + 1], -1).reshape(-1, 3),
            np.stack([a, a + k + 1, a + k], -1).reshape(-1, 3),
        ]
    )
    brgb = np.concatenate(colours) * (1 + 0.03 * np.repeat(_smooth_noise(rng, m, 10), k))[:, None]
    blade = Surface("blade", bv, bt, vertex_colours(brgb, bt))
    marks = {
        "collar": collar,
        "blade": collar + arm * blade_dir,
        "stem": collar + arm * d,
        "tip": points[-1],
    }
    return sheath, blade, marks


def _panicle(
    params: TillerParams, base: np.ndarray, d: np.ndarray, rng: np.random.Generator
) -> tuple[Surface, np.ndarray]:
    """Rachis, primary branches and spikelets; the tip is the apex of the last spikelet."""
    length_sp, width_sp, thick_sp = params.spikelet_size_mm
    bend = _perpendicular(d)

    def rachis(arc_mm: float) -> tuple[np.ndarray, np.ndarray]:
        return bent_curve(
            base, d, bend, [(arc_mm, params.panicle_curvature_deg), (length_sp, 0.0)], 4.0
        )

    arc = _solve_length(lambda L: np.linalg.norm(rachis(L)[0][-1] - base), params.panicle_length_mm)
    points, tangents = rachis(arc)
    tip = points[-1]
    n_rachis = (
        int(np.ceil(arc / 4.0)) + 1
    )  # points of the rachis proper (without the apical spikelet)
    parts_v, parts_t, parts_rgb = [], [], []

    def add(vertices: np.ndarray, triangles: np.ndarray, rgb: np.ndarray) -> None:
        offset = sum(len(v) for v in parts_v)
        parts_v.append(vertices)
        parts_t.append(triangles + offset)
        parts_rgb.append(np.broadcast_to(rgb, (len(vertices), 3)))

    rv, rt = tube(points[:n_rachis], np.linspace(1.0, 0.5, n_rachis), 8)
    add(rv, rt, RACHIS_RGB)
    unit = o3d.geometry.TriangleMesh.create_sphere(1.0, 6)
    sphere_v, sphere_t = np.asarray(unit.vertices), np.asarray(unit.triangles)

    def spikelet(centre: np.ndarray, axis: np.ndarray) -> None:
        a = axis / np.linalg.norm(axis)
        b = _perpendicular(a)
        c = np.cross(a, b)
        frame = np.stack([a * length_sp / 2, b * width_sp / 2, c * thick_sp / 2])
        shade = PANICLE_RGB * (1 + 0.05 * rng.standard_normal())
        add(centre + sphere_v @ frame, sphere_t, shade)

    spikelet(tip - tangents[-1] * length_sp / 2, tangents[-1])
    cum = np.concatenate(
        [[0.0], np.cumsum(np.linalg.norm(np.diff(points[:n_rachis], axis=0), axis=1))]
    )
    golden = np.radians(137.5)
    for b in range(params.primary_branches):
        f = 0.05 + 0.8 * b / max(1, params.primary_branches - 1)
        at = int(np.searchsorted(cum, f * cum[-1]))
        at = min(at, n_rachis - 1)
        t = tangents[at]
        out = _rotate(_perpendicular(t), t, golden * b + rng.uniform(-0.3, 0.3))
        angle = np.radians(rng.uniform(20, 35))
        bdir = np.cos(angle) * t + np.sin(angle) * out
        blen = params.panicle_length_mm * (0.45 - 0.3 * f) * rng.uniform(0.85, 1.1)
        bpts, btan = bent_curve(
            points[at], bdir, -out + np.dot(out, bdir) * bdir, [(blen, -15.0)], 4.0
        )
        bv, bt = tube(bpts, 0.45, 6)
        add(bv, bt, RACHIS_RGB)
        bcum = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(bpts, axis=0), axis=1))])
        for k in range(params.spikelets_per_branch):
            g = 0.2 + 0.8 * (k + 0.5) / params.spikelets_per_branch
            j = min(int(np.searchsorted(bcum, g * bcum[-1])), len(bpts) - 1)
            side = _rotate(_perpendicular(btan[j]), btan[j], np.pi * k + rng.uniform(-0.4, 0.4))
            axis = btan[j] * np.cos(0.35) + side * np.sin(0.35)
            spikelet(bpts[j] + side * (width_sp / 2 + 0.4) + axis * length_sp / 2, axis)
    vertices, triangles = np.concatenate(parts_v), np.concatenate(parts_t)
    rgb = np.concatenate(parts_rgb)
    return Surface("panicle", vertices, triangles, vertex_colours(rgb, triangles)), tip


# ---------------------------------------------------------------- hanging in the capture rig


def hanging_pose(stem_base_mm: np.ndarray, azimuth_deg: float) -> tuple[np.ndarray, np.ndarray]:
    """Rotation and translation that hang an upright tiller panicle-down from its stem base.

    The tiller is turned upside down (180 deg about x), spun by `azimuth_deg` about the vertical,
    and its base put at `stem_base_mm`.
    """
    flip = np.diag([1.0, -1.0, -1.0])
    a = np.radians(azimuth_deg)
    spin = np.array([[np.cos(a), -np.sin(a), 0.0], [np.sin(a), np.cos(a), 0.0], [0.0, 0.0, 1.0]])
    return spin @ flip, np.asarray(stem_base_mm, float)


def transformed(tiller: Tiller, rotation: np.ndarray, translation: np.ndarray) -> Tiller:
    """The tiller moved rigidly: x' = rotation x + translation (surfaces and landmarks)."""
    surfaces = tuple(
        replace(s, vertices=s.vertices @ rotation.T + translation) for s in tiller.surfaces
    )
    landmarks = {k: rotation @ v + translation for k, v in tiller.landmarks.items()}
    return Tiller(surfaces, landmarks, tiller.params)


def tiller_mesh(tiller: Tiller) -> o3d.geometry.TriangleMesh:
    """All organs as one vertex-coloured mesh (for truth/tiller_mesh.ply)."""
    mesh = o3d.geometry.TriangleMesh()
    for surface in tiller.surfaces:
        mesh += surface.to_legacy_mesh()
    return mesh
