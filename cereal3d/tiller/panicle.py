"""The panicle: where it leaves the axis (the first branching of non-leaf branches beyond the last
collar), its base at the peduncle's neck (cereal3d.tiller.profile), its points, the flag blade
followed along its own course where it touches the panicle, and the panicle's tip."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from scipy.spatial import cKDTree

from cereal3d.tiller.landmarks import LEAVES
from cereal3d.tiller.blade_trace import traced_blade
from cereal3d.tiller.branches import Branch, branch_origin, level_centroids
from cereal3d.tiller.leaves import Leaf
from cereal3d.tiller.params import TillerParams
from cereal3d.tiller.polyline import NEAR_AXIS_RADII, point_at_s, points_near_axis
from cereal3d.tiller.profile import chromaticity, panicle_base_s
from cereal3d.tiller.qc_flags import GroupFlags, merge_flags
from cereal3d.tiller.skeleton import Skeleton, descendants


class AlongAxis(NamedTuple):
    """What the panicle's searches along the main axis share: the skeleton and its children, the
    cloud, and the axis from the stem's start (its skeleton nodes, smoothed line, arc lengths)."""

    skel: Skeleton
    children: list[list[int]]
    points: np.ndarray
    colors: np.ndarray
    nodes: list[int]
    line: np.ndarray
    s: np.ndarray


class Panicle(NamedTuple):
    """The panicle found along the axis (find_panicle)."""

    first_branch: Branch | None  # None: told by the axis's width alone, no branching seen
    s_base: float  # arc length of its base along the axis
    base: np.ndarray
    tip: np.ndarray
    nodes: np.ndarray  # its skeleton nodes
    in_panicle: np.ndarray  # per point of the cloud
    flag_blade: np.ndarray | None  # the flag blade's points where it was followed along its own course


def find_panicle(along: AlongAxis, leaves: list[Leaf], others: list[Branch], s_half: float,
                 on_axis: tuple[np.ndarray, np.ndarray], round_first: bool, params: TillerParams
                 ) -> tuple[Panicle | None, GroupFlags]:
    """The panicle: its base at the first non-leaf branching beyond the last leaf's collar
    (`leaves`, from the panicle down), and past halfway `s_half` (where no leaf was found, on a
    noisy cloud, a spur near the base is no panicle), placed at the peduncle's neck from the
    axis's points within NEAR_AXIS_RADII typical radii (`on_axis`: the axis nodes' points' arc
    lengths and distances); None when there is none (flagged panicle_not_found). Returns it with
    its flags (groups panicle, panicle_tip and the flag leaf's)."""
    s_last_leaf = leaves[0].junction_s_mm if leaves else 0.0
    start_index = int(np.searchsorted(along.s, max(s_last_leaf + params.collar_fit_mm / 2, s_half)))
    panicle_index, first_branch, branching_flags = panicle_branching(along, others, start_index, params)
    if panicle_index is None:
        return None, {"panicle": branching_flags}
    s_on, r_on = on_axis
    reach = NEAR_AXIS_RADII * float(np.median(r_on[s_on <= max(s_last_leaf, s_half)]))
    s_pb, base_flags = panicle_base_arc(along, first_branch, panicle_index, s_last_leaf, reach, params)
    base = point_at_s(along.line, s_pb)
    (nodes, in_panicle, flag_blade, tip), extent_flags = panicle_and_flag_blade(along, leaves, panicle_index, s_pb,
                                                                                base, round_first, params)
    flags = merge_flags({"panicle": branching_flags + base_flags}, extent_flags)
    return Panicle(first_branch, s_pb, base, tip, nodes, in_panicle, flag_blade), flags


def panicle_start_s(branch_s: list[float], params: TillerParams) -> float:
    """Arc length along the axis where the panicle starts: the first of `min_panicle_branches`
    side branches (`branch_s`, their arc lengths) within `collar_fit_mm`; inf when there is none.

    Used twice: by organs.organs_along_axis, since a long branch beyond the start is a panicle
    branch or the rachis's end, not a leaf (a flag leaf that hangs against the panicle and is
    reached through it was joined to its collar's part before this); and by panicle_branching,
    since beyond the last leaf the start is the panicle's first branching."""
    branch_s = sorted(branch_s)
    for j, s0 in enumerate(branch_s):
        if sum(1 for s in branch_s[j:] if s - s0 <= params.collar_fit_mm) >= params.min_panicle_branches:
            return s0
    return np.inf


