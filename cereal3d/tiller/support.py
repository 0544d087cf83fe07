"""The tiller told from the support it hangs from (the clamp, the pole, the frame) on its
skeleton: thin nodes against bulky or grey ones, the stem base next to the clamp, and the stem's
last millimetres given back where the clamp's level sets took them."""

from __future__ import annotations

import numpy as np
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from cereal3d.grid import occupied_cells
from cereal3d.tiller.params import TillerParams
from cereal3d.tiller.principal_axis import principal_axis
from cereal3d.tiller.skeleton import Skeleton, grow_without, node_mean, tree_length


def bulky_points(points: np.ndarray, params: TillerParams) -> np.ndarray:
    """Points inside a bulky neighbourhood: wide and deep within `thick_radius_mm`.

    A stem or sheath is narrow, a blade is flat; a pole, the clamp or a dense panicle are both
    wide and deep. Unlike level-set widths this does not depend on where the geodesics come from.
    """
    step = params.thick_radius_mm / 3
    cells = occupied_cells(points, step)
    centres = points[cells.first]
    tree = cKDTree(points)
    bulky = np.zeros(len(centres), bool)
    for i, nb in enumerate(tree.query_ball_point(centres, params.thick_radius_mm)):
        if len(nb) < 10:
            continue
        w = np.sqrt(12.0 * np.clip(np.linalg.eigvalsh(np.cov(points[nb].T)), 0, None))  # ascending
        bulky[i] = (w[1] >= params.bulky_width_mm) and (w[0] >= params.thick_depth_mm)
    return bulky[cells.inverse]


def thin_nodes(skeleton: Skeleton, params: TillerParams, bulky: np.ndarray, neutral: np.ndarray | None) -> np.ndarray:
    """Nodes that are thin (stem, sheath, blade, rachis): a level-set cross-section that is narrow,
    or wide but flat (a blade), most of their points outside bulky neighbourhoods, and not of a
    neutral colour. Single slices of a stem on a multi-view stereo cloud fail it (stray points
    widen them); `close_thin_gaps` mends those."""
    w = skeleton.widths_mm
    wide_round = (w[:, 0] >= params.thick_mm) & (w[:, 0] < params.blade_flatness * w[:, 1])
    thin = (w[:, 1] <= params.thick_mm) & ~wide_round & (node_mean(skeleton, bulky) < 0.5)
    return thin if neutral is None else thin & ~neutral


def close_thin_gaps(skeleton: Skeleton, node_graph, thin: np.ndarray, params: TillerParams) -> np.ndarray:
    """`thin` with every run of other nodes that spans at most `thin_gap_mm` made thin too.

    On a multi-view stereo cloud single slices of a stem fail the thin test (a few stray or
    wall-coloured points are enough), which would cut the tiller into short pieces; a clamp, a
    pole or a bushy panicle is larger than such a run and stays."""
    other = np.flatnonzero(~thin)
    if len(other) == 0:
        return thin
    _, label = connected_components(node_graph[other][:, other], directed=False)
    closed = thin.copy()
    for lab in np.unique(label):
        nodes = other[label == lab]
        if _extent(skeleton.positions[nodes]) <= params.thin_gap_mm:
            closed[nodes] = True
    return closed


def _extent(points: np.ndarray) -> float:
    """Diagonal of the points' bounding box."""
    return float(np.linalg.norm(points.max(axis=0) - points.min(axis=0)))


