"""Holes in a thin organ that the rest of the tiller goes round.

Multi-view stereo leaves holes in thin stems. A hole that cuts the cloud in two is bridged before
the skeleton is built (`isolate.bridge_gaps`). One that does not, because a leaf touching the
panicle still connects the two sides, sends the geodesics the long way round: the peduncle then
ends at the hole as a side branch, and the skeleton's main axis follows the leaf into the panicle.
Such a hole shows in a first skeleton as a branch that ends facing, within `bridge_mm`, points
that the graph reaches only after a long detour; an edge across it lets a second skeleton follow
the organ straight on.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from cereal3d.tiller.skeleton import Skeleton

#: A hole's far side is reached the long way round: at least this many `bridge_mm` farther along
#: the graph than the branch's end (a leaf tip next to the stem it grew from is not: the stem
#: there is nearer the root than the tip).
DETOUR_BRIDGES = 3.0
#: The far side lies ahead of the branch's last stretch, within this angle of it.
AHEAD_DEG = 45.0


def hole_bridges(points: np.ndarray, skel: Skeleton, bridge_mm: float, look_nodes: int
                 ) -> list[tuple[int, int, float]]:
    """Edges (point, point, length) across holes: from each branch end (a node without children,
    with at least `look_nodes` ancestors to give its direction), the shortest jump of at most
    `bridge_mm` to a point ahead that the graph reaches `DETOUR_BRIDGES` x `bridge_mm` or more
    farther from the root."""
    has_child = np.zeros(len(skel.parent), bool)
    has_child[skel.parent[skel.parent >= 0]] = True
    tree = cKDTree(points)
    geodesic = skel.point_geodesic_mm
    cos_ahead = np.cos(np.radians(AHEAD_DEG))
    bridges = []
    for end in np.flatnonzero(~has_child):
        back = skel.path_to_root(int(end))
        if len(back) <= look_nodes:
            continue
        direction = skel.positions[end] - skel.positions[back[look_nodes]]
        direction /= max(float(np.linalg.norm(direction)), 1e-9)
        ends = np.flatnonzero(skel.point_node == end)
        best = None
        for p, near in zip(ends, tree.query_ball_point(points[ends], bridge_mm)):
            near = np.asarray(near, int)
            far = near[np.isfinite(geodesic[near]) & (geodesic[near] - geodesic[p] >= DETOUR_BRIDGES * bridge_mm)]
            if not len(far):
                continue
            jump = points[far] - points[p]
            length = np.linalg.norm(jump, axis=1)
            ahead = jump @ direction >= cos_ahead * length
            if ahead.any():
                k = int(np.argmin(np.where(ahead, length, np.inf)))
                if best is None or length[k] < best[2]:
                    best = (int(p), int(far[k]), max(float(length[k]), 1e-6))
        if best is not None:
            bridges.append(best)
    return bridges