def panicle_branching(along: AlongAxis, others: list[Branch], start_index: int, params: TillerParams
                      ) -> tuple[int | None, Branch | None, tuple[str, ...]]:
    """Where the panicle leaves the axis (an index into it) and its first branch: the first
    branching of non-leaf branches from `start_index` on (panicle_start_s). Without one, where the
    axis first grows wider than `panicle_width_mm`, flagged panicle_base_ambiguous, with no branch;
    without that either, (None, None), flagged panicle_not_found. A panicle has many branches: no
    more than `min_panicle_branches` may be the stubs of blades hanging past a panicle that is
    missing (cut off, or not reconstructed), flagged panicle_few_branches. Returns the index, the
    branch and those flags."""
    candidates = sorted((b for b in others
                         if b.axis_index >= start_index and b.length_mm >= params.min_panicle_branch_mm),
                        key=lambda b: (b.axis_index, b.kid))
    s_first = panicle_start_s([along.s[b.axis_index] for b in candidates], params)
    if np.isfinite(s_first):
        few = sum(along.s[b.axis_index] >= s_first for b in candidates) <= params.min_panicle_branches
        first = next(b for b in candidates if along.s[b.axis_index] == s_first)
        return first.axis_index, first, ("panicle_few_branches",) if few else ()
    wide = np.flatnonzero(along.skel.widths_mm[along.nodes, 0] > params.panicle_width_mm)
    wide = wide[wide >= start_index]
    if len(wide):
        return int(wide[0]), None, ("panicle_base_ambiguous",)
    return None, None, ("panicle_not_found",)


def panicle_base_arc(along: AlongAxis, first: Branch | None, panicle_index: int, s_last_leaf: float, reach_mm: float,
                     params: TillerParams) -> tuple[float, tuple[str, ...]]:
    """Arc length of the panicle base: where the first branch's first stretch meets the axis
    (a branch at a small angle meets it far back, ill-defined: it separates from the axis within
    `collar_fit_mm` of where it leaves), or the branching itself without a branch; then placed by
    the peduncle's colour change or narrowing (panicle_base_s), from its points within `reach_mm`
    of the axis. Returns it with its flags."""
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
                          s_pb, params)


def panicle_and_flag_blade(along: AlongAxis, leaves: list[Leaf], panicle_index: int, s_pb: float, base: np.ndarray,
                           round_first: bool, params: TillerParams
                           ) -> tuple[tuple[np.ndarray, np.ndarray, np.ndarray | None, np.ndarray], GroupFlags]:
    """The panicle's skeleton nodes (everything from the panicle base on that is not a leaf; stubs
    off the peduncle are not), its points (mask), the flag blade's points where it was followed
    along its own course (None when it was not), and the panicle's tip; with the flags of the
    panicle's tip and the flag leaf."""
    skel, points = along.skel, along.points
    leaf_nodes = np.concatenate([leaf.nodes for leaf in leaves]) if leaves else np.array([], int)
    first = min(panicle_index, int(np.searchsorted(along.s, s_pb - params.node_band_mm)))
    panicle_nodes = descendants(along.nodes[first], along.children)
    peduncle = np.array([n for n, s_ in zip(along.nodes, along.s) if s_ < s_pb], int)
    panicle_nodes = panicle_nodes[~np.isin(panicle_nodes, leaf_nodes) & ~np.isin(panicle_nodes, peduncle)]
    in_panicle = np.isin(skel.point_node, panicle_nodes)
    in_leaves = np.isin(skel.point_node, leaf_nodes)
    in_flag = np.isin(skel.point_node, leaves[0].nodes) if leaves else np.zeros(len(points), bool)
    flag_blade = None
    flags: dict[str, list[str]] = {"panicle_tip": [], LEAVES[0]: []}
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
    return (panicle_nodes, in_panicle, flag_blade, tip), {group: tuple(f) for group, f in flags.items()}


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
