"""Each cluster matched to its layout position, by fitting the layout's pose to the cluster centres.

The layout (positions with x_mm, y_mm on the stage) is placed on the scan by a rigid map, possibly
mirrored (a scanner may export a left-handed frame): the grid's angle modulo 90 degrees comes from
the directions between centres one pitch apart, each of the 8 orientations (4 turns, mirrored or not)
is tried with every translation that puts a position on a centre, and the pose matching the most
centres within `match_tolerance_mm` (then the smallest residual) wins; it is refined by least
squares on its matched pairs, and positions and centres are paired one to one by the Hungarian
assignment (scipy linear_sum_assignment). The lone grain beyond row 1 makes the 8 orientations
distinguishable; if two orientations match equally well (that grain missing), the scan is refused
rather than numbered one of two ways.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd
from scipy.optimize import linear_sum_assignment
from scipy.spatial import cKDTree

from cereal3d.errors import InputError


@dataclasses.dataclass(frozen=True)
class LayoutMatch:
    """position_of[i]: the layout position of centre i (0: matched to none, an extra object)."""

    position_of: np.ndarray
    residual_mm: np.ndarray  # distance of each centre from its position (NaN if unmatched)
    sites_xy_mm: np.ndarray  # (n_positions, 2) where the fitted layout puts each position
    rotation_deg: float
    mirrored: bool


def match_layout(centres: np.ndarray, layout: pd.DataFrame, tolerance_mm: float, what: str) -> LayoutMatch:
    """Pair cluster centres (m, 2) with the layout's positions (columns position, x_mm, y_mm)."""
    sites = layout[["x_mm", "y_mm"]].to_numpy(float)
    positions = layout["position"].to_numpy(int)
    if len(centres) == 0:
        raise InputError(what, "no grain stands on the stage (nothing above the plane)",
                         "check that the scan holds the grains, not only the empty stage")
    if len(sites) == 1:
        rotation, offset, mirrored = np.eye(2), centres[0] - sites[0], False
    else:
        rotation, offset, mirrored = _best_pose(centres, sites, tolerance_mm, what)
    placed = _apply(sites, rotation, offset)
    pairs = _assign(centres, placed, tolerance_mm)
    if len(pairs) >= 3:  # refine on the matched pairs, keeping the orientation
        rotation, offset = _rigid_fit(sites[pairs[:, 1]], centres[pairs[:, 0]], mirrored)
        placed = _apply(sites, rotation, offset)
        pairs = _assign(centres, placed, tolerance_mm)
    position_of = np.zeros(len(centres), dtype=int)
    residual = np.full(len(centres), np.nan)
    position_of[pairs[:, 0]] = positions[pairs[:, 1]]
    residual[pairs[:, 0]] = np.linalg.norm(centres[pairs[:, 0]] - placed[pairs[:, 1]], axis=1)
    angle = float(np.degrees(np.arctan2(rotation[1, 0], rotation[0, 0])))
    return LayoutMatch(position_of=position_of, residual_mm=residual, sites_xy_mm=placed, rotation_deg=angle,
                       mirrored=mirrored)


def grid_angle(points: np.ndarray, pitch_mm: float) -> float:
    """The grid's angle modulo 90 degrees: the most common direction of the pairs one pitch apart.

    Each pair of points within 15 % of the pitch votes for its direction modulo 90 degrees; the
    direction with most votes within 5 degrees wins (an extra object or a missing grain only adds
    or removes a few votes), and its supporters' circular mean is returned.
    """
    distance = np.linalg.norm(points[:, None, :] - points[None, :, :], axis=2)
    i, j = np.nonzero(np.triu(np.abs(distance - pitch_mm) < 0.15 * pitch_mm, k=1))
    if len(i) == 0:
        return 0.0
    step = points[j] - points[i]
    quarter = np.arctan2(step[:, 1], step[:, 0]) * 4  # modulo 90 degrees as full turns
    gap = np.abs(np.angle(np.exp(1j * (quarter[:, None] - quarter[None, :]))))
    support = gap < np.radians(20.0)  # 5 degrees, times 4
    best = support[np.argmax(support.sum(axis=1))]
    return float(np.angle(np.exp(1j * quarter[best]).mean()) / 4)


def layout_pitch(sites: np.ndarray) -> float:
    """The layout's pitch: the median distance from each position to its nearest neighbour."""
    distance, _ = cKDTree(sites).query(sites, k=2)
    return float(np.median(distance[:, 1]))


