"""The stem axis as a polyline: arc lengths, projections onto it, points along it."""

from __future__ import annotations

import numpy as np

#: Points within this many typical stem radii of the axis are the stem's surface (farther: a leaf
#: or a branch alongside it).
NEAR_AXIS_RADII = 2.0


def arc_length(polyline: np.ndarray) -> np.ndarray:
    return np.r_[0, np.cumsum(np.linalg.norm(np.diff(polyline, axis=0), axis=1))]


def project_on_polyline(polyline: np.ndarray, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Arc length of each point's closest point on the polyline, and its distance to it (a
    polyline of one point, an axis of one skeleton node, gives arc length 0)."""
    if len(polyline) < 2:
        return np.zeros(len(points)), np.linalg.norm(points - polyline[0], axis=1)
    s0 = arc_length(polyline)
    a, b = polyline[:-1], polyline[1:]
    ab = b - a
    length2 = np.maximum((ab**2).sum(axis=1), 1e-12)
    best_s = np.zeros(len(points))
    best_d = np.full(len(points), np.inf)
    for start in range(0, len(points), 20000):
        p = points[start:start + 20000]
        t = np.clip(((p[:, None, :] - a[None]) * ab[None]).sum(-1) / length2[None], 0, 1)
        closest = a[None] + t[..., None] * ab[None]
        d = np.linalg.norm(p[:, None, :] - closest, axis=2)
        j = np.argmin(d, axis=1)
        rows = np.arange(len(p))
        best_d[start:start + 20000] = d[rows, j]
        best_s[start:start + 20000] = s0[j] + t[rows, j] * np.sqrt(length2[j])
    return best_s, best_d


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
