"""The leaves among the side branches (long, and flat and wide like a blade, or longer than any
panicle branch), their collars and first stretches, blades that the skeleton split in two made
whole, their landmarks (collar, the leaf angle's points, tip), and their numbering from the
panicle down."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cereal3d.tiller.landmarks import LEAVES
from cereal3d.tiller.blade_trace import first_stretch, trace_course
from cereal3d.tiller.branches import Branch, branch_origin, level_centroids
from cereal3d.tiller.main_axis import blade_like
from cereal3d.tiller.params import TillerParams
from cereal3d.tiller.polyline import point_at_s, project_on_polyline
from cereal3d.tiller.principal_axis import principal_axis
from cereal3d.tiller.profile import Sheaths
from cereal3d.tiller.qc_flags import GroupFlags
from cereal3d.tiller.skeleton import Skeleton


@dataclass(frozen=True)
class Leaf:
    """A side branch taken for a leaf: its skeleton, where it joins the stem, its collar and the
    direction of its blade's first stretch."""

    nodes: np.ndarray  # skeleton nodes of the leaf's subtree
    path: np.ndarray  # skeleton nodes from the junction to the tip (the midrib)
    junction_s_mm: float  # arc length along the stem axis where the leaf joins
    collar_mm: np.ndarray
    direction: np.ndarray  # unit direction of the blade's first stretch
    length_mm: float


def leaves_and_others(branches: list[Branch], skel: Skeleton, axis_line: np.ndarray, axis_s: np.ndarray,
                       params: TillerParams) -> tuple[list[Leaf], list[Branch]]:
    """The side branches that are leaves, each with its collar and blade direction, and the others."""
    leaves: list[Leaf] = []
    others: list[Branch] = []
    for branch in branches:
        if _is_leaf(skel, branch.path, branch.length_mm, params):
            fit = level_centroids(skel, branch.nodes, skel.level[branch.kid], params.collar_fit_mm / params.slice_mm)
            _, s_cross, _, _ = branch_origin(axis_line, clear_of_junction(fit, params))
            direction = principal_axis(fit, towards=fit[-1] - fit[0])[1]
            s_collar = collar_s(s_cross, float(axis_s[branch.axis_index]))
            leaves.append(Leaf(branch.nodes, branch.path, s_collar, point_at_s(axis_line, s_collar), direction,
                               branch.length_mm))
        else:
            others.append(branch)
    return leaves, others


def clear_of_junction(fit: np.ndarray, params: TillerParams) -> np.ndarray:
    """A leaf's first-stretch centroids `fit` from past the last of those within
    `junction_slices_mm` of its junction that lies more than `junction_offline_mm` off the line
    through the ones beyond.

    Just past the junction the blade's slice may hold part of its section only (the part nearest
    the stem is still in the stem's slice), which pulls its centroid a few millimetres off the
    midline. The line's crossing with the axis moves by that offset over tan(angle): at 9 degrees a
    first centroid 5 mm off put a hand-built flag leaf's collar 12 mm late and its length 5.4 %
    short, unflagged. The blade's direction is still fitted to every centroid: leaving them out of
    it made the bench's leaf angles worse (MAE 0.27 -> 0.32 degrees for the flag leaf, 0.22 -> 0.44
    for the third)."""
    n = int(round(params.junction_slices_mm / params.slice_mm))
    if n == 0 or len(fit) < n + 3:
        return fit
    centre, direction = principal_axis(fit[n:], towards=fit[-1] - fit[n])
    off = np.linalg.norm(np.cross(fit[:n] - centre, direction), axis=1)
    outside = np.flatnonzero(off > params.junction_offline_mm)
    return fit[outside[-1] + 1:] if len(outside) else fit


def _is_leaf(skel: Skeleton, path: np.ndarray, length_mm: float, params: TillerParams) -> bool:
    """A side branch is a leaf when it is long and flat and wide (a blade), or when it is longer
    than `long_leaf_mm` whatever its section: multi-view stereo often keeps only a strip of a
    smooth blade, and no spikelet or panicle branch is that long."""
    if length_mm < params.min_leaf_mm or len(path) < 4:
        return False
    return length_mm >= params.long_leaf_mm or blade_like(skel, path, params)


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


def join_split_blades(leaves: list[Leaf], skel: Skeleton, axis: list[int], params: TillerParams) -> list[Leaf]:
    """Leaves with a blade that the skeleton split in two made whole again.

    A blade that hangs against the panicle (a flag leaf at a small angle) is reached by the
    geodesics through the panicle where it touches it, so its lower part becomes a side branch of
    its own, farther along the axis. It starts where the upper part, from the collar, ends: a
    branch whose path passes within `collar_fit_mm` / 2 of another leaf's tip is that leaf's
    continuation, and the two are one leaf from the upper part's collar. Where the level sets
    held the blade with panicle branches between its parts, the continuation starts farther from
    the upper part's tip, but lies on the upper part's own course past that tip (blade_trace,
    never taking the `axis`'s nodes): `ON_COURSE_SHARE` of its path within `collar_fit_mm` / 2
    of it.
    """
    leaves = sorted(leaves, key=lambda leaf: leaf.junction_s_mm)
    reach = params.collar_fit_mm / 2
    joined: list[Leaf] = []
    for leaf in leaves:
        for k, upper in enumerate(joined):
            if leaf.junction_s_mm <= upper.junction_s_mm:
                continue
            tip = skel.positions[upper.path[-1]]
            gap = np.linalg.norm(skel.positions[leaf.path] - tip, axis=1)
            if gap.min() <= reach or _on_course(leaf, upper, skel, axis, params):
                rest = skel.geodesic_mm[leaf.path[-1]] - skel.geodesic_mm[leaf.path[int(np.argmin(gap))]]
                joined[k] = Leaf(np.union1d(upper.nodes, leaf.nodes),
                                 np.concatenate([upper.path, leaf.path]), upper.junction_s_mm,
                                 upper.collar_mm, upper.direction, upper.length_mm + rest)
                break
        else:
            joined.append(leaf)
    return joined


