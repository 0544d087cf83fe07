"""The 25 grain traits, defined once on a closed triangle mesh in mm.

The same functions give the simulator's truth (on a grain's true fine mesh) and the processing
stage's measurements (on each grain's completed surface), so the two can differ only by the
surface they are given, never by the definition.

Frame: x is the length axis, y the width axis and z the thickness axis, the principal axes of the
surface (area-weighted PCA), ordered by the grain's extent along them, largest first. l, w and h
are the extents of the oriented bounding box in that frame. The "section" traits are the area and
perimeter of the mesh's projection (its silhouette) onto the yz (cross), xz (longitudinal) and xy
(horizontal) planes; compactness c = C^2 / (4 pi A) of each projection is 1 for a circle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

#: Pixels across the larger side of a projection's raster. At this resolution area and perimeter
#: are within 0.05 % of the exact values on circles, ellipses down to 6:1, rectangles and notched
#: outlines (the error halves each time the resolution doubles).
SILHOUETTE_PIXELS = 2000

#: Tolerance, in pixels, of the polygon that replaces the raster outline's pixel staircase (whose
#: own length is ~5 % too long on a smooth outline).
_OUTLINE_TOLERANCE_PX = 1.0


@dataclass(frozen=True)
class GrainTrait:
    """One of the 25 traits: its number and symbol in the paper, table column, name and unit."""

    number: int
    symbol: str
    column: str
    name: str
    unit: str


GRAIN_TRAITS: tuple[GrainTrait, ...] = (
    GrainTrait(1, "l", "l_mm", "length", "mm"),
    GrainTrait(2, "w", "w_mm", "width", "mm"),
    GrainTrait(3, "h", "h_mm", "thickness", "mm"),
    GrainTrait(4, "V", "V_mm3", "volume", "mm3"),
    GrainTrait(5, "S", "S_mm2", "surface area", "mm2"),
    GrainTrait(6, "C_yz", "C_yz_mm", "perimeter of cross section", "mm"),
    GrainTrait(7, "S_yz", "S_yz_mm2", "area of cross section", "mm2"),
    GrainTrait(8, "C_xz", "C_xz_mm", "perimeter of longitudinal section", "mm"),
    GrainTrait(9, "S_xz", "S_xz_mm2", "area of longitudinal section", "mm2"),
    GrainTrait(10, "C_xy", "C_xy_mm", "perimeter of horizontal section", "mm"),
    GrainTrait(11, "S_xy", "S_xy_mm2", "area of horizontal section", "mm2"),
    GrainTrait(12, "l/w", "l_w", "length to width ratio", "1"),
    GrainTrait(13, "l/h", "l_h", "length to thickness ratio", "1"),
    GrainTrait(14, "w/h", "w_h", "width to thickness ratio", "1"),
    GrainTrait(15, "V_obb", "V_obb_mm3", "box volume (l w h)", "mm3"),
    GrainTrait(16, "S/V", "S_V_per_mm", "surface area to volume ratio", "1/mm"),
    GrainTrait(17, "S/l", "S_l_mm", "surface area to length ratio", "mm"),
    GrainTrait(18, "S/w", "S_w_mm", "surface area to width ratio", "mm"),
    GrainTrait(19, "S/h", "S_h_mm", "surface area to thickness ratio", "mm"),
    GrainTrait(20, "V/l", "V_l_mm2", "volume to length ratio", "mm2"),
    GrainTrait(21, "V/w", "V_w_mm2", "volume to width ratio", "mm2"),
    GrainTrait(22, "V/h", "V_h_mm2", "volume to thickness ratio", "mm2"),
    GrainTrait(23, "c_yz", "c_yz", "compactness of cross section", "1"),
    GrainTrait(24, "c_xz", "c_xz", "compactness of longitudinal section", "1"),
    GrainTrait(25, "c_xy", "c_xy", "compactness of horizontal section", "1"),
)

#: The 25 column names, in the paper's order.
TRAIT_COLUMNS: tuple[str, ...] = tuple(t.column for t in GRAIN_TRAITS)

#: The coordinate pairs of the three projections, by the letters of their traits.
_PROJECTIONS = {"yz": (1, 2), "xz": (0, 2), "xy": (0, 1)}


@dataclass(frozen=True, eq=False)
class PrincipalFrame:
    """A right-handed frame: `origin` (3,) and `axes` (3, 3), rows x, y, z as unit vectors."""

    origin: np.ndarray
    axes: np.ndarray

    def to_frame(self, points: np.ndarray) -> np.ndarray:
        """Coordinates of `points` (n, 3) along the frame's x, y and z axes."""
        return (np.asarray(points, float) - self.origin) @ self.axes.T


