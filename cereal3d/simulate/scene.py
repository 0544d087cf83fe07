"""Scenes for the renderer: triangle surfaces that each know their colour, plus the lighting.

A scene is a tuple of `Surface`s (vertices in mm, uint32-able triangles, and a colour function that
gives the albedo at ray hits) and a `Lighting`. Builders here make the pieces of a capture scene:
the wall with colourful 20 x 20 cm paper markers (the features SfM lives on), cylinders and tubes
(stems, poles), boxes (clamps) and the T-frame. Plant organs are built in `cereal3d.simulate.tiller`.

World frame: mm, z up; the marker wall is the plane y = 0 facing +y; things stand in front of it at
y > 0 and cameras look at it from larger y.

Example -- a thin cylinder in front of the marker wall, rendered with its z-depth::

    import numpy as np
    from cereal3d.simulate.camera import look_at
    from cereal3d.simulate.render import RenderOptions, render, sensor_image
    from cereal3d.simulate.scene import Scene, cylinder, marker_wall, uniform_colour

    rng = np.random.default_rng(0)
    wall = marker_wall(width_mm=1600, height_mm=1200, rng=rng)        # x in [-800, 800], z in [0, 1200]
    rod = cylinder([0, 200, 150], [0, 200, 1050], radius_mm=2.0,       # a 4 mm stem, 20 cm from the wall
                   colour=uniform_colour([0.36, 0.50, 0.22]), name="rod")
    scene = Scene((wall, rod))
    camera = look_at(centre=[100, 900, 600], target=[0, 200, 600], width=800, height=600, fx=600)
    out = render(scene, camera, RenderOptions(supersampling=3))
    rgb_uint8 = sensor_image(out.rgb, RenderOptions(supersampling=3), np.random.default_rng(1))
    out.depth_mm          # float32 z-depth per pixel centre, mm; 0 where the ray hits nothing
    out.surface_index     # int32 index into scene.surfaces per pixel centre; -1 where nothing
    scene.surface_names.index("rod")

`render` is deterministic; `sensor_image` adds the noise, so give it a seeded generator.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import cached_property

import cv2
import numpy as np
import open3d as o3d

#: Surface-plane y of the marker wall (mm); it faces +y.
WALL_Y_MM = 0.0


@dataclass(frozen=True, eq=False)
class SurfaceHits:
    """Ray hits on one surface: what a colour function may use."""

    points: np.ndarray  # N x 3 world points (mm)
    triangle_ids: np.ndarray  # N indices into the surface's triangles
    barycentric: np.ndarray  # N x 2 (u, v): point = (1-u-v) v0 + u v1 + v v2
    footprint_mm: np.ndarray  # N: size of one pixel on the surface (mm), for texture filtering


ColourFn = Callable[[SurfaceHits], np.ndarray]  # -> N x 3 albedo in [0, 1]


@dataclass(frozen=True, eq=False)
class Surface:
    """A triangle mesh (mm) with a colour function."""

    name: str
    vertices: np.ndarray
    triangles: np.ndarray
    colour: ColourFn

    def to_legacy_mesh(self, with_vertex_colours: bool = True) -> o3d.geometry.TriangleMesh:
        """The surface as an Open3D mesh, coloured by its albedo at the vertices (for PLY output)."""
        mesh = o3d.geometry.TriangleMesh(
            o3d.utility.Vector3dVector(np.asarray(self.vertices, float)),
            o3d.utility.Vector3iVector(np.asarray(self.triangles, np.int32)),
        )
        if with_vertex_colours and len(self.triangles):
            rgb = vertex_albedo(self)
            mesh.vertex_colors = o3d.utility.Vector3dVector(np.clip(rgb, 0.0, 1.0))
        return mesh


@dataclass(frozen=True)
class Lighting:
    """Ambient light plus one directional key light (towards the light), Lambertian surfaces."""

    ambient: float = 0.45
    key: float = 0.6
    key_direction: tuple[float, float, float] = (0.35, 0.8, 0.5)
    background_rgb: tuple[float, float, float] = (0.55, 0.55, 0.57)


@dataclass(frozen=True, eq=False)
class Scene:
    surfaces: tuple[Surface, ...]
    lighting: Lighting = field(default_factory=Lighting)

    @property
    def surface_names(self) -> list[str]:
        return [s.name for s in self.surfaces]

    @cached_property
    def raycasting(self) -> o3d.t.geometry.RaycastingScene:
        """The Open3D ray-casting scene; geometry id i is surface i."""
        rc = o3d.t.geometry.RaycastingScene()
        for index, surface in enumerate(self.surfaces):
            gid = rc.add_triangles(
                o3d.core.Tensor(np.ascontiguousarray(surface.vertices, np.float32)),
                o3d.core.Tensor(np.ascontiguousarray(surface.triangles, np.uint32)),
            )
            if gid != index:
                raise RuntimeError(
                    f"Open3D gave geometry id {gid} to surface {index} ({surface.name})"
                )
        return rc

    def subset(self, names: Sequence[str]) -> Scene:
        return Scene(tuple(s for s in self.surfaces if s.name in set(names)), self.lighting)


def vertex_albedo(surface: Surface) -> np.ndarray:
    """The surface's albedo evaluated at its vertices (V x 3)."""
    n = len(surface.vertices)
    first = np.full(n, -1, np.int64)
    corner = np.zeros(n, np.int64)
    for k in range(3):
        ids = surface.triangles[:, k]
        unset = first[ids] < 0
        first[ids[unset]] = np.nonzero(unset)[0]
        corner[ids[unset]] = k
    used = first >= 0
    bary = np.zeros((n, 2))
    bary[corner == 1, 0] = 1.0
    bary[corner == 2, 1] = 1.0
    rgb = np.zeros((n, 3))
    hits = SurfaceHits(surface.vertices[used], first[used], bary[used], np.full(used.sum(), 1.0))
    rgb[used] = surface.colour(hits)
    return rgb


