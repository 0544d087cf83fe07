"""A blade followed by its own course where it runs through the panicle.

A flag leaf at a small angle hangs against the panicle, and the geodesics from the stem base reach
the blade's lower part through the panicle's branches where it touches them. The skeleton's tree
then holds the blade in pieces: the upper part off the collar, which runs on into whatever panicle
branch it touched, and the lower part hanging off the panicle like one more branch, whose tip the
panicle's far end is taken from. A blade is a smooth curve, though, and the panicle's branches
leave its course at an angle: from its first stretch the blade is followed from node to node by
direction alone, across the crossings where a level set holds blade and panicle together.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from cereal3d.tiller.params import TillerParams
from cereal3d.tiller.polyline import arc_length, project_on_polyline
from cereal3d.tiller.principal_axis import principal_axis
from cereal3d.tiller.skeleton import Skeleton


#: Of candidate nodes this much (mm) closer to the line per mm farther along, the farther is taken:
#: it breaks ties between nodes on the line, and nothing else.
TIE_MM_PER_MM = 1e-3

#: A skeleton leaf holding this many times the points of the blade followed along its course, as
#: far as the course reaches, holds something else besides: the part of the panicle the blade
#: touched, which the geodesics reached through the blade.
HELD_EXCESS = 2.0


def trace_course(skel: Skeleton, first: np.ndarray, excluded: np.ndarray, params: TillerParams) -> np.ndarray:
    """Node positions along a blade, from its first stretch (`first`, nodes from the collar
    outwards) on. Each step goes to the node ahead, at most `trace_step_mm` away, that lies
    closest to the line the blade's last `collar_fit_mm` run along, within `trace_max_turn_deg`
    of it (of nodes as close, the farthest), until there is none. Nodes passed over are not come
    back to, and `excluded` ones (the stem axis, which the blade lies beside) are never taken."""
    positions = skel.positions
    tree = cKDTree(positions)
    taken = np.zeros(len(positions), bool)
    taken[excluded] = True
    taken[first] = True
    course = list(positions[first])
    _, direction = principal_axis(positions[first], towards=positions[first[-1]] - positions[first[0]])
    cos_turn = np.cos(np.radians(params.trace_max_turn_deg))
    while True:
        here = course[-1]
        near = np.array([n for n in tree.query_ball_point(here, params.trace_step_mm) if not taken[n]], int)
        offset = positions[near] - here
        along = offset @ direction
        across = np.linalg.norm(offset - np.outer(along, direction), axis=1)
        ahead = (along > 0) & (along >= cos_turn * np.linalg.norm(offset, axis=1))
        if not ahead.any():
            return np.array(course)
        best = int(np.flatnonzero(ahead)[np.argmin(across[ahead] - TIE_MM_PER_MM * along[ahead])])
        taken[near[along <= along[best]]] = True
        course.append(positions[near[best]])
        line = np.array(course)
        s = arc_length(line)
        recent = line[s >= s[-1] - params.collar_fit_mm]
        if len(recent) >= 3:
            _, direction = principal_axis(recent, towards=recent[-1] - recent[0])


def first_stretch(skel: Skeleton, path: np.ndarray, params: TillerParams) -> np.ndarray:
    """The nodes of a branch's skeleton `path` within `collar_fit_mm` of its start, whose line the
    course starts along."""
    geodesic = skel.geodesic_mm[path]
    return path[geodesic <= geodesic[0] + params.collar_fit_mm]


def points_along_course(points: np.ndarray, course: np.ndarray, reach_mm: float) -> np.ndarray:
    """Indices of the points within `reach_mm` of the course, past its first node (the collar's
    side of the first node is stem and sheath)."""
    s, r = project_on_polyline(course, points)
    return np.flatnonzero((r <= reach_mm) & (s > 0))


def blade_breadth_mm(skel: Skeleton, first: np.ndarray) -> float:
    """The blade's breadth over its first stretch (median first width of its slices). Multi-view
    stereo often keeps only a blade's two edges, and the course may follow either: the points this
    close to it are the blade's."""
    return float(np.median(skel.widths_mm[first, 0]))


def traced_blade(points: np.ndarray, skel: Skeleton, path: np.ndarray, own: np.ndarray, collar: np.ndarray,
                 excluded: np.ndarray, params: TillerParams, holds_panicle: bool = False) -> np.ndarray | None:
    """Indices of the points of a blade followed along its course from the first `collar_fit_mm`
    of its skeleton `path`, when that reaches farther from the `collar` than the leaf the skeleton
    gave (its points, `own`), or as far (within `link_mm`) while the skeleton's leaf holds
    `HELD_EXCESS` times its points (the rest is the part of the panicle the blade touched); None
    otherwise (the skeleton's leaf was whole, or the course was lost at a gap). Points of
    `excluded` nodes (the stem axis, the rachis) are not taken. Where the skeleton's leaf
    `holds_panicle` (the second look, whose geodesics reached part of the panicle through the
    blade), its reach says nothing, and the course is taken whatever its own."""
    first = first_stretch(skel, path, params)
    if len(first) < 2:
        return None
    course = trace_course(skel, first, excluded, params)
    off_axis = np.flatnonzero(~np.isin(skel.point_node, excluded))
    blade = off_axis[points_along_course(points[off_axis], course, blade_breadth_mm(skel, first))]
    if len(blade) == 0 or len(own) == 0:
        return None
    reach = np.linalg.norm(points[blade] - collar, axis=1).max()
    own_reach = np.linalg.norm(own - collar, axis=1).max()
    holds_more = reach >= own_reach - params.link_mm and len(own) >= HELD_EXCESS * len(blade)
    return blade if holds_panicle or reach > own_reach or holds_more else None