def principal_frame(vertices: np.ndarray, triangles: np.ndarray) -> PrincipalFrame:
    """The surface's principal frame: area-weighted centroid and PCA axes, x/y/z by extent.

    Moments are integrated exactly over each triangle (a uniform sheet of area), so the frame does
    not depend on how finely or how evenly a region is triangulated, which a PCA of the vertices
    would. The axes are ordered by the extent of the surface along them (largest first, as length,
    width, thickness are), not by variance: the two orders can differ for flat or tapered grains.
    """
    v = np.asarray(vertices, float)
    a, b, c = (v[triangles[:, k]] for k in range(3))
    area = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)
    total = area.sum()
    if not total > 0:
        raise ValueError("the mesh has no area")
    centroid = (area[:, None] * (a + b + c)).sum(axis=0) / (3 * total)
    a, b, c = a - centroid, b - centroid, c - centroid
    s = a + b + c
    # Second moment of a triangle with uniform density: A/12 (sum_i v_i v_i^T + s s^T).
    weight = (area / 12)[:, None]
    second = sum((weight * p).T @ p for p in (s, a, b, c))
    _, vectors = np.linalg.eigh(second / total)
    axes = vectors.T
    extents = np.ptp(v @ axes.T, axis=0)
    axes = axes[np.argsort(-extents, kind="stable")]
    axes[2] = np.cross(axes[0], axes[1])
    return PrincipalFrame(centroid, axes)


def traits_from_mesh(vertices_mm: np.ndarray, triangles: np.ndarray) -> dict[str, float]:
    """The 25 traits (keys: TRAIT_COLUMNS) of a closed, consistently oriented mesh in mm.

    V is the divergence-theorem volume, sum over triangles of a . (b x c) / 6. It equals the
    paper's sum of prisms from each triangle down to a central plane: a prism's signed volume is
    the triangle's area projected on the plane times its mean height above it, the flux of the
    field (0, 0, z) through the triangle, and the total flux of that field through a closed surface
    is the enclosed volume. Both are exact for a closed mesh, concave or not, and independent of
    the frame. S is the sum of triangle areas. Projections are measured on a raster of
    SILHOUETTE_PIXELS across their larger side (see `silhouette_area_perimeter`).
    """
    v = np.asarray(vertices_mm, float)
    t = np.asarray(triangles, np.int64)
    local = principal_frame(v, t).to_frame(v)
    l, w, h, volume, area = solid_traits(local, t)
    sections = {
        plane: silhouette_area_perimeter(local[:, list(axes)], t)
        for plane, axes in _PROJECTIONS.items()
    }
    out = {"l_mm": l, "w_mm": w, "h_mm": h, "V_mm3": volume, "S_mm2": area}
    for plane in ("yz", "xz", "xy"):
        out[f"C_{plane}_mm"] = sections[plane][1]
        out[f"S_{plane}_mm2"] = sections[plane][0]
    out.update(
        l_w=l / w,
        l_h=l / h,
        w_h=w / h,
        V_obb_mm3=l * w * h,
        S_V_per_mm=area / volume,
        S_l_mm=area / l,
        S_w_mm=area / w,
        S_h_mm=area / h,
        V_l_mm2=volume / l,
        V_w_mm2=volume / w,
        V_h_mm2=volume / h,
    )
    for plane in ("yz", "xz", "xy"):
        section_area, perimeter = sections[plane]
        out[f"c_{plane}"] = perimeter**2 / (4 * math.pi * section_area)
    return {column: out[column] for column in TRAIT_COLUMNS}


def solid_traits(
    vertices_mm: np.ndarray, triangles: np.ndarray
) -> tuple[float, float, float, float, float]:
    """l, w, h (extents along the vertices' own axes: pass them in the principal frame), V and S
    of a closed, consistently oriented mesh (see `traits_from_mesh`)."""
    v = np.asarray(vertices_mm, float)
    l, w, h = (float(e) for e in np.ptp(v, axis=0))
    a, b, c = (v[triangles[:, k]] for k in range(3))
    volume = float(np.einsum("ij,ij->i", a - v.mean(axis=0), np.cross(b - a, c - a)).sum() / 6)
    area = float(0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1).sum())
    if not volume > 0:
        raise ValueError(
            f"the mesh encloses volume {volume:.4g} mm3; it must be closed with outward normals"
        )
    return l, w, h, volume, area