def _best_pose(centres: np.ndarray, sites: np.ndarray, tolerance_mm: float, what: str):
    pitch = layout_pitch(sites)
    base = grid_angle(centres, pitch) - grid_angle(sites, pitch)
    tree = cKDTree(centres)
    scored = []
    for mirrored in (False, True):
        for turn in range(4):
            rotation = _rotation(base + turn * np.pi / 2, mirrored)
            turned = sites @ rotation.T
            best = (-1, np.inf, None)
            for offset in (centres[:, None, :] - turned[None, :, :]).reshape(-1, 2):
                distance, _ = tree.query(turned + offset, distance_upper_bound=tolerance_mm)
                hit = np.isfinite(distance)
                score = (int(hit.sum()), float(distance[hit].sum()))
                if score[0] > best[0] or (score[0] == best[0] and score[1] < best[1]):
                    best = (score[0], score[1], offset)
            scored.append((best[0], best[1], rotation, best[2], mirrored))
    scored.sort(key=lambda s: (-s[0], s[1]))
    first, second = scored[0], scored[1]
    if second[0] == first[0] and second[1] - first[1] < tolerance_mm / 2:
        raise InputError(what, f"the layout's orientation is ambiguous: {first[0]} grains match it equally well "
                               "in two orientations (is the lone grain beyond row 1 missing?)",
                         "place a grain at the lone position, which marks the layout's orientation")
    return first[2], first[3], first[4]


def _rotation(angle: float, mirrored: bool) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    rotation = np.array([[c, -s], [s, c]])
    return rotation @ np.diag([1.0, -1.0]) if mirrored else rotation


def _apply(sites: np.ndarray, rotation: np.ndarray, offset: np.ndarray) -> np.ndarray:
    return sites @ rotation.T + offset


def _assign(centres: np.ndarray, placed: np.ndarray, tolerance_mm: float) -> np.ndarray:
    """(centre, site) index pairs of a one-to-one assignment, each closer than the tolerance."""
    cost = np.linalg.norm(centres[:, None, :] - placed[None, :, :], axis=2)
    rows, cols = linear_sum_assignment(np.minimum(cost, 10 * tolerance_mm))
    keep = cost[rows, cols] <= tolerance_mm
    return np.stack([rows[keep], cols[keep]], axis=1)


def _rigid_fit(sites: np.ndarray, centres: np.ndarray, mirrored: bool) -> tuple[np.ndarray, np.ndarray]:
    """Least-squares rotation (mirrored or not) and offset taking sites onto centres (Kabsch)."""
    flip = np.diag([1.0, -1.0]) if mirrored else np.eye(2)
    source = sites @ flip
    s_mean, c_mean = source.mean(axis=0), centres.mean(axis=0)
    u, _, vt = np.linalg.svd((source - s_mean).T @ (centres - c_mean))
    d = np.sign(np.linalg.det(vt.T @ u.T))
    turn = vt.T @ np.diag([1.0, d]) @ u.T
    rotation = turn @ flip
    return rotation, c_mean - s_mean @ turn.T


def assign_displaced(centres: np.ndarray, islands: np.ndarray, match: LayoutMatch, layout: pd.DataFrame,
                     tolerance_mm: float) -> tuple[np.ndarray, np.ndarray]:
    """Positions for the unmatched parts of split islands: a grain pushed against its neighbour
    stands up to a pitch off its own position, which is then free beside the pair. Such a part
    takes a free position within a pitch plus the tolerance (Hungarian assignment among them);
    returns the new position_of and a mask of the parts so placed (to be flagged displaced)."""
    position_of = match.position_of.copy()
    displaced = np.zeros(len(centres), dtype=bool)
    positions = layout["position"].to_numpy(int)
    limit = layout_pitch(match.sites_xy_mm) + tolerance_mm
    shared = np.array([np.sum(islands == island) > 1 for island in islands], dtype=bool)
    parts = np.flatnonzero((position_of == 0) & shared)
    free = np.flatnonzero(~np.isin(positions, position_of))
    if len(parts) == 0 or len(free) == 0:
        return position_of, displaced
    cost = np.linalg.norm(centres[parts, None, :] - match.sites_xy_mm[None, free, :], axis=2)
    rows, cols = linear_sum_assignment(np.minimum(cost, 10 * limit))
    keep = cost[rows, cols] <= limit
    position_of[parts[rows[keep]]] = positions[free[cols[keep]]]
    displaced[parts[rows[keep]]] = True
    return position_of, displaced
