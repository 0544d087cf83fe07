"""Choosing the source views that each reference view is matched against.

A good source view sees the same sparse points as the reference (overlap) from a direction that
is neither too close (depth poorly constrained) nor too far (appearance changes, occlusions).
Each shared point votes with a weight that rises with its triangulation angle up to
`good_angle_deg` and is zero outside [min_angle_deg, max_angle_deg], as in COLMAP's own view
selection for PatchMatch.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cereal3d.dense.views import View


@dataclass(frozen=True)
class NeighbourParams:
    n_source_views: int
    min_shared_points: int
    min_angle_deg: float
    good_angle_deg: float
    max_angle_deg: float


def triangulation_angles_deg(a: np.ndarray, b: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Angle at each point between the rays to camera centres `a` and `b`."""
    ra, rb = a - points, b - points
    cos = np.sum(ra * rb, axis=1) / (np.linalg.norm(ra, axis=1) * np.linalg.norm(rb, axis=1))
    return np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))


def pair_score(ref: View, src: View, xyz_by_id: dict[int, np.ndarray], p: NeighbourParams) -> float:
    shared = sorted(ref.point3D_ids & src.point3D_ids)
    if len(shared) < p.min_shared_points:
        return 0.0
    points = np.array([xyz_by_id[i] for i in shared])
    angle = triangulation_angles_deg(ref.center, src.center, points)
    weight = np.minimum(angle / p.good_angle_deg, 1.0) ** 2
    weight[(angle < p.min_angle_deg) | (angle > p.max_angle_deg)] = 0.0
    return float(weight.sum())


def select_source_views(
    views: list[View], xyz_by_id: dict[int, np.ndarray], p: NeighbourParams
) -> list[list[int]]:
    """For each view, the indices of its best `n_source_views` source views (best first)."""
    n = len(views)
    scores = np.zeros((n, n))
    for i in range(n):
        for j in range(i + 1, n):
            scores[i, j] = scores[j, i] = pair_score(views[i], views[j], xyz_by_id, p)
    chosen = []
    for i in range(n):
        order = [j for j in np.argsort(-scores[i], kind="stable") if scores[i, j] > 0]
        chosen.append([int(j) for j in order[: p.n_source_views]])
    return chosen