def silhouette_area_perimeter(
    points_2d: np.ndarray, triangles: np.ndarray, pixels: int = SILHOUETTE_PIXELS
) -> tuple[float, float]:
    """Area and perimeter of the union of the 2-D triangles (a mesh's projection), in units^2, units.

    The union is rasterised exactly at pixel centres (a pixel is in if its centre lies in any
    triangle, so overlapping layers, folds and creases count once), which makes the area unbiased.
    The perimeter is the length of the outline (outer boundary and any holes): the pixel contour
    simplified to a polygon within a pixel of it, plus the half-pixel offset of that contour.
    """
    p = np.asarray(points_2d, float)
    lo = p.min(axis=0)
    pixel = float(np.ptp(p, axis=0).max()) / pixels
    if not pixel > 0:
        raise ValueError("the projection has no extent")
    margin = 4
    xy = (p - lo) / pixel + margin + 0.5
    shape = (
        int(math.ceil(xy[:, 1].max())) + margin + 1,
        int(math.ceil(xy[:, 0].max())) + margin + 1,
    )
    tri = xy[triangles]
    mask = _rasterise_union(tri[_facing(tri)], shape)
    area = float(mask.sum()) * pixel**2
    contours, hierarchy = cv2.findContours(
        mask.view(np.uint8), cv2.RETR_CCOMP, cv2.CHAIN_APPROX_NONE
    )
    perimeter = 0.0
    for contour, (_, _, _, parent) in zip(contours, hierarchy[0] if contours else []):
        # The contour runs through the centres of the boundary pixels, half a pixel inside the
        # true outline on average; an outline offset by d is longer by 2 pi d (shorter for a hole).
        polygon = cv2.approxPolyDP(contour, _OUTLINE_TOLERANCE_PX, closed=True)
        offset = math.pi if parent < 0 else -math.pi
        perimeter += cv2.arcLength(polygon, closed=True) + offset
    return area, perimeter * pixel


def _rasterise_union(tri: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """Boolean mask (rows, cols) of pixel centres (col, row) inside any triangle of `tri` (n, 3, 2).

    Each triangle covers, on each pixel row it crosses, one run of columns between its long edge
    (top to bottom vertex) and one of its two short edges; runs are added to a per-row difference
    array, whose cumulative sum counts the triangles over each pixel.
    """
    order = np.argsort(tri[:, :, 1], axis=1)
    s = np.take_along_axis(tri, order[:, :, None], axis=1)
    (x0, y0), (x1, y1), (x2, y2) = (s[:, k].T for k in range(3))
    row_lo = np.ceil(y0).astype(np.int64)
    n_rows = np.maximum(np.floor(y2).astype(np.int64) - row_lo + 1, 0)
    which = np.repeat(np.arange(len(tri)), n_rows)
    rows = row_lo[which] + (np.arange(len(which)) - np.repeat(np.cumsum(n_rows) - n_rows, n_rows))
    r = rows.astype(float)

    def slope(xa, ya, xb, yb):  # dx/dy of an edge; a horizontal edge is never interpolated on
        return np.divide(xb - xa, yb - ya, out=np.zeros_like(xa), where=yb > ya)

    long_x = x0[which] + (r - y0[which]) * slope(x0, y0, x2, y2)[which]
    upper = r < y1[which]
    short_x = np.where(
        upper,
        x0[which] + (r - y0[which]) * slope(x0, y0, x1, y1)[which],
        x1[which] + (r - y1[which]) * slope(x1, y1, x2, y2)[which],
    )
    col_lo = np.ceil(np.minimum(long_x, short_x)).astype(np.int64)
    col_hi = np.floor(np.maximum(long_x, short_x)).astype(np.int64)
    keep = col_hi >= col_lo
    width = shape[1] + 1
    size = shape[0] * width
    diff = np.bincount(rows[keep] * width + col_lo[keep], minlength=size) - np.bincount(
        rows[keep] * width + col_hi[keep] + 1, minlength=size
    )
    return np.cumsum(diff.reshape(shape[0], width)[:, :-1], axis=1) > 0


def _facing(tri: np.ndarray) -> np.ndarray:
    """Triangles of positive signed area: for a closed surface these alone cover its projection."""
    u, v = tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
    return u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0] > 0
