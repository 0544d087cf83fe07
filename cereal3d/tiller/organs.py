"""Organs of an isolated tiller from its level-set skeleton: stem axis, nodes, leaves, panicle.

The skeleton is rooted at the stem base. The main axis follows the straightest round branch at
every fork (a blade leaves the stem at an angle and is a flat strip; the stem goes on round). Side
branches that are long and flat are leaves; the first non-leaf branching beyond the last leaf is
the panicle base. Collars and the panicle base are placed where the branch's first stretch meets
the stem axis, since a level set only separates a branch some millimetres after it leaves. Nodes
are where each leaf's sheath starts, and the panicle base is the peduncle's neck: steps in the
stem's colour or radius along the axis (cereal3d.tiller.profile).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
from scipy.spatial import cKDTree

from cereal3d.landmarks import LEAVES, Landmarks
from cereal3d.tiller.blade_trace import traced_blade
from cereal3d.tiller.params import TillerParams
from cereal3d.tiller.principal_axis import principal_axis
from cereal3d.tiller.polyline import arc_length, point_along, point_at_s, points_near_axis, project_on_polyline
from cereal3d.tiller.profile import (Sheaths, chromaticity, luminance, node_bands, nodes_at_sheath_starts,
                                     panicle_base_s)
from cereal3d.tiller.skeleton import Skeleton, farthest_descendant, subtree_sizes

#: Organ codes written to organs.ply (scalar field "organ") and their display colours.
ORGANS: dict[str, tuple[int, tuple[int, int, int]]] = {
    "unassigned": (0, (160, 160, 160)),
    "stem": (1, (230, 159, 0)),
    "node": (2, (0, 0, 0)),
    "sheath": (3, (86, 180, 233)),
    "flag_leaf": (4, (0, 158, 115)),
    "leaf2": (5, (0, 114, 178)),
    "leaf3": (6, (204, 121, 167)),
    "other_leaf": (7, (120, 200, 120)),
    "panicle": (8, (213, 94, 0)),
}


#: Points within this many typical stem radii of the axis are the stem's surface (farther: a leaf
#: or a branch alongside it).
NEAR_AXIS_RADII = 2.0
#: A child carrying less than this share of its biggest sibling's points is a stub (a spur, a
#: blade's tip), not the axis going on.
STUB_FRACTION = 0.1


@dataclass(frozen=True)
class Leaf:
    nodes: np.ndarray  # skeleton nodes of the leaf's subtree
    path: np.ndarray  # skeleton nodes from the junction to the tip (the midrib)
    junction_s_mm: float  # arc length along the stem axis where the leaf joins
    collar_mm: np.ndarray
    direction: np.ndarray  # unit direction of the blade's first stretch
    length_mm: float


class Branch(NamedTuple):
    """A side branch off the main axis."""
    axis_index: int  # where along the axis it leaves
    kid: int  # its first skeleton node
    nodes: np.ndarray  # its subtree
    path: np.ndarray  # skeleton nodes from its first to its farthest
    length_mm: float  # geodesic length from the axis to its farthest node


@dataclass(frozen=True)
class Organs:
    landmarks: Landmarks
    point_organ: np.ndarray  # organ code per point
    skeleton_edges: list[tuple[np.ndarray, np.ndarray, str]]  # polyline segments and their organ
    flags: dict[str, list[str]] = field(default_factory=dict)  # per landmark group


def main_axis(skel: Skeleton, children: list[list[int]], params: TillerParams, round_first: bool = False
              ) -> list[int]:
    """Nodes from the root along the stem and on through the panicle: straightest round child
    (flatness is not held against a child that carries most of the fork's points), and of children
    about as straight, the one carrying most points. With `round_first`, flatness is held against
    a child whenever a sibling is round and no stub: for a second look where the axis went along a
    blade that touches the panicle, through which the geodesics reach most of the panicle."""
    size = subtree_sizes(skel, children)
    root = int(np.argmin(np.where(skel.parent < 0, skel.geodesic_mm, np.inf) - skel.n_points * 1e-9))
    path = [root]
    look = params.look_slices
    while children[path[-1]]:
        kids = children[path[-1]]
        if len(kids) == 1:
            path.append(kids[0])
            continue
        back = skel.positions[path[-1]] - skel.positions[path[max(0, len(path) - 1 - look)]]
        aheads = [_straight_path(skel, kid, children, size, back, look) for kid in kids]
        blade = [_blade_like(skel, ahead, params) for ahead in aheads]
        stub = [size[kid] < STUB_FRACTION * max(size[k] for k in kids) for kid in kids]  # a spur or a blade tip
        round_sibling = [any(not b and not st for b, st, k in zip(blade, stub, kids) if k != kid) for kid in kids]
        scores = []
        for j, (kid, ahead) in enumerate(zip(kids, aheads)):
            forward = skel.positions[ahead[-1]] - skel.positions[path[-1]]
            cos = float(back @ forward / (np.linalg.norm(back) * np.linalg.norm(forward) + 1e-9))
            # a branch carrying most of the fork's points is the stem going on, even where a sheath
            # or a blade not yet split off makes it look flat; a blade carries only itself
            carries_most = size[kid] >= 0.5 * sum(size[k] for k in kids)
            flat = blade[j] and (not carries_most or (round_first and round_sibling[j]))
            scores.append(cos - 0.6 * flat - 2.0 * stub[j] if len(path) > 1 else size[kid])
        top = max(scores)
        # as straight as each other: past a collar the stem carries the panicle, a blade only itself
        tied = [k for k, sc in zip(kids, scores) if sc >= top - params.axis_tie_cos]
        best = max(tied, key=lambda k: size[k])
        path.append(best)
    return path


def stem_start(axis_line: np.ndarray, params: TillerParams) -> int:
    """Index on the axis where the stem comes out of the clamp.

    The skeleton is rooted at the end of the thin structure nearest the clamp, and the clamp's
    edges and the frame's bar, reconstructed as thin lines, often carry the axis some centimetres
    round the clamp first. The stem hangs nearly straight out of it: from `base_search_mm` along
    the axis, it is followed back towards the root while each next point stays within
    `base_line_tol_mm` of the line through the stem from half to three times `collar_fit_mm`
    below it (not nearer, so the last points taken do not steer it round the corner; that long,
    so a hole's wobble in the axis does not tilt it): a gently bent stem is followed, and the turn
    onto the clamp is not.
    """
    s = arc_length(axis_line)
    start = int(np.searchsorted(s, params.base_search_mm))
    if start >= len(axis_line) - 2:
        return 0
    while start > 0:
        ahead = s[start:] - s[start]
        below = axis_line[start:][(ahead >= params.collar_fit_mm / 2) & (ahead <= 3.0 * params.collar_fit_mm)]
        if len(below) < 3:
            break
        centre, direction = principal_axis(below)
        if np.linalg.norm(np.cross(axis_line[start - 1] - centre, direction)) > params.base_line_tol_mm:
            break
        start -= 1
    return start


def _straight_path(skel: Skeleton, start: int, children: list[list[int]], size: np.ndarray,
                   direction: np.ndarray, n: int) -> list[int]:
    """`n` nodes from `start`, always into the child that best keeps `direction` (a branch leaves
    at an angle; the axis goes on), among the children that are not stubs (a spur's one or two
    nodes would end the look ahead where the structure goes on)."""
    path = [start]
    unit = direction / max(np.linalg.norm(direction), 1e-9)
    while len(path) < n and children[path[-1]]:
        here = skel.positions[path[-1]]
        kids = children[path[-1]]
        biggest = max(size[c] for c in kids)
        path.append(max((c for c in kids if size[c] >= STUB_FRACTION * biggest),
                        key=lambda c: float((skel.positions[c] - here) @ unit)
                        / (np.linalg.norm(skel.positions[c] - here) + 1e-9)))
    return path


def _flatness(skel: Skeleton, nodes: list[int] | np.ndarray) -> float:
    """Median ratio of first to second cross-section width: a blade is a flat strip (ratio >> 1)."""
    w = skel.widths_mm[np.asarray(nodes)]
    return float(np.median(w[:, 0] / np.maximum(w[:, 1], 1e-3)))


def _blade_like(skel: Skeleton, nodes: list[int] | np.ndarray, params: TillerParams) -> bool:
    """Whether these slices are a blade's: flat, and wide (a spikelet is flat but narrow)."""
    return bool(_flatness(skel, nodes) >= params.blade_flatness
                and np.median(skel.widths_mm[np.asarray(nodes), 0]) >= params.blade_min_width_mm)


def blade_like_run_mm(skel: Skeleton, axis: list[int], axis_s: np.ndarray, s_end: float,
                      params: TillerParams) -> float:
    """The longest stretch of the axis before `s_end` along which its slices, taken over
    `collar_fit_mm`, look like a blade's. Past a collar the stem looks so only until the blade has
    split off it; much longer, and the axis has followed a blade instead of the peduncle."""
    look = params.look_slices
    longest, start = 0.0, None
    for i in range(int(np.searchsorted(axis_s, s_end))):
        if _blade_like(skel, axis[i:i + look], params):
            start = i if start is None else start
            longest = max(longest, float(axis_s[i] - axis_s[start]))
        else:
            start = None
    return longest


def _is_leaf(skel: Skeleton, path: np.ndarray, length_mm: float, params: TillerParams) -> bool:
    """A side branch is a leaf when it is long and flat and wide (a blade), or when it is longer
    than `long_leaf_mm` whatever its section: multi-view stereo often keeps only a strip of a
    smooth blade, and no spikelet or panicle branch is that long."""
    if length_mm < params.min_leaf_mm or len(path) < 4:
        return False
    return length_mm >= params.long_leaf_mm or _blade_like(skel, path, params)


def panicle_start_s(branch_s: list[float], params: TillerParams) -> float:
    """Arc length along the axis where the panicle starts: the first of `min_panicle_branches`
    side branches (`branch_s`, their arc lengths) within `collar_fit_mm`; inf when there is none.

    Used twice: a long branch beyond the start is a panicle branch or the rachis's end, not a
    leaf (a flag leaf that hangs against the panicle and is reached through it was joined to its
    collar's part before this); and beyond the last leaf the start is the panicle's first
    branching."""
    branch_s = sorted(branch_s)
    for j, s0 in enumerate(branch_s):
        if sum(1 for s in branch_s[j:] if s - s0 <= params.collar_fit_mm) >= params.min_panicle_branches:
            return s0
    return np.inf


def join_split_blades(leaves: list[Leaf], skel: Skeleton, params: TillerParams) -> list[Leaf]:
    """Leaves with a blade that the skeleton split in two made whole again.

    A blade that hangs against the panicle (a flag leaf at a small angle) is reached by the
    geodesics through the panicle where it touches it, so its lower part becomes a side branch of
    its own, farther along the axis. It starts where the upper part, from the collar, ends: a
    branch whose path passes within `collar_fit_mm` / 2 of another leaf's tip is that leaf's
    continuation, and the two are one leaf from the upper part's collar.
    """
    leaves = sorted(leaves, key=lambda leaf: leaf.junction_s_mm)
    joined: list[Leaf] = []
    for leaf in leaves:
        for k, upper in enumerate(joined):
            tip = skel.positions[upper.path[-1]]
            gap = np.linalg.norm(skel.positions[leaf.path] - tip, axis=1)
            if leaf.junction_s_mm > upper.junction_s_mm and gap.min() <= params.collar_fit_mm / 2:
                rest = skel.geodesic_mm[leaf.path[-1]] - skel.geodesic_mm[leaf.path[int(np.argmin(gap))]]
                joined[k] = Leaf(np.union1d(upper.nodes, leaf.nodes),
                                 np.concatenate([upper.path, leaf.path]), upper.junction_s_mm,
                                 upper.collar_mm, upper.direction, upper.length_mm + rest)
                break
        else:
            joined.append(leaf)
    return joined


def _one_leaf_per_collar(leaves: list[Leaf], params: TillerParams) -> list[Leaf]:
    """The leaves from the panicle down, keeping the longest of those whose collars are closer
    than `node_min_internode_mm` (one collar holds one blade; the rest split off it)."""
    kept: list[Leaf] = []
    for leaf in sorted(leaves, key=lambda leaf: -leaf.length_mm):
        if all(abs(leaf.junction_s_mm - k.junction_s_mm) >= params.node_min_internode_mm for k in kept):
            kept.append(leaf)
    return sorted(kept, key=lambda leaf: -leaf.junction_s_mm)


def _descendants(node: int, children: list[list[int]]) -> np.ndarray:
    out, stack = [], [node]
    while stack:
        n = stack.pop()
        out.append(n)
        stack.extend(children[n])
    return np.array(out)


def smooth_axis(skel: Skeleton, axis: list[int], params: TillerParams) -> np.ndarray:
    """The stem axis polyline: node centroids, where wide (a leaf not yet separated) interpolated."""
    pos = skel.positions[axis].copy()
    width = skel.widths_mm[axis]
    typical = np.median(width[:, 0])
    good = (width[:, 0] <= params.axis_wide_ratio * typical) & (width[:, 0] <= params.axis_round_ratio * width[:, 1])
    good[0] = good[-1] = True
    s = np.r_[0, np.cumsum(np.linalg.norm(np.diff(pos, axis=0), axis=1))]
    for a in range(3):
        pos[~good, a] = np.interp(s[~good], s[good], pos[good, a])
    kernel = np.ones(5) / 5
    padded = np.pad(pos, ((2, 2), (0, 0)), mode="edge")
    smooth = np.stack([np.convolve(padded[:, a], kernel, mode="valid") for a in range(3)], axis=1)
    smooth[0], smooth[-1] = pos[0], pos[-1]
    return smooth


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


def stem_direction_at(axis_line: np.ndarray, axis_s: np.ndarray, s_collar: float, arm_mm: float) -> np.ndarray:
    """The stem's unit direction at a collar, towards the panicle: the line fitted to the axis
    within `arm_mm` either side of it. One internode runs through the collar (the sheath below it
    wraps the same culm), so the axis is straight there; a chord from the collar to the axis
    `arm_mm` on, as a picker takes it, hangs on the millimetres by which the blade's base pulls
    the axis just past the collar, and so on where the skeleton's slices are cut (on the bench's
    clouds the flag leaf's angle came out 1.5 degrees wide on average with it, spread 1.3)."""
    near = axis_line[np.abs(axis_s - s_collar) <= arm_mm]
    ahead = point_at_s(axis_line, s_collar + arm_mm) - point_at_s(axis_line, s_collar - arm_mm)
    if len(near) < 2:
        return ahead / max(np.linalg.norm(ahead), 1e-9)
    return principal_axis(near, towards=ahead)[1]


def collar_s(s_cross: float, s_split: float) -> float:
    """Arc length of a leaf's collar: halfway between where its first stretch's line crosses the
    axis (`s_cross`) and where its level sets split from the stem's (`s_split`, the skeleton's
    junction).

    A blade leaves its collar on the sheath's surface, so its line crosses the axis before the
    collar by its distance from the axis there (a stem radius, more or less as the blade is
    cupped or multi-view stereo kept only its edges) over tan(angle); the level sets part past
    the collar where the gap between blade and stem has grown to a few millimetres, that gap
    over tan(angle). The two are alike, so their errors cancel halfway: at 40 degrees both are
    2 or 3 mm, but for a flag leaf at 10 degrees each is a centimetre or more."""
    return (min(s_cross, s_split) + s_split) / 2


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


def panicle_tip(panicle_pts: np.ndarray, base: np.ndarray, params: TillerParams) -> np.ndarray:
    """The panicle's far end: the `panicle_tip_percentile` of its points' distances from the base,
    towards the points beyond it. Not the rachis's end along the axis (where the rachis ends
    among the top branches the skeleton cannot tell, and the axis often ends on a branch), nor
    the farthest point (an apical branch curving past the apex, or a stray point, would set it)."""
    distance = np.linalg.norm(panicle_pts - base, axis=1)
    reach = float(np.percentile(distance, params.panicle_tip_percentile))
    beyond = panicle_pts[distance >= reach]
    direction = beyond.mean(axis=0) - base
    return base + reach * direction / max(float(np.linalg.norm(direction)), 1e-9)


def tip_under_leaf(leaf_pts: np.ndarray, panicle_pts: np.ndarray, base: np.ndarray, tip: np.ndarray,
                   params: TillerParams) -> bool:
    """Whether a leaf hangs on past the panicle's tip, within the panicle's breadth: the panicle's
    end may then lie on or under the blade and have been taken for it, so the tip found may fall
    short. The breadth is the `panicle_cover_percentile` of the panicle's points' distances from
    the base-tip line."""
    length = np.linalg.norm(tip - base)
    u = (tip - base) / max(length, 1e-9)

    def along_across(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        rel = points - base
        along = rel @ u
        return along, np.linalg.norm(rel - np.outer(along, u), axis=1)

    breadth = float(np.percentile(along_across(panicle_pts)[1], params.panicle_cover_percentile))
    along, across = along_across(leaf_pts)
    beyond = (along > length + params.link_mm) & (across <= breadth)
    return int(beyond.sum()) >= params.panicle_cover_min_points


def touches(points_a: np.ndarray, points_b: np.ndarray, reach_mm: float) -> bool:
    """Whether any point of one organ lies within `reach_mm` of the other's (`link_mm`: an edge
    of the point graph joins them, so the geodesics, and the skeleton, can run from one organ into
    the other there and hand a part of one to the other)."""
    if len(points_a) == 0 or len(points_b) == 0:
        return False
    distance, _ = cKDTree(points_b).query(points_a, distance_upper_bound=reach_mm)
    return bool(np.isfinite(distance).any())


def _farthest_point(points: np.ndarray, origin: np.ndarray) -> np.ndarray:
    """The point farthest from `origin`: a blade's tip. A blade tapers to a point that multi-view
    stereo loses the last millimetres of, so any averaging over the farthest points only shortens
    it more (the mean of the five farthest put tips 1 to 3 mm farther in); a stray point beyond
    the tip by more than `link_mm` is a piece of its own, dropped when the tiller is isolated."""
    return points[int(np.argmax(np.linalg.norm(points - origin, axis=1)))]


def find_organs(points: np.ndarray, colors: np.ndarray, skel: Skeleton, params: TillerParams) -> Organs:
    """Landmarks (names as in cereal3d.landmarks), organ label per point, skeleton, and flags.

    Where the axis went along a blade (flag axis_along_blade), the organs are found again on an
    axis that prefers round branches to flat ones at every fork, and kept when that axis does not
    look like a blade and reaches a panicle."""
    children = skel.children()
    organs = organs_along_axis(main_axis(skel, children, params), children, points, colors, skel, params)
    if "axis_along_blade" not in organs.flags["panicle"]:
        return organs
    again = organs_along_axis(main_axis(skel, children, params, round_first=True), children, points, colors,
                              skel, params, round_first=True)
    doubts = {"axis_along_blade", "panicle_not_found"}
    return organs if doubts & set(again.flags["panicle"]) else again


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
            branches.append(Branch(i, kid, _descendants(kid, children), path,
                                   skel.geodesic_mm[tip] - skel.geodesic_mm[node]))
    return branches


def _leaves_and_others(branches: list[Branch], skel: Skeleton, axis_line: np.ndarray, axis_s: np.ndarray,
                       params: TillerParams) -> tuple[list[Leaf], list[Branch]]:
    """The side branches that are leaves, each with its collar and blade direction, and the others."""
    leaves: list[Leaf] = []
    others: list[Branch] = []
    for branch in branches:
        if _is_leaf(skel, branch.path, branch.length_mm, params):
            fit = level_centroids(skel, branch.nodes, skel.level[branch.kid], params.collar_fit_mm / params.slice_mm)
            _, s_cross, _, direction = branch_origin(axis_line, fit)
            s_collar = collar_s(s_cross, float(axis_s[branch.axis_index]))
            leaves.append(Leaf(branch.nodes, branch.path, s_collar, point_at_s(axis_line, s_collar), direction,
                               branch.length_mm))
        else:
            others.append(branch)
    return leaves, others


def stem_base(points: np.ndarray, axis_line: np.ndarray, params: TillerParams) -> np.ndarray:
    """The stem base: the axis extended to the cloud's end along the stem's first stretch, plus
    what the clamp hides (`clamp_grip_mm`)."""
    base_dir = point_along(axis_line, axis_line[0], params.collar_fit_mm) - axis_line[0]
    base_dir /= max(np.linalg.norm(base_dir), 1e-9)
    rel = points - axis_line[0]
    near_base = rel[(np.linalg.norm(rel, axis=1) <= params.collar_fit_mm / 2)
                    & (np.linalg.norm(np.cross(rel, base_dir), axis=1) <= params.base_line_tol_mm)]
    overshoot = min(0.0, float(np.percentile(near_base @ base_dir, 1))) if len(near_base) else 0.0
    return axis_line[0] + (overshoot - params.clamp_grip_mm) * base_dir


def stem_nodes_s(s: np.ndarray, radius: np.ndarray, colors: np.ndarray, collars: list[float], s_stem_end: float,
                 params: TillerParams, flags: dict[str, list[str]]) -> Sheaths:
    """The nodes, and the collars with those of sheaths whose blade is lost, from the stem's points
    along the axis (arc lengths, distances from it, colours) and the leaves' collars: the dark
    bands or swellings, off the collars, placed at each leaf's sheath start
    (nodes_at_sheath_starts). Only the points near the axis count (within NEAR_AXIS_RADII typical
    radii: farther is a leaf alongside). Flags go to flags["nodes"] and flags["node_1"]."""
    close = radius <= NEAR_AXIS_RADII * (float(np.median(radius)) if len(radius) else 0.0)
    s, radius, colors = s[close], radius[close], colors[close]
    bands = node_bands(s, luminance(colors), radius, s_stem_end, params)
    bands = [b for b in bands if all(abs(b - c) > params.node_band_mm for c in collars)]
    sheaths = nodes_at_sheath_starts(bands, collars[:len(LEAVES)], s_stem_end, len(LEAVES), s, radius,
                                     chromaticity(colors), params, flags)
    if not sheaths.nodes:
        flags["nodes"].append("node_not_found")
    elif sheaths.collars and sheaths.collars[0] - max(sheaths.nodes) > params.max_sheath_mm:
        flags["nodes"].append("node_1_uncertain")
    if len(sheaths.nodes) < min(len(sheaths.collars), 3):
        flags["nodes"].append("nodes_incomplete")
    return sheaths


def leaf_names(n_leaves: int, sheaths: Sheaths, flags: dict[str, list[str]]) -> list[str]:
    """The names of the leaves found, from the panicle down, leaving out the ranks of the sheaths
    whose blade is lost (flagged `blade_lost`; the leaves below them `renumbered_past_lost_blade`):
    past the third, "other_leaf". From a rank where such a sheath may be on, the leaves (and, from
    the flag leaf on, node 1, sought below the flag collar) are flagged `leaf_numbering_uncertain`."""
    bladeless = sheaths.bladeless
    ranks = [r for r in range(n_leaves + len(bladeless)) if r not in bladeless][:n_leaves]
    for rank in bladeless:
        if rank < len(LEAVES):
            flags[LEAVES[rank]].append("blade_lost")
    for rank in ranks:
        if rank < len(LEAVES) and any(lost < rank for lost in bladeless):
            flags[LEAVES[rank]].append("renumbered_past_lost_blade")
        if rank < len(LEAVES) and any(doubt <= rank for doubt in sheaths.doubtful):
            flags[LEAVES[rank]].append("leaf_numbering_uncertain")
    if 0 in sheaths.doubtful:
        flags["node_1"].append("leaf_numbering_uncertain")
    return [LEAVES[r] if r < len(LEAVES) else "other_leaf" for r in ranks]


class AlongAxis(NamedTuple):
    """What the organ searches along the main axis share: the skeleton and its children, the
    cloud, and the axis from the stem's start (its skeleton nodes, smoothed line, arc lengths)."""

    skel: Skeleton
    children: list[list[int]]
    points: np.ndarray
    colors: np.ndarray
    nodes: list[int]
    line: np.ndarray
    s: np.ndarray


def panicle_branching(along: AlongAxis, others: list[Branch], start_index: int, params: TillerParams,
                      flags: list[str]) -> tuple[int | None, Branch | None]:
    """Where the panicle leaves the axis (an index into it) and its first branch: the first
    branching of non-leaf branches from `start_index` on (panicle_start_s). Without one, where the
    axis first grows wider than `panicle_width_mm`, flagged panicle_base_ambiguous, with no branch;
    without that either, (None, None), flagged panicle_not_found. A panicle has many branches: no
    more than `min_panicle_branches` may be the stubs of blades hanging past a panicle that is
    missing (cut off, or not reconstructed), flagged panicle_few_branches."""
    candidates = sorted((b for b in others
                         if b.axis_index >= start_index and b.length_mm >= params.min_panicle_branch_mm),
                        key=lambda b: (b.axis_index, b.kid))
    s_first = panicle_start_s([along.s[b.axis_index] for b in candidates], params)
    if np.isfinite(s_first):
        if sum(along.s[b.axis_index] >= s_first for b in candidates) <= params.min_panicle_branches:
            flags.append("panicle_few_branches")
        first = next(b for b in candidates if along.s[b.axis_index] == s_first)
        return first.axis_index, first
    wide = np.flatnonzero(along.skel.widths_mm[along.nodes, 0] > params.panicle_width_mm)
    wide = wide[wide >= start_index]
    if len(wide):
        flags.append("panicle_base_ambiguous")
        return int(wide[0]), None
    flags.append("panicle_not_found")
    return None, None


def panicle_base_arc(along: AlongAxis, first: Branch | None, panicle_index: int, s_last_leaf: float, reach_mm: float,
                     params: TillerParams, flags: list[str]) -> float:
    """Arc length of the panicle base: where the first branch's first stretch meets the axis
    (a branch at a small angle meets it far back, ill-defined: it separates from the axis within
    `collar_fit_mm` of where it leaves), or the branching itself without a branch; then placed by
    the peduncle's colour change or narrowing (panicle_base_s), from its points within `reach_mm`
    of the axis."""
    s_branching = float(along.s[panicle_index])
    s_pb = s_branching
    if first is not None:
        fit = level_centroids(along.skel, first.nodes, along.skel.level[first.path[0]],
                              params.collar_fit_mm / 2 / params.slice_mm)
        _, s_meet, _, _ = branch_origin(along.line, fit)
        s_pb = float(np.clip(s_meet, max(s_last_leaf, s_branching - params.collar_fit_mm), s_branching))
    idx_near, s_near, r_near = points_near_axis(along.points, along.line, s_last_leaf, s_pb + params.node_window_mm,
                                                reach_mm)
    return panicle_base_s(s_near, r_near, chromaticity(along.colors[idx_near]), s_last_leaf + params.collar_fit_mm,
                          s_pb, params, flags)


def panicle_and_flag_blade(along: AlongAxis, leaves: list[Leaf], panicle_index: int, s_pb: float, base: np.ndarray,
                           round_first: bool, params: TillerParams, flags: dict[str, list[str]]
                           ) -> tuple[np.ndarray, np.ndarray, np.ndarray | None, np.ndarray]:
    """The panicle's skeleton nodes (everything from the panicle base on that is not a leaf; stubs
    off the peduncle are not), its points (mask), the flag blade's points where it was followed
    along its own course (None when it was not), and the panicle's tip."""
    skel, points = along.skel, along.points
    leaf_nodes = np.concatenate([leaf.nodes for leaf in leaves]) if leaves else np.array([], int)
    first = min(panicle_index, int(np.searchsorted(along.s, s_pb - params.node_band_mm)))
    panicle_nodes = _descendants(along.nodes[first], along.children)
    peduncle = np.array([n for n, s_ in zip(along.nodes, along.s) if s_ < s_pb], int)
    panicle_nodes = panicle_nodes[~np.isin(panicle_nodes, leaf_nodes) & ~np.isin(panicle_nodes, peduncle)]
    in_panicle = np.isin(skel.point_node, panicle_nodes)
    in_leaves = np.isin(skel.point_node, leaf_nodes)
    in_flag = np.isin(skel.point_node, leaves[0].nodes) if leaves else np.zeros(len(points), bool)
    flag_blade = None
    if leaves and touches(points[in_flag], points[in_panicle], params.link_mm):
        # a flag leaf touching the panicle: which side of the contact is blade and which is
        # panicle the skeleton cannot tell, nor, past the collar, blade from stem; the blade
        # followed along its own course (blade_trace) tells more
        flags["panicle_tip"].append("leaf_touches_panicle")
        flags[LEAVES[0]].append("leaf_touches_panicle")
        flag_blade = traced_blade(points, skel, leaves[0].path, points[in_flag], leaves[0].collar_mm,
                                  np.array(along.nodes), params, holds_panicle=round_first)
    if flag_blade is not None:
        # what the skeleton's flag leaf ran on into past its first stretch, off the blade's
        # course, is panicle
        first_end = skel.geodesic_mm[leaves[0].path[0]] + params.collar_fit_mm
        ran_on = in_flag & (skel.point_geodesic_mm > first_end)
        in_panicle |= ran_on
        in_leaves &= ~ran_on
        in_panicle[flag_blade], in_leaves[flag_blade] = False, True
    panicle_pts, leaf_pts = points[in_panicle], points[in_leaves]
    # on the second look the geodesics reached part of the panicle through the flag blade, whose
    # subtree holds it: unless following the blade gave that part back to the panicle, the
    # panicle's far end is sought among the blade's points too
    reach_pts = panicle_pts
    if round_first and leaves and flag_blade is None:
        reach_pts = np.vstack([panicle_pts, points[in_flag]])
    tip = panicle_tip(reach_pts, base, params)
    if tip_under_leaf(leaf_pts, panicle_pts, base, tip, params):
        flags["panicle_tip"].append("panicle_tip_uncertain")
    return panicle_nodes, in_panicle, flag_blade, tip


def organs_along_axis(axis: list[int], children: list[list[int]], points: np.ndarray, colors: np.ndarray,
                      skel: Skeleton, params: TillerParams, round_first: bool = False) -> Organs:
    """The organs, given the skeleton's main axis (find_organs) and whether it preferred round
    branches (`round_first`, main_axis)."""
    axis_line = smooth_axis(skel, axis, params)
    start = stem_start(axis_line, params)
    axis, axis_line = axis[start:], axis_line[start:]
    axis_s = arc_length(axis_line)
    flags: dict[str, list[str]] = {"stem": [], "panicle": [], "panicle_tip": [], "nodes": [], "node_1": [],
                                   **{leaf: [] for leaf in LEAVES}, **{f"{leaf}_tip": [] for leaf in LEAVES}}
    node_organ = np.full(len(skel.parent), ORGANS["unassigned"][0])

    leaves, others = _leaves_and_others(side_branches(skel, axis, children), skel, axis_line, axis_s, params)
    # the panicle hangs at the axis's far end and is shorter than the stem: it starts past halfway
    s_half = axis_s[-1] / 2
    long_others = [axis_s[b.axis_index] for b in others
                   if b.length_mm >= params.min_panicle_branch_mm and axis_s[b.axis_index] >= s_half]
    s_panicle = panicle_start_s(long_others, params)
    leaves = [leaf for leaf in join_split_blades(leaves, skel, params) if leaf.junction_s_mm < s_panicle]
    leaves = _one_leaf_per_collar(leaves, params)

    landmarks: Landmarks = {"stem_base": stem_base(points, axis_line, params)}

    on_axis_pts = np.flatnonzero(np.isin(skel.point_node, axis))
    s_on, r_on = project_on_polyline(axis_line, points[on_axis_pts])

    # ---- panicle base: the first non-leaf branching beyond the last leaf's collar, and past halfway
    # (where no leaf was found, on a noisy cloud, a spur near the base is no panicle)
    along = AlongAxis(skel, children, points, colors, axis, axis_line, axis_s)
    s_last_leaf = leaves[0].junction_s_mm if leaves else 0.0
    start_index = int(np.searchsorted(axis_s, max(s_last_leaf + params.collar_fit_mm / 2, s_half)))
    panicle_index, first_branch = panicle_branching(along, others, start_index, params, flags["panicle"])
    flag_blade, in_panicle = None, None  # (panicle_and_flag_blade)
    if panicle_index is not None:
        reach = NEAR_AXIS_RADII * float(np.median(r_on[s_on <= max(s_last_leaf, s_half)]))
        s_pb = panicle_base_arc(along, first_branch, panicle_index, s_last_leaf, reach, params, flags["panicle"])
        landmarks["panicle_base"] = point_at_s(axis_line, s_pb)
        panicle_nodes, in_panicle, flag_blade, landmarks["panicle_tip"] = panicle_and_flag_blade(
            along, leaves, panicle_index, s_pb, landmarks["panicle_base"], round_first, params, flags)
        node_organ[panicle_nodes] = ORGANS["panicle"][0]
    s_stem_end = s_pb if panicle_index is not None else float(axis_s[-1])
    if blade_like_run_mm(skel, axis, axis_s, s_stem_end, params) > params.max_blade_like_axis_mm:
        # a blade touching the panicle carried the geodesics to it, and the axis went along the
        # blade: the panicle base, the nodes above the collar and the flag leaf found are in doubt
        flags["panicle"].append("axis_along_blade")
        flags[LEAVES[0]].append("axis_along_blade")

    # ---- nodes: where each sheath starts below its collar, snapped to a dark band or swelling near it;
    # a sheath whose blade is lost counts as a leaf, so the leaves below it keep their numbers
    stem_nodes = np.array([n for n, s in zip(axis, axis_s) if s <= s_stem_end])
    node_organ[stem_nodes] = ORGANS["stem"][0]
    on_stem = np.isin(skel.point_node[on_axis_pts], stem_nodes)
    stem_idx = on_axis_pts[on_stem]
    s_pts, r_pts = s_on[on_stem], r_on[on_stem]
    sheaths = stem_nodes_s(s_pts, r_pts, colors[stem_idx], [leaf.junction_s_mm for leaf in leaves], s_stem_end,
                           params, flags)
    for k, s in enumerate(sorted(sheaths.nodes, reverse=True), start=1):
        landmarks[f"node_{k}"] = point_at_s(axis_line, s)
    names = leaf_names(len(leaves), sheaths, flags)

    # ---- leaves: collar, a blade point and a stem point at the angle arm, tip
    for rank, (leaf, name) in enumerate(zip(leaves, names)):
        node_organ[leaf.nodes] = ORGANS[name][0]
        if name == "other_leaf":
            continue
        traced = rank == 0 and flag_blade is not None
        leaf_pts = points[flag_blade] if traced else points[np.isin(skel.point_node, leaf.nodes)]
        landmarks[f"{name}_collar"] = leaf.collar_mm
        landmarks[f"{name}_blade"] = leaf.collar_mm + params.angle_arm_mm * leaf.direction
        along_stem = stem_direction_at(axis_line, axis_s, leaf.junction_s_mm, params.angle_arm_mm)
        landmarks[f"{name}_stem"] = leaf.collar_mm + params.angle_arm_mm * along_stem
        landmarks[f"{name}_tip"] = _farthest_point(leaf_pts, leaf.collar_mm)
        if leaf.junction_s_mm > s_stem_end:
            flags[name].append("leaf_beyond_panicle_base")
        if np.any(np.diff(skel.geodesic_mm[leaf.path]) > 2 * params.link_mm):  # the midrib jumps a hole
            flags[f"{name}_tip"].append("leaf_broken")
    for rank, name in enumerate(LEAVES):
        if name not in names and rank not in sheaths.bladeless:
            flags[name].append("leaf_not_found")
    # leaves are numbered from the panicle: none, one told by its width alone (no branching seen), or
    # one of few branches may be no panicle; and a flag leaf collar farther below the panicle than
    # a peduncle is exserted may be leaf 2's, the flag leaf lost (in a noisy cloud, or along the panicle).
    # Node 1 is the flag leaf's node, sought below its collar: in doubt with it
    lost_flag_leaf = bool(leaves) and s_stem_end - sheaths.collars[0] > params.max_exsertion_mm
    if panicle_index is None or first_branch is None or "panicle_few_branches" in flags["panicle"] or lost_flag_leaf:
        for name in names:
            if name in LEAVES:
                flags[name].append("leaf_numbering_uncertain")
        if leaves:
            flags["node_1"].append("leaf_numbering_uncertain")

    point_organ = np.where(skel.point_node >= 0, node_organ[np.maximum(skel.point_node, 0)], 0)
    if flag_blade is not None:
        point_organ[in_panicle] = ORGANS["panicle"][0]
        point_organ[flag_blade] = ORGANS[names[0]][0]
    for k, collar in enumerate(sheaths.collars[:3], start=1):
        s_node = landmarks.get(f"node_{k}")
        if s_node is not None:
            s0 = project_on_polyline(axis_line, s_node[None])[0][0]
            point_organ[stem_idx[(s_pts >= s0) & (s_pts <= collar)]] = ORGANS["sheath"][0]
    for s in sheaths.nodes:
        point_organ[stem_idx[np.abs(s_pts - s) <= 2.5]] = ORGANS["node"][0]
    edges = _skeleton_edges(skel, node_organ, axis_line, landmarks, stem_nodes)
    return Organs(landmarks, point_organ, edges, flags)


def _skeleton_edges(skel: Skeleton, node_organ: np.ndarray, axis_line: np.ndarray, landmarks: Landmarks,
                    stem_nodes: np.ndarray) -> list[tuple[np.ndarray, np.ndarray, str]]:
    """Skeleton segments with their organ, plus the extensions to the landmarks at the ends."""
    names = {code: name for name, (code, _) in ORGANS.items()}
    stem = set(stem_nodes.tolist())
    edges = []
    for node, parent in enumerate(skel.parent):
        if parent >= 0 and node not in stem:
            edges.append((skel.positions[parent], skel.positions[node], names[int(node_organ[node])]))
    for a, b in zip(axis_line[:-1], axis_line[1:]):
        edges.append((a, b, "stem"))
    edges.append((landmarks["stem_base"], axis_line[0], "stem"))
    for leaf in LEAVES:
        if f"{leaf}_tip" in landmarks:
            edges.append((landmarks[f"{leaf}_collar"], landmarks[f"{leaf}_blade"], leaf))
    return edges