def base_and_support(skel: Skeleton, node_graph, tiller_nodes: np.ndarray, thin: np.ndarray,
                     neutral: np.ndarray | None, points: np.ndarray, plant: np.ndarray | None,
                     params: TillerParams) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[str]]:
    """The stem-base end of the thin structure, the support (clamp, pole) nodes to drop, the points
    of theirs that are the stem's end all the same (indices), and flags.

    The thin structure's two ends along its main direction are candidates. The clamp is thick
    material touching the thin structure right at one end; without it, the base is the sparse end
    (the leaves and the panicle hang towards the other end). Only a grey clamp tells the stem's
    end inside it by colour (`plant`: per point, None without colour).
    """
    thick_idx = np.flatnonzero(~thin)
    _, thick_label = connected_components(node_graph[thick_idx][:, thick_idx], directed=False)
    grey = []
    if neutral is not None:
        for lab in np.unique(thick_label):
            nodes = thick_idx[thick_label == lab]
            if neutral[nodes].mean() >= 0.5 and skel.n_points[nodes].sum() >= params.min_component_points:
                grey.append(nodes)
    tiller_nodes, grey = _absorb_grey_stretches(skel, node_graph, tiller_nodes, grey, thin, params)
    pos = skel.positions[tiller_nodes]
    weight = skel.n_points[tiller_nodes].astype(float)
    centre, axis = principal_axis(pos, weights=weight)
    t = (pos - centre) @ axis
    ends = [tiller_nodes[np.argmin(t)], tiller_nodes[np.argmax(t)]]
    if grey:
        return _base_at_grey_clamp(skel, node_graph, tiller_nodes, thin, grey, ends, points, plant, params)
    mean_t = float(np.average(t, weights=weight))
    sparse_end = 0 if mean_t > 0.5 * (t.min() + t.max()) else 1  # the leaves and the panicle weigh the other
    base, support, flags = _base_at_thick_end(skel, node_graph, tiller_nodes, thin, thick_idx, thick_label, ends,
                                              sparse_end, params)
    return skel.positions[ends[base]], support, np.zeros(0, int), flags


def _base_at_grey_clamp(skel: Skeleton, node_graph, tiller_nodes: np.ndarray, thin: np.ndarray,
                        grey: list[np.ndarray], ends: list[int], points: np.ndarray, plant: np.ndarray | None,
                        params: TillerParams) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[str]]:
    """base_and_support where grey parts are left (the support): the stem base is the thin node
    next to the clamp, the grey part nearest an end of the thin structure (a grey blob beside a
    leaf is not where the tiller hangs from)."""
    flags: list[str] = []
    support = np.concatenate(grey)
    end_gap = [float(cKDTree(skel.positions[part]).query(skel.positions[ends])[0].min()) for part in grey]
    clamp = grey[int(np.argmin(end_gap))]
    kept = grow_without(node_graph, tiller_nodes, support)
    tiller = kept[thin[kept]]
    gap = cKDTree(skel.positions[clamp]).query(skel.positions[tiller])[0]
    nearest = tiller[int(np.argmin(gap))]
    if gap.min() > params.end_radius_mm:
        flags.append("clamp_not_found")
    base_pos = skel.positions[nearest]
    cut_off = np.setdiff1d(np.flatnonzero(thin), kept)
    if thin_length_past_clamp(skel, cut_off, skel.positions[tiller], base_pos, params) > params.end_radius_mm:
        flags.append("stem_beyond_clamp")
    run, stem_end = stem_end_in_support(points, plant, np.isin(skel.point_node, support), skel.positions[tiller],
                                        base_pos, params)
    if run > params.end_radius_mm:
        flags.append("stem_base_in_support")
        return base_pos, support, np.zeros(0, int), flags
    return base_pos, support, stem_end, flags


