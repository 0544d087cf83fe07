"""The side branches off the main axis, and where a branch meets it: a level set separates a
branch from the stem only some millimetres after it leaves, so a collar or the panicle base is
placed where the branch's first stretch, extended back, meets the axis."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from cereal3d.tiller.principal_axis import principal_axis
from cereal3d.tiller.polyline import arc_length
from cereal3d.tiller.skeleton import Skeleton, descendants, farthest_descendant


class Branch(NamedTuple):
    """A side branch off the main axis."""
    axis_index: int  # where along the axis it leaves
    kid: int  # its first skeleton node
    nodes: np.ndarray  # its subtree
    path: np.ndarray  # skeleton nodes from its first to its farthest
    length_mm: float  # geodesic length from the axis to its farthest node


def side_branches(skel: Skeleton, axis: list[int], children: list[list[int]]) -> list[Branch]:
    """Every branch leaving the main axis, with its path to its farthest node (the midrib of a leaf)."""
    far = farthest_descendant(skel, children)
    on_axis = np.zeros(len(skel.parent), bool)
    on_axis[axis] = True
    branches = []
    for i, node in enumerate(axis):
        for kid in children[node]:
            if on_axis[kid]:
                continue
            tip = int(far[kid])
            path = np.array(skel.path_to_root(tip)[::-1])
            path = path[np.flatnonzero(path == kid)[0]:]
            branches.append(Branch(i, kid, descendants(kid, children), path,
                                   skel.geodesic_mm[tip] - skel.geodesic_mm[node]))
    return branches


def level_centroids(skel: Skeleton, nodes: np.ndarray, first_level: int, n_levels: float) -> np.ndarray:
    """Point-weighted centroid of a branch's nodes in each of its first slices (a midline that
    does not zigzag where a slice breaks into pieces); at least two slices."""
    nodes = np.asarray(nodes)
    rel = skel.level[nodes] - first_level
    levels = np.unique(rel[rel >= 0])
    levels = levels[: max(2, int(np.sum(levels <= n_levels)))]
    out = []
    for lev in levels:
        sel = nodes[rel == lev]
        out.append(np.average(skel.positions[sel], axis=0, weights=skel.n_points[sel]))
    return np.array(out)


def branch_origin(axis_line: np.ndarray, branch_pts: np.ndarray) -> tuple[np.ndarray, float, float, np.ndarray]:
    """Where a branch's first stretch, extended back, meets the axis: (point on axis, its s, gap mm,
    the stretch's unit direction outwards).

    `branch_pts` are the branch's midline points from its junction outwards.
    """
    centre, direction = principal_axis(branch_pts, towards=branch_pts[-1] - branch_pts[0])
    # closest approach between the branch line and each axis segment
    best = (np.inf, 0.0, axis_line[0])
    s0 = arc_length(axis_line)
    for i in range(len(axis_line) - 1):
        a, b = axis_line[i], axis_line[i + 1]
        u = b - a
        w0 = a - centre
        aa, bb, cc, dd, ee = u @ u, u @ direction, direction @ direction, u @ w0, direction @ w0
        den = aa * cc - bb * bb
        t = np.clip((bb * ee - cc * dd) / den, 0, 1) if den > 1e-12 else 0.0
        q = a + t * u
        lam = (q - centre) @ direction
        gap = float(np.linalg.norm(q - (centre + lam * direction)))
        if gap < best[0]:
            best = (gap, s0[i] + t * np.sqrt(aa), q)
    return best[2], float(best[1]), best[0], direction