# ---------------------------------------------------------------- colour functions


def uniform_colour(rgb: Sequence[float]) -> ColourFn:
    colour = np.asarray(rgb, float)

    def fn(hits: SurfaceHits) -> np.ndarray:
        return np.broadcast_to(colour, (len(hits.points), 3)).copy()

    return fn


def vertex_colours(vertex_rgb: np.ndarray, triangles: np.ndarray) -> ColourFn:
    """Albedo interpolated from per-vertex colours (V x 3) with the hits' barycentric coordinates."""
    vertex_rgb = np.asarray(vertex_rgb, float)
    triangles = np.asarray(triangles, np.int64)

    def fn(hits: SurfaceHits) -> np.ndarray:
        tri = triangles[hits.triangle_ids]
        u, v = hits.barycentric[:, :1], hits.barycentric[:, 1:]
        return (
            (1 - u - v) * vertex_rgb[tri[:, 0]]
            + u * vertex_rgb[tri[:, 1]]
            + v * vertex_rgb[tri[:, 2]]
        )

    return fn


@dataclass(frozen=True, eq=False)
class PlaneTexture:
    """An image mapped onto a plane, filtered by mip-mapping so far views do not alias.

    Texel (col, row) = ((p - origin) . u_axis, (p - origin) . v_axis) / mm_per_texel, where
    origin is the plane's top-left corner and u_axis / v_axis are unit vectors along the rows and
    down the columns.
    """

    pyramid: tuple[np.ndarray, ...]  # level 0 = full resolution, float32 RGB in [0, 1]
    origin: np.ndarray
    u_axis: np.ndarray
    v_axis: np.ndarray
    mm_per_texel: float

    def __call__(self, hits: SurfaceHits) -> np.ndarray:
        rel = hits.points.astype(np.float32) - self.origin.astype(np.float32)
        scale = np.float32(1.0 / self.mm_per_texel)
        col = rel @ (self.u_axis.astype(np.float32) * scale)
        row = rel @ (self.v_axis.astype(np.float32) * scale)
        level = np.log2(np.maximum(hits.footprint_mm.astype(np.float32) * scale, np.float32(1e-6)))
        np.clip(level, 0.0, len(self.pyramid) - 1.0, out=level)
        low = level.astype(np.int32)
        frac = (level - low)[:, None]
        out = np.empty((len(col), 3), np.float32)
        for lvl in range(int(low.min()), int(low.max()) + 1):
            sel = np.nonzero(low == lvl)[0]
            if not len(sel):
                continue
            a = self._sample(lvl, col[sel], row[sel])
            b = self._sample(min(lvl + 1, len(self.pyramid) - 1), col[sel], row[sel])
            out[sel] = a + frac[sel] * (b - a)
        return out

    def _sample(self, level: int, col: np.ndarray, row: np.ndarray) -> np.ndarray:
        """Bilinear lookup at texel coordinates of level 0, via cv2.remap on a 2D map."""
        scale = np.float32(2.0**-level)
        n = len(col)
        width = 1024
        rows = -(-n // width)
        mapx = np.zeros(rows * width, np.float32)
        mapy = np.zeros(rows * width, np.float32)
        mapx[:n] = (col + 0.5) * scale - 0.5
        mapy[:n] = (row + 0.5) * scale - 0.5
        out = cv2.remap(
            self.pyramid[level],
            mapx.reshape(rows, width),
            mapy.reshape(rows, width),
            interpolation=cv2.INTER_LINEAR,
            borderMode=cv2.BORDER_REFLECT,
        )
        return out.reshape(-1, 3)[:n]


def texture_pyramid(image: np.ndarray, levels: int) -> tuple[np.ndarray, ...]:
    img = image.astype(np.float32) / (255.0 if image.dtype == np.uint8 else 1.0)
    pyramid = [img]
    for _ in range(levels - 1):
        if min(pyramid[-1].shape[:2]) < 4:
            break
        pyramid.append(cv2.pyrDown(pyramid[-1]))
    return tuple(pyramid)


# ---------------------------------------------------------------- geometry builders


def quad(
    origin: Sequence[float], u_vec: Sequence[float], v_vec: Sequence[float]
) -> tuple[np.ndarray, np.ndarray]:
    """Vertices and triangles of the parallelogram origin + a u_vec + b v_vec, a, b in [0, 1]."""
    o, u, v = (np.asarray(x, float) for x in (origin, u_vec, v_vec))
    vertices = np.array([o, o + u, o + u + v, o + v])
    return vertices, np.array([[0, 1, 2], [0, 2, 3]])


def marker_pattern(rng: np.random.Generator, size_px: int, margin_px: int) -> np.ndarray:
    """One colourful printed-paper marker: random shapes of many colours at three scales.

    Shapes of several sizes give SIFT blobs at several scales; a white paper margin separates
    neighbouring markers as on a real wall.
    """
    img = np.zeros((size_px, size_px, 3), np.uint8)
    img[:] = _random_colour(rng)
    for count, (lo, hi) in ((8, (0.12, 0.35)), (30, (0.04, 0.12)), (70, (0.012, 0.04))):
        for _ in range(count):
            colour = tuple(int(c) for c in _random_colour(rng))
            centre = tuple(int(c) for c in rng.integers(0, size_px, 2))
            radius = max(2, int(rng.uniform(lo, hi) * size_px))
            kind = rng.integers(0, 4)
            if kind == 0:
                cv2.circle(img, centre, radius, colour, -1, cv2.LINE_AA)
            elif kind == 1:
                box = cv2.boxPoints(
                    (centre, (2 * radius, rng.uniform(0.4, 2.0) * radius), rng.uniform(0, 180))
                )
                cv2.fillPoly(img, [np.round(box).astype(np.int32)], colour, cv2.LINE_AA)
            elif kind == 2:
                angles = rng.uniform(0, 2 * np.pi, 3)
                pts = np.array(centre) + radius * np.stack([np.cos(angles), np.sin(angles)], 1)
                cv2.fillPoly(img, [np.round(pts).astype(np.int32)], colour, cv2.LINE_AA)
            else:
                end = np.array(centre) + rng.uniform(-2, 2, 2) * radius
                cv2.line(
                    img,
                    centre,
                    tuple(int(c) for c in end),
                    colour,
                    max(1, radius // 4),
                    cv2.LINE_AA,
                )
    img[:margin_px] = img[-margin_px:] = 250
    img[:, :margin_px] = img[:, -margin_px:] = 250
    return img


def _random_colour(rng: np.random.Generator) -> np.ndarray:
    """Saturated print colours, with some black and white."""
    if rng.random() < 0.15:
        return np.full(3, 20 if rng.random() < 0.5 else 240, np.uint8)
    hsv = np.array(
        [[[rng.integers(0, 180), rng.integers(140, 256), rng.integers(90, 256)]]], np.uint8
    )
    return cv2.cvtColor(hsv, cv2.COLOR_HSV2RGB)[0, 0]


def marker_wall(
    width_mm: float,
    height_mm: float,
    rng: np.random.Generator,
    marker_mm: float = 200.0,
    pitch_mm: float = 280.0,
    texels_per_marker: int = 256,
    margin_mm: float = 3.0,
    x0_mm: float | None = None,
    z0_mm: float = 0.0,
    wall_rgb: Sequence[float] = (0.86, 0.85, 0.81),
    name: str = "marker_wall",
) -> Surface:
    """A painted wall (plane y = 0, facing +y) with distinct colourful markers of `marker_mm` square.

    Markers sit on a grid of `pitch_mm` (pitch = marker size tiles the wall completely); the wall
    spans x in [x0, x0 + width] (centred on x = 0 by default) and z in [z0, z0 + height]. Every
    marker is a different random pattern, so no two places on the wall look alike.
    """
    if pitch_mm < marker_mm:
        raise ValueError(
            f"marker pitch {pitch_mm} mm is smaller than the marker size {marker_mm} mm"
        )
    cols, rows = int(np.ceil(width_mm / pitch_mm)), int(np.ceil(height_mm / pitch_mm))
    x0 = -cols * pitch_mm / 2 if x0_mm is None else x0_mm
    mm_per_texel = marker_mm / texels_per_marker
    cell = int(round(pitch_mm / mm_per_texel))
    pad = (cell - texels_per_marker) // 2
    margin_px = max(1, int(round(margin_mm / mm_per_texel)))
    atlas = np.empty((rows * cell, cols * cell, 3), np.uint8)
    atlas[:] = np.round(np.asarray(wall_rgb) * 255).astype(np.uint8)
    for r in range(rows):
        for c in range(cols):
            top_px, left_px = r * cell + pad, c * cell + pad
            atlas[top_px : top_px + texels_per_marker, left_px : left_px + texels_per_marker] = (
                marker_pattern(rng, texels_per_marker, margin_px)
            )
    size_x, size_z = cols * cell * mm_per_texel, rows * cell * mm_per_texel
    levels = int(np.log2(cell)) + 1
    texture = PlaneTexture(
        texture_pyramid(atlas, levels),
        np.array([x0, WALL_Y_MM, z0_mm + size_z]),
        np.array([1.0, 0.0, 0.0]),
        np.array([0.0, 0.0, -1.0]),
        mm_per_texel,
    )
    vertices, triangles = quad([x0, WALL_Y_MM, z0_mm], [size_x, 0, 0], [0, 0, size_z])
    return Surface(name, vertices, triangles, texture)


def tube(
    centreline: np.ndarray, radii: np.ndarray, segments: int = 12, capped: bool = True
) -> tuple[np.ndarray, np.ndarray]:
    """Vertices and triangles of a tube along a polyline (N x 3) with a radius per point.

    Rings are oriented by parallel transport, so bends do not twist the tube. Vertex k of ring i is
    vertex i * segments + k; with `capped`, the two end centres follow all rings.
    """
    centreline = np.asarray(centreline, float)
    radii = np.broadcast_to(np.asarray(radii, float), (len(centreline),))
    tangents = np.gradient(centreline, axis=0)
    tangents /= np.linalg.norm(tangents, axis=1, keepdims=True)
    normal = np.cross(
        tangents[0], [1.0, 0.0, 0.0] if abs(tangents[0][0]) < 0.9 else [0.0, 1.0, 0.0]
    )
    normal /= np.linalg.norm(normal)
    angles = np.linspace(0, 2 * np.pi, segments, endpoint=False)
    rings = []
    for i, tangent in enumerate(tangents):
        normal = normal - np.dot(normal, tangent) * tangent
        normal /= np.linalg.norm(normal)
        binormal = np.cross(tangent, normal)
        ring = centreline[i] + radii[i] * (
            np.outer(np.cos(angles), normal) + np.outer(np.sin(angles), binormal)
        )
        rings.append(ring)
    vertices = np.concatenate(rings)
    n = len(centreline)
    i, k = np.meshgrid(np.arange(n - 1), np.arange(segments), indexing="ij")
    a = i * segments + k
    b = i * segments + (k + 1) % segments
    c, d = a + segments, b + segments
    triangles = np.concatenate(
        [np.stack([a, b, d], -1).reshape(-1, 3), np.stack([a, d, c], -1).reshape(-1, 3)]
    )
    if capped:
        start, end = len(vertices), len(vertices) + 1
        vertices = np.concatenate([vertices, centreline[:1], centreline[-1:]])
        ring0, ring1 = np.arange(segments), (n - 1) * segments + np.arange(segments)
        caps0 = np.stack([np.full(segments, start), np.roll(ring0, -1), ring0], -1)
        caps1 = np.stack([np.full(segments, end), ring1, np.roll(ring1, -1)], -1)
        triangles = np.concatenate([triangles, caps0, caps1])
    return vertices, triangles


def cylinder(
    p0: Sequence[float],
    p1: Sequence[float],
    radius_mm: float,
    colour: ColourFn,
    name: str = "cylinder",
    segments: int = 24,
) -> Surface:
    """A closed cylinder from p0 to p1 (mm)."""
    vertices, triangles = tube(
        np.array([p0, p1], float), np.array([radius_mm, radius_mm]), segments
    )
    return Surface(name, vertices, triangles, colour)


def box(
    centre: Sequence[float], size_mm: Sequence[float], colour: ColourFn, name: str = "box"
) -> Surface:
    """An axis-aligned box."""
    mesh = o3d.geometry.TriangleMesh.create_box(*size_mm)
    vertices = (
        np.asarray(mesh.vertices) - np.asarray(size_mm, float) / 2 + np.asarray(centre, float)
    )
    return Surface(name, vertices, np.asarray(mesh.triangles), colour)


def t_frame(
    clamp_mm: Sequence[float],
    pole_offset_x_mm: float,
    floor_z_mm: float = 0.0,
    pole_radius_mm: float = 12.0,
) -> list[Surface]:
    """A T-frame: a vertical pole standing on the floor, a bar to the clamp, and the clamp itself.

    The clamp's jaws are centred at `clamp_mm`, where the stem is held.
    """
    clamp = np.asarray(clamp_mm, float)
    metal = uniform_colour([0.62, 0.63, 0.66])
    bar_z = clamp[2] + 45.0
    pole_x = clamp[0] + pole_offset_x_mm
    return [
        cylinder(
            [pole_x, clamp[1], floor_z_mm],
            [pole_x, clamp[1], bar_z + pole_radius_mm],
            pole_radius_mm,
            metal,
            "frame_pole",
        ),
        cylinder(
            [pole_x, clamp[1], bar_z],
            [clamp[0] - np.sign(pole_offset_x_mm) * 40.0, clamp[1], bar_z],
            pole_radius_mm * 0.7,
            metal,
            "frame_bar",
        ),
        box(clamp + [0, 0, 20.0], [22.0, 22.0, 40.0], uniform_colour([0.12, 0.12, 0.13]), "clamp"),
    ]
