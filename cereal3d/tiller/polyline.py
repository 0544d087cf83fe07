"""The stem axis as a polyline: arc lengths, projections onto it, points along it."""

from __future__ import annotations

from itertools import chain

import numpy as np
from scipy.spatial import cKDTree

#: Points within this many typical stem radii of the axis are the stem's surface (farther: a leaf
#: or a branch alongside it).
NEAR_AXIS_RADII = 2.0


def arc_length(polyline: np.ndarray) -> np.ndarray:
    return np.r_[0, np.cumsum(np.linalg.norm(np.diff(polyline, axis=0), axis=1))]


def project_on_polyline(polyline: np.ndarray, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Arc length of each point's closest point on the polyline, and its distance to it (a
    polyline of one point, an axis of one skeleton node, gives arc length 0).

    Only the segments that can hold the closest point are tried: a segment's points all lie within
    half its length of its midpoint, so one whose midpoint is farther from the point than the
    nearest vertex plus half the longest segment cannot beat that vertex. Among segments at the
    same distance the first along the polyline wins."""
    if len(polyline) < 2:
        return np.zeros(len(points)), np.linalg.norm(points - polyline[0], axis=1)
    s0 = arc_length(polyline)
    a, b = polyline[:-1], polyline[1:]
    ab = b - a
    length2 = np.maximum((ab**2).sum(axis=1), 1e-12)
    vertex_d, _ = cKDTree(polyline).query(points)
    candidates = cKDTree((a + b) / 2).query_ball_point(points, vertex_d + 0.5 * np.sqrt(length2.max()) + 1e-9)
    counts = np.fromiter(map(len, candidates), int, len(points))
    seg = np.fromiter(chain.from_iterable(candidates), int, int(counts.sum()))
    point = np.repeat(np.arange(len(points)), counts)
    p = points[point]
    t = np.clip(((p - a[seg]) * ab[seg]).sum(-1) / length2[seg], 0, 1)
    d = np.linalg.norm(p - (a[seg] + t[:, None] * ab[seg]), axis=1)
    order = np.lexsort((seg, d, point))
    best = order[np.r_[0, np.flatnonzero(np.diff(point[order])) + 1]] if len(order) else order
    return s0[seg[best]] + t[best] * np.sqrt(length2[seg[best]]), d[best]


def point_at_s(polyline: np.ndarray, s: float) -> np.ndarray:
    s0 = arc_length(polyline)
    return np.array([np.interp(s, s0, polyline[:, a]) for a in range(3)])


def point_along(polyline: np.ndarray, origin: np.ndarray, distance: float) -> np.ndarray:
    """The first point on `polyline` at Euclidean `distance` from `origin` (interpolated)."""
    d = np.linalg.norm(polyline - origin, axis=1)
    beyond = np.flatnonzero(d >= distance)
    if len(beyond) == 0:
        return polyline[-1]
    j = beyond[0]
    if j == 0:
        return polyline[0]
    f = (distance - d[j - 1]) / max(d[j] - d[j - 1], 1e-9)
    return polyline[j - 1] + f * (polyline[j] - polyline[j - 1])


def points_near_axis(points: np.ndarray, axis_line: np.ndarray, s_lo: float, s_hi: float, reach_mm: float
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Indices, arc lengths and distances of the points within `reach_mm` of the axis between arc
    lengths s_lo and s_hi. All the cloud's points, not only the axis nodes': where a blade or a
    panicle branch touches the stem, a level set holds both, and the stem's own points may fall in
    a side branch's nodes."""
    s_axis = arc_length(axis_line)
    piece = (s_axis >= s_lo - reach_mm) & (s_axis <= s_hi + reach_mm)
    if piece.sum() < 2:
        return np.array([], int), np.array([]), np.array([])
    lo, hi = axis_line[piece].min(axis=0) - reach_mm, axis_line[piece].max(axis=0) + reach_mm
    idx = np.flatnonzero(np.all((points >= lo) & (points <= hi), axis=1))
    s, r = project_on_polyline(axis_line[piece], points[idx])
    s = s + s_axis[piece][0]
    keep = (r <= reach_mm) & (s >= s_lo) & (s <= s_hi)
    return idx[keep], s[keep], r[keep]