def _base_at_thick_end(skel: Skeleton, node_graph, tiller_nodes: np.ndarray, thin: np.ndarray, thick_idx: np.ndarray,
                       thick_label: np.ndarray, ends: list[int], sparse_end: int, params: TillerParams
                       ) -> tuple[int, np.ndarray, list[str]]:
    """base_and_support without grey parts (no colour, or none grey): which of the two `ends`
    (0 or 1) is the base, the support nodes, and flags. The base is the end that thick material
    touches (within `end_radius_mm`); of two, the one beyond which less thin skeleton lies (the
    panicle, not the clamp, carries thin branches); of none, the sparse end (`sparse_end`),
    flagged clamp_not_found. A base that is not the sparse end is flagged stem_base_end_uncertain."""
    flags: list[str] = []
    touch_thin, touch_thick = node_graph[tiller_nodes][:, thick_idx].nonzero()
    near_end = []
    for end in ends:
        d = np.linalg.norm(skel.positions[tiller_nodes[touch_thin]] - skel.positions[end], axis=1)
        near_end.append(np.unique(thick_label[touch_thick[d <= params.end_radius_mm]]))
    has_thick = [len(n) > 0 for n in near_end]
    beyond = [_thin_length_beyond(skel, node_graph, tiller_nodes, thick_idx[np.isin(thick_label, n)], thin)
              if len(n) else 0.0 for n in near_end]
    if has_thick[0] and has_thick[1]:
        base = int(np.argmin(beyond))
    elif has_thick[0] != has_thick[1]:
        base = 0 if has_thick[0] else 1
        if beyond[base] >= params.min_tiller_mm:
            base = 1 - base
    else:
        base = sparse_end
        flags.append("clamp_not_found")
    if base != sparse_end:
        flags.append("stem_base_end_uncertain")
    return base, thick_idx[np.isin(thick_label, near_end[base])], flags


def _absorb_grey_stretches(skel: Skeleton, node_graph, tiller: np.ndarray, grey: list[np.ndarray],
                           thin: np.ndarray, params: TillerParams) -> tuple[np.ndarray, list[np.ndarray]]:
    """The tiller's thin nodes grown through grey parts that are stretches of the tiller itself,
    and the grey parts left (the support).

    A clamp holds the tiller at its end, so little lies beyond it but the grey frame (and the
    frame's bar fattened with the markers' colours). A shaded or wall-coloured stretch of the stem
    is short and has a good part of the plant beyond it, the panicle at least: a grey part with,
    beyond it (not through the tiller's side or another grey part), more points than it has
    itself and at least `grey_stretch_fraction` x the points on the tiller's side is taken in with
    what lies beyond. The smallest parts are tried first, and the others again against the
    larger tiller, so the frame is judged against the whole plant.
    """
    grey = sorted(grey, key=lambda part: skel.n_points[part].sum())
    while grey:
        side = grow_without(node_graph, tiller, np.concatenate(grey))
        on_side = skel.n_points[side].sum()
        for k, part in enumerate(grey):
            blocked = np.concatenate([side, *(g for j, g in enumerate(grey) if j != k)])
            beyond = grow_without(node_graph, part, blocked)
            beyond = beyond[~np.isin(beyond, blocked) & ~np.isin(beyond, part)]
            n_beyond = skel.n_points[beyond].sum()
            if n_beyond > skel.n_points[part].sum() and n_beyond >= params.grey_stretch_fraction * on_side:
                tiller = np.union1d(tiller, beyond[thin[beyond]])
                del grey[k]
                break
        else:  # no part left to take in: those the tiller goes round are not support either
            limit = params.grey_stretch_fraction * on_side
            support = [part for part in grey if not bridges_tiller(skel, node_graph, part, side, limit, params)]
            return tiller, support
    return tiller, []


def bridges_tiller(skel: Skeleton, node_graph, part: np.ndarray, side: np.ndarray, max_points: float,
                   params: TillerParams) -> bool:
    """Whether a grey part is a stretch inside the tiller: no larger than `max_points`, touching
    the tiller at places at least `thin_gap_mm` apart (its two ends), where the tiller also goes
    round it (a flag leaf against the panicle), and reaching no farther than between those places.
    A clamp touches it at the stem's end, all round the stem, and its arm reaches away."""
    if skel.n_points[part].sum() >= max_points:
        return False
    touching = side[np.asarray(node_graph[part][:, side].sum(axis=0)).ravel() > 0]
    if len(touching) < 2:
        return False
    between = _extent(skel.positions[touching])
    reach = _extent(skel.positions[part])
    return bool(between >= params.thin_gap_mm and reach <= between + params.thin_gap_mm)


