"""Organs of an isolated tiller from its level-set skeleton: stem axis, nodes, leaves, panicle.

The skeleton is rooted at the stem base. The main axis follows the straightest round branch at
every fork (cereal3d.tiller.main_axis). Side branches that are long and flat are leaves
(cereal3d.tiller.leaves); the first non-leaf branching beyond the last leaf is the panicle base
(cereal3d.tiller.panicle). Collars and the panicle base are placed where the branch's first
stretch meets the stem axis, since a level set only separates a branch some millimetres after
it leaves (cereal3d.tiller.branches). Nodes are where each leaf's sheath starts, and the panicle
base is the peduncle's neck: steps in the stem's colour or radius along the axis
(cereal3d.tiller.profile). This module puts them together, finds the nodes along the stem,
and labels each point with its organ (`ORGANS`, for organs.ply).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cereal3d.tiller.landmarks import LEAVES, Landmarks
from cereal3d.tiller.branches import side_branches
from cereal3d.tiller.leaves import (join_split_blades, leaf_landmarks, leaf_names, leaves_and_others,
                                    numbering_in_doubt, one_leaf_per_collar)
from cereal3d.tiller.main_axis import blade_like_run_mm, main_axis, smooth_axis, stem_base, stem_start
from cereal3d.tiller.panicle import AlongAxis, find_panicle, panicle_start_s
from cereal3d.tiller.params import TillerParams
from cereal3d.tiller.polyline import NEAR_AXIS_RADII, arc_length, point_at_s, project_on_polyline
from cereal3d.tiller.profile import (Sheaths, band_scores, chromaticity, luminance, node_bands,
                                     nodes_at_sheath_starts)
from cereal3d.tiller.qc_flags import GroupFlags, merge_flags
from cereal3d.tiller.skeleton import Skeleton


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


#: Stem points this close to a node (mm, along the axis) are labelled node in organs.ply.
NODE_LABEL_MM = 2.5

#: The landmark groups that carry QC flags (Organs.flags), and the traits that depend on each
#: (cereal3d.tiller.measure.TRAIT_GROUPS).
FLAG_GROUPS: tuple[str, ...] = ("stem", "panicle", "panicle_tip", "nodes", "node_1", *LEAVES,
                                *(f"{leaf}_tip" for leaf in LEAVES))


@dataclass(frozen=True)
class Organs:
    landmarks: Landmarks
    point_organ: np.ndarray  # organ code per point
    skeleton_edges: list[tuple[np.ndarray, np.ndarray, str]]  # polyline segments and their organ
    flags: GroupFlags  # per landmark group, every one of FLAG_GROUPS
    node_1_rings: tuple[tuple[np.ndarray, float], ...] = ()  # the rings where node 1 was sought: position, score


def find_organs(points: np.ndarray, colors: np.ndarray, skel: Skeleton, params: TillerParams) -> Organs:
    """Landmarks (names as in cereal3d.tiller.landmarks), organ label per point, skeleton, and flags.

    Two second looks, each kept when its axis does not look like a blade and reaches a panicle:
    - where no panicle was found, on an axis that prefers the round branch carrying most of each
      fork's points (a panicle branch merged with the rachis may have carried the axis off it);
    - where the axis went along a blade (flag axis_along_blade), on an axis that prefers round
      branches to flat ones at every fork."""
    children = skel.children()

    def look(round_first: bool = False, dominant_first: bool = False) -> Organs:
        axis = main_axis(skel, children, params, round_first=round_first, dominant_first=dominant_first)
        return organs_along_axis(axis, children, points, colors, skel, params, round_first=round_first)

    organs = look()
    for doubt, prefer in (("panicle_not_found", {"dominant_first": True}), ("axis_along_blade", {"round_first": True})):
        if doubt in organs.flags["panicle"]:
            again = look(**prefer)
            if not {"axis_along_blade", "panicle_not_found"} & set(again.flags["panicle"]):
                organs = again
    return organs


def organs_along_axis(axis: list[int], children: list[list[int]], points: np.ndarray, colors: np.ndarray,
                      skel: Skeleton, params: TillerParams, round_first: bool = False) -> Organs:
    """The organs, given the skeleton's main axis (find_organs) and whether it preferred round
    branches (`round_first`, main_axis)."""
    axis_line = smooth_axis(skel, axis, params)
    start = stem_start(axis_line, params)
    axis, axis_line = axis[start:], axis_line[start:]
    axis_s = arc_length(axis_line)
    flags: GroupFlags = {group: () for group in FLAG_GROUPS}
    node_organ = np.full(len(skel.parent), ORGANS["unassigned"][0])

    leaves, others = leaves_and_others(side_branches(skel, axis, children), skel, axis_line, axis_s, params)
    # the panicle hangs at the axis's far end and is shorter than the stem: it starts past halfway
    s_half = axis_s[-1] / 2
    long_others = [axis_s[b.axis_index] for b in others
                   if b.length_mm >= params.min_panicle_branch_mm and axis_s[b.axis_index] >= s_half]
    s_panicle = panicle_start_s(long_others, params)
    leaves = [leaf for leaf in join_split_blades(leaves, skel, axis, params) if leaf.junction_s_mm < s_panicle]
    leaves = one_leaf_per_collar(leaves, params)

    landmarks: Landmarks = {"stem_base": stem_base(points, axis_line, params)}

    on_axis_pts = np.flatnonzero(np.isin(skel.point_node, axis))
    s_on, r_on = project_on_polyline(axis_line, points[on_axis_pts])

    along = AlongAxis(skel, children, points, colors, axis, axis_line, axis_s)
    panicle, panicle_flags = find_panicle(along, leaves, others, s_half, (s_on, r_on), round_first, params)
    flags = merge_flags(flags, panicle_flags)
    s_stem_end, flag_blade = float(axis_s[-1]), None
    if panicle is not None:
        landmarks["panicle_base"], landmarks["panicle_tip"] = panicle.base, panicle.tip
        node_organ[panicle.nodes] = ORGANS["panicle"][0]
        s_stem_end, flag_blade = panicle.s_base, panicle.flag_blade
    if blade_like_run_mm(skel, axis, axis_s, s_stem_end, params) > params.max_blade_like_axis_mm:
        # a blade touching the panicle carried the geodesics to it, and the axis went along the
        # blade: the panicle base, the nodes above the collar and the flag leaf found are in doubt
        flags = merge_flags(flags, {"panicle": ("axis_along_blade",), LEAVES[0]: ("axis_along_blade",)})

    # ---- nodes: where each sheath starts below its collar, snapped to a dark band or swelling near it;
    # a sheath whose blade is lost counts as a leaf, so the leaves below it keep their numbers
    stem_nodes = np.array([n for n, s in zip(axis, axis_s) if s <= s_stem_end])
    node_organ[stem_nodes] = ORGANS["stem"][0]
    on_stem = np.isin(skel.point_node[on_axis_pts], stem_nodes)
    stem_idx = on_axis_pts[on_stem]
    s_pts, r_pts = s_on[on_stem], r_on[on_stem]
    sheaths, node_flags = stem_nodes_s(s_pts, r_pts, colors[stem_idx], [leaf.junction_s_mm for leaf in leaves],
                                       s_stem_end, params)
    for k, s in enumerate(sorted(sheaths.nodes, reverse=True), start=1):
        landmarks[f"node_{k}"] = point_at_s(axis_line, s)
    names, name_flags = leaf_names(len(leaves), sheaths)
    flags = merge_flags(flags, node_flags, name_flags)

    # ---- leaves: collar, a blade point and a stem point at the angle arm, tip
    for rank, (leaf, name) in enumerate(zip(leaves, names)):
        node_organ[leaf.nodes] = ORGANS[name][0]
        if name == "other_leaf":
            continue
        traced = rank == 0 and flag_blade is not None
        leaf_pts = points[flag_blade] if traced else points[np.isin(skel.point_node, leaf.nodes)]
        landmarks.update({f"{name}_{part}": point
                          for part, point in leaf_landmarks(leaf, leaf_pts, axis_line, axis_s, params).items()})
        if leaf.junction_s_mm > s_stem_end:
            flags = merge_flags(flags, {name: ("leaf_beyond_panicle_base",)})
        if np.any(np.diff(skel.geodesic_mm[leaf.path]) > 2 * params.link_mm):  # the midrib jumps a hole
            flags = merge_flags(flags, {f"{name}_tip": ("leaf_broken",)})
    flags = merge_flags(flags, {name: ("leaf_not_found",) for rank, name in enumerate(LEAVES)
                                if name not in names and rank not in sheaths.bladeless})
    # Node 1 is the flag leaf's node, sought below its collar: in doubt with the numbering
    panicle_sure = (panicle is not None and panicle.first_branch is not None
                    and "panicle_few_branches" not in flags["panicle"])
    if leaves and numbering_in_doubt(panicle_sure, s_stem_end, sheaths, params):
        doubt = {name: ("leaf_numbering_uncertain",) for name in names if name in LEAVES}
        flags = merge_flags(flags, doubt, {"node_1": ("leaf_numbering_uncertain",)})

    point_organ = np.where(skel.point_node >= 0, node_organ[np.maximum(skel.point_node, 0)], 0)
    if flag_blade is not None:
        point_organ[panicle.in_panicle] = ORGANS["panicle"][0]
        point_organ[flag_blade] = ORGANS[names[0]][0]
    _label_sheaths_and_nodes(point_organ, stem_idx, s_pts, sheaths, landmarks, axis_line)
    edges = _skeleton_edges(skel, node_organ, axis_line, landmarks, stem_nodes)
    rings = tuple((point_at_s(axis_line, at), score) for at, score in sheaths.node_1_rings)
    return Organs(landmarks, point_organ, edges, flags, rings)


def _off_collars(bands: list[tuple[float, float]], collars: list[float], params: TillerParams
                 ) -> list[tuple[float, float]]:
    """The bands (arc length, score) farther than `node_band_mm` from every collar (a blade leaving
    the stem widens it there)."""
    return [band for band in bands if all(abs(band[0] - c) > params.node_band_mm for c in collars)]


def stem_nodes_s(s: np.ndarray, radius: np.ndarray, colors: np.ndarray, collars: list[float], s_stem_end: float,
                 params: TillerParams) -> tuple[Sheaths, GroupFlags]:
    """The nodes, and the collars with those of sheaths whose blade is lost, from the stem's points
    along the axis (arc lengths, distances from it, colours) and the leaves' collars: the dark
    bands or swellings, off the collars, placed at each leaf's sheath start
    (nodes_at_sheath_starts). Only the points near the axis count (within NEAR_AXIS_RADII typical
    radii: farther is a leaf alongside). Returns them with their flags (groups nodes and node_1)."""
    close = radius <= NEAR_AXIS_RADII * (float(np.median(radius)) if len(radius) else 0.0)
    s, radius, colors = s[close], radius[close], colors[close]
    scores = band_scores(s, luminance(colors), radius, s_stem_end, params)
    bands = _off_collars(node_bands(scores, params), collars, params)
    swellings = _off_collars(node_bands(scores, params, both=True), collars, params)
    sheaths, flags = nodes_at_sheath_starts([at for at, _ in bands], swellings, collars[:len(LEAVES)], s_stem_end,
                                            len(LEAVES), s, radius, chromaticity(colors), params)
    nodes_flags = []
    if not sheaths.nodes:
        nodes_flags.append("node_not_found")
    elif sheaths.collars and sheaths.collars[0] - max(sheaths.nodes) > params.max_sheath_mm:
        nodes_flags.append("node_1_uncertain")
    if len(sheaths.nodes) < min(len(sheaths.collars), 3):
        nodes_flags.append("nodes_incomplete")
    return sheaths, merge_flags(flags, {"nodes": nodes_flags})


def _label_sheaths_and_nodes(point_organ: np.ndarray, stem_idx: np.ndarray, s_stem: np.ndarray, sheaths: Sheaths,
                             landmarks: Landmarks, axis_line: np.ndarray) -> None:
    """Label in `point_organ` the stem's points (indices `stem_idx`, arc lengths `s_stem`) from each
    of the first three nodes up to its collar as sheath, and those within NODE_LABEL_MM of a
    node as node (for organs.ply)."""
    for k, collar in enumerate(sheaths.collars[:3], start=1):
        s_node = landmarks.get(f"node_{k}")
        if s_node is not None:
            s0 = project_on_polyline(axis_line, s_node[None])[0][0]
            point_organ[stem_idx[(s_stem >= s0) & (s_stem <= collar)]] = ORGANS["sheath"][0]
    for s in sheaths.nodes:
        point_organ[stem_idx[np.abs(s_stem - s) <= NODE_LABEL_MM]] = ORGANS["node"][0]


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
