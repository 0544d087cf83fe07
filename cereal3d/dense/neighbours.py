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
    views: list[View], xyz_by_id: dict[int, np.ndarray], references: list[int], p: NeighbourParams
) -> tuple[list[list[int]], list[list[int]]]:
    """For each reference view, the indices of its best `n_source_views` source views among all
    views (best first), and its fusion partners: the references among its sources, those that
    take it as a source, and its best `n_source_views` fellow references (fusion checks a depth
    map only against views that have one)."""
    scores = np.zeros((len(references), len(views)))
    for row, i in enumerate(references):
        for j in range(len(views)):
            if j != i:
                scores[row, j] = pair_score(views[i], views[j], xyz_by_id, p)
    is_reference = np.zeros(len(views), bool)
    is_reference[references] = True

    def best(row: np.ndarray) -> list[int]:
        order = [int(j) for j in np.argsort(-row, kind="stable") if row[j] > 0]
        return order[: p.n_source_views]

    sources = [best(scores[row]) for row in range(len(references))]
    partners = []
    for row, i in enumerate(references):
        taken_by = {references[r] for r, s in enumerate(sources) if i in s}
        fellows = best(np.where(is_reference, scores[row], 0.0))
        partners.append(sorted({j for j in sources[row] if is_reference[j]} | taken_by | set(fellows)))
    return sources, partners