#: Share of a branch's path within `collar_fit_mm` / 2 of a leaf's course for the branch to be
#: the rest of that leaf's blade (join_split_blades).
ON_COURSE_SHARE = 0.9


def _on_course(leaf: Leaf, upper: Leaf, skel: Skeleton, axis: list[int], params: TillerParams) -> bool:
    """Whether `leaf`'s path lies on the course of `upper`'s blade, followed from its first
    `collar_fit_mm` (blade_trace.trace_course), and past `upper`'s tip (not along `upper`)."""
    first = first_stretch(skel, upper.path, params)
    if len(first) < 2:
        return False
    course = trace_course(skel, first, np.asarray(axis, dtype=int), params)
    if len(course) < 2:
        return False
    reach = params.collar_fit_mm / 2
    s, distance = project_on_polyline(course, skel.positions[leaf.path])
    s_tip, _ = project_on_polyline(course, skel.positions[upper.path[-1:]])
    return bool(np.mean((distance <= reach) & (s >= s_tip[0] - reach)) >= ON_COURSE_SHARE)


def one_leaf_per_collar(leaves: list[Leaf], params: TillerParams) -> list[Leaf]:
    """The leaves from the panicle down, keeping the longest of those whose collars are closer
    than `node_min_internode_mm` (one collar holds one blade; the rest split off it)."""
    kept: list[Leaf] = []
    for leaf in sorted(leaves, key=lambda leaf: -leaf.length_mm):
        if all(abs(leaf.junction_s_mm - k.junction_s_mm) >= params.node_min_internode_mm for k in kept):
            kept.append(leaf)
    return sorted(kept, key=lambda leaf: -leaf.junction_s_mm)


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


def leaf_landmarks(leaf: Leaf, leaf_pts: np.ndarray, axis_line: np.ndarray, axis_s: np.ndarray,
                   params: TillerParams) -> dict[str, np.ndarray]:
    """A leaf's landmarks by part: its collar, a point on its blade and one on the stem, each
    `angle_arm_mm` from the collar (the leaf angle's three points), and its tip, the farthest of
    its points `leaf_pts`."""
    along_stem = stem_direction_at(axis_line, axis_s, leaf.junction_s_mm, params.angle_arm_mm)
    return {"collar": leaf.collar_mm, "blade": leaf.collar_mm + params.angle_arm_mm * leaf.direction,
            "stem": leaf.collar_mm + params.angle_arm_mm * along_stem, "tip": farthest_point(leaf_pts, leaf.collar_mm)}


def farthest_point(points: np.ndarray, origin: np.ndarray) -> np.ndarray:
    """The point farthest from `origin`: a blade's tip. A blade tapers to a point that multi-view
    stereo loses the last millimetres of, so any averaging over the farthest points only shortens
    it more (the mean of the five farthest put tips 1 to 3 mm farther in); a stray point beyond
    the tip by more than `link_mm` is a piece of its own, dropped when the tiller is isolated."""
    return points[int(np.argmax(np.linalg.norm(points - origin, axis=1)))]


def numbering_in_doubt(panicle_sure: bool, s_stem_end: float, sheaths: Sheaths, params: TillerParams) -> bool:
    """Whether the leaves' numbering from the panicle down is in doubt (given that leaves were
    found): without a sure panicle (none found, one told by its width alone with no branching
    seen, or one of few branches: `panicle_sure` False) the first leaf may be no flag leaf; and a
    flag collar farther below the panicle base (`s_stem_end`) than a peduncle is exserted
    (`max_exsertion_mm`) may be leaf 2's, the flag leaf lost (in a noisy cloud, or along the
    panicle)."""
    return not panicle_sure or s_stem_end - sheaths.collars[0] > params.max_exsertion_mm


def leaf_names(n_leaves: int, sheaths: Sheaths) -> tuple[list[str], GroupFlags]:
    """The names of the leaves found, from the panicle down, leaving out the ranks of the sheaths
    whose blade is lost (flagged `blade_lost`; the leaves below them `renumbered_past_lost_blade`):
    past the third, "other_leaf". From a rank where such a sheath may be on, the leaves (and, from
    the flag leaf on, node 1, sought below the flag collar) are flagged `leaf_numbering_uncertain`.
    Returns the names and those flags."""
    bladeless = sheaths.bladeless
    ranks = [r for r in range(n_leaves + len(bladeless)) if r not in bladeless][:n_leaves]
    flags: dict[str, list[str]] = {leaf: [] for leaf in LEAVES}
    for rank in bladeless:
        if rank < len(LEAVES):
            flags[LEAVES[rank]].append("blade_lost")
    for rank in ranks:
        if rank < len(LEAVES) and any(lost < rank for lost in bladeless):
            flags[LEAVES[rank]].append("renumbered_past_lost_blade")
        if rank < len(LEAVES) and any(doubt <= rank for doubt in sheaths.doubtful):
            flags[LEAVES[rank]].append("leaf_numbering_uncertain")
    node_1 = ("leaf_numbering_uncertain",) if 0 in sheaths.doubtful else ()
    names = [LEAVES[r] if r < len(LEAVES) else "other_leaf" for r in ranks]
    return names, {**{leaf: tuple(f) for leaf, f in flags.items()}, "node_1": node_1}