def _thin_length_beyond(skel: Skeleton, node_graph, tiller_nodes: np.ndarray, thick_nodes: np.ndarray,
                        thin: np.ndarray) -> float:
    """Thin skeleton length reached through `thick_nodes` without crossing the main thin structure."""
    blocked = np.zeros(node_graph.shape[0], bool)
    blocked[tiller_nodes] = True
    reach = grow_without(node_graph, thick_nodes, np.flatnonzero(blocked))
    reach = reach[~blocked[reach]]
    return tree_length(skel, reach[thin[reach]])


def stem_end_in_support(points: np.ndarray, plant: np.ndarray, in_support: np.ndarray, tiller_nodes_mm: np.ndarray,
                        base: np.ndarray, params: TillerParams) -> tuple[float, np.ndarray]:
    """How far the plant-coloured points of the dropped support (`plant` & `in_support`) go on from
    the stem base along the stem's line (within `base_line_tol_mm` of it, no gap wider than
    `thin_gap_mm`), and those of them that go on without a gap wider than `link_mm` (indices).

    Where the stem enters the clamp, the level sets that hold both are wide and go with the
    clamp, and with them the stem's last few millimetres: the unbroken run is given back to the
    tiller. A run far longer is the end of a stem as thick as the clamp in a noisy cloud, taken
    with it."""
    candidates = np.flatnonzero(plant & in_support)
    beyond, on_line = past_base_on_line(points[candidates], tiller_nodes_mm, base, params)
    order = np.argsort(beyond[on_line])
    candidates, beyond = candidates[on_line][order], beyond[on_line][order]
    n_run = _run_length(beyond, params.thin_gap_mm)
    return (float(beyond[n_run - 1]) if n_run else 0.0), candidates[:_run_length(beyond, params.link_mm)]


def past_base_on_line(positions: np.ndarray, tiller_nodes_mm: np.ndarray, base: np.ndarray,
                      params: TillerParams) -> tuple[np.ndarray, np.ndarray]:
    """How far each position lies past the stem base along the stem's line (the principal axis of
    the tiller's nodes within 3 x `end_radius_mm` of the base, pointing out of the tiller), and
    whether it lies past the base within `base_line_tol_mm` of that line. Nothing is on the line
    where fewer than three nodes give it."""
    near = tiller_nodes_mm[np.linalg.norm(tiller_nodes_mm - base, axis=1) <= 3 * params.end_radius_mm]
    if len(positions) == 0 or len(near) < 3:
        return np.zeros(len(positions)), np.zeros(len(positions), bool)
    _, inwards = principal_axis(near, towards=near.mean(axis=0) - base)
    rel = positions - base
    beyond = -(rel @ inwards)
    across = np.linalg.norm(rel + np.outer(beyond, inwards), axis=1)
    return beyond, (beyond > 0) & (across <= params.base_line_tol_mm)


def thin_length_past_clamp(skel: Skeleton, cut_off: np.ndarray, tiller_nodes_mm: np.ndarray, base: np.ndarray,
                           params: TillerParams) -> float:
    """Length of the thin skeleton cut off from the tiller with the support (`cut_off` nodes) that
    lies on the stem's line past the stem base (past_base_on_line).

    Past a real clamp there is the frame, grey and thick, not more stem. In a noisy cloud a
    stretch of stem can turn grey and thick in pieces; the grey piece nearest the stem's end is
    then taken for the clamp, and the stem beyond it, thin and in line, is cut off."""
    _, on_line = past_base_on_line(skel.positions[cut_off], tiller_nodes_mm, base, params)
    return tree_length(skel, cut_off[on_line])


def _run_length(ahead: np.ndarray, max_gap: float) -> int:
    """How many of the sorted distances `ahead` follow on from 0 with no gap wider than `max_gap`."""
    gaps = np.diff(np.concatenate([[0.0], ahead])) > max_gap
    return int(np.argmax(gaps)) if np.any(gaps) else len(ahead)
