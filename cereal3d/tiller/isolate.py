"""Isolate the tiller from a reconstructed scene: wall, things behind it, clamp and pole, strays.

The scene holds one thin, branching plant hanging from a rigid support in front of a planar wall.
The wall is the dominant plane (RANSAC). The tiller is told from the clamp and the pole by the
width of their geodesic cross-sections: a stem is a few millimetres across and a blade is a flat
strip, while the pole, the clamp (and the bushy panicle) are thick. The stem base is the end of
the thin structure where the clamp sits, or failing that the sparse end: the leaves and the
panicle hang towards the other end.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import open3d as o3d
from scipy.sparse import coo_matrix, csr_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from cereal3d.errors import InputError
from cereal3d.grid import occupied_cells
from cereal3d.tiller.params import TillerParams
from cereal3d.tiller.principal_axis import principal_axis
from cereal3d.tiller.skeleton import Skeleton, components, knn_graph, level_set_skeleton, with_edges


_FILL_TRIM_PERCENT = 2.0  # the plane's extent is taken between these percentiles of its points


@dataclass(frozen=True)
class WallPlane:
    normal: np.ndarray  # unit, pointing to the side the tiller is on
    offset_mm: float  # signed distance of a point x: normal @ x + offset_mm
    n_inliers: int


@dataclass(frozen=True)
class Isolation:
    """The tiller's points and what was removed on the way."""

    points_mm: np.ndarray
    colors: np.ndarray  # float RGB in [0, 1]
    base_mm: np.ndarray  # the stem-base end of the tiller
    wall: WallPlane | None
    n_input: int
    n_wall_or_behind: int
    n_stray: int
    n_support: int
    flags: tuple[str, ...]
    dropped_mm: np.ndarray  # the small pieces dropped as strays (a broken-off blade tip is one)
    colour_gains: np.ndarray | None  # per RGB channel, the wall's white balance (wall_gains), applied or not


def voxel_downsample(points: np.ndarray, colors: np.ndarray, voxel_mm: float) -> tuple[np.ndarray, np.ndarray]:
    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
    cloud.colors = o3d.utility.Vector3dVector(colors)
    down = cloud.voxel_down_sample(voxel_mm)
    return np.asarray(down.points), np.asarray(down.colors)


def fit_wall(points: np.ndarray, params: TillerParams) -> WallPlane | None:
    """The dominant plane (RANSAC, then least squares on its inliers), or None if it is too small."""
    o3d.utility.random.seed(params.seed)
    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
    _, inliers = cloud.segment_plane(params.wall_distance_mm, 3, params.wall_iterations)
    if len(inliers) < params.wall_min_fraction * len(points):
        return None
    inlier_pts = points[inliers]
    centre = inlier_pts.mean(axis=0)
    extents = np.sqrt(12.0 * np.clip(np.linalg.eigvalsh(np.cov((inlier_pts - centre).T)), 0, None))
    if (extents[1] < params.plane_min_extent_mm
            or _plane_fill(inlier_pts - centre, params.plane_fill_cell_mm) < params.plane_min_fill):
        return None  # a strip or a sparse plane through the plant, not a wall
    normal = np.linalg.svd(inlier_pts - centre, full_matrices=False)[2][-1]
    signed = (points - centre) @ normal
    band = (np.abs(signed) > params.front_min_mm) & (np.abs(signed) < params.front_max_mm)
    if np.sum(signed[band] > 0) < np.sum(signed[band] < 0):
        normal = -normal
    return WallPlane(normal, float(-normal @ centre), len(inliers))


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


def brightened(colors: np.ndarray, params: TillerParams) -> np.ndarray:
    """The colours of a dim model brightened so that its brightest (the 99th percentile of each
    point's brightest channel) reach `colour_white_level`; a brighter model, or one without
    colour, as it is. The grey and plant tests compare absolute chroma (max - min of RGB), which
    a dim exposure shrinks along with everything else: at half exposure the plant looks grey."""
    if len(colors) == 0:
        return colors
    level = float(np.percentile(colors.max(axis=1), 99))
    if level <= 0.0 or level >= params.colour_white_level:
        return colors
    return np.clip(colors * (params.colour_white_level / level), 0.0, 1.0)


def wall_gains(colors: np.ndarray, on_wall: np.ndarray) -> np.ndarray | None:
    """Per RGB channel, the gains that make the wall's points (`on_wall`) average grey, or None
    without wall points.

    A wall of many colourful markers averages about grey (the demo's within 5 %), so gains far from
    1 say the photos have a colour cast, which makes a grey support look coloured to the grey and
    plant tests: a cool cast of 3 % (red x 0.97, blue x 1.03) was enough for the bluish grey frame
    bar of a simulated rig to be taken for stem. A wall of one colour, or of a few large patches,
    gives gains far from 1 without any cast."""
    if not on_wall.any():
        return None
    mean = colors[on_wall].mean(axis=0)
    return mean.mean() / mean if mean.min() > 0.0 else None


def colour_usable(colors: np.ndarray, params: TillerParams) -> bool:
    """Whether the model's colours can tell a green-yellow plant from a grey or black support
    (not when it has no colour, or nearly everything is neutral)."""
    chroma = colors.max(axis=1) - colors.min(axis=1)
    return bool(np.mean(chroma < params.support_max_chroma) < 0.9)


def node_mean(skeleton: Skeleton, values: np.ndarray) -> np.ndarray:
    """Mean of a per-point quantity (N or N x k) over each skeleton node's points."""
    m = len(skeleton.parent)
    reached = skeleton.point_node >= 0
    v = values.reshape(len(values), -1)[reached].astype(float)
    sums = np.stack([np.bincount(skeleton.point_node[reached], v[:, a], m) for a in range(v.shape[1])], axis=1)
    mean = sums / np.maximum(skeleton.n_points, 1)[:, None]
    return mean[:, 0] if values.ndim == 1 else mean


def neutral_nodes(skeleton: Skeleton, colors: np.ndarray | None, params: TillerParams) -> np.ndarray | None:
    """Nodes with almost no clearly coloured point (a metal pole, a clamp), or None without colour.

    Clearly coloured is a chroma of at least twice `support_max_chroma`, and a node is support
    when fewer than `support_max_colour_share` of its points are: window matching fattens a stem's
    silhouette with points that carry the background's colour, so a green stem in front of a grey
    wall can have half its points grey, yet many are plainly green; a metal support, even with
    sensor noise in its colours, has hardly any."""
    if colors is None:
        return None
    return node_mean(skeleton, plant_coloured(colors, params).astype(float)) < params.support_max_colour_share


def plant_coloured(colors: np.ndarray, params: TillerParams) -> np.ndarray:
    """Points of a clear colour (chroma at least twice `support_max_chroma`): plant, not grey metal."""
    return (colors.max(axis=1) - colors.min(axis=1)) >= 2 * params.support_max_chroma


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


def _node_graph(skeleton: Skeleton, graph) -> coo_matrix:
    """Node adjacency: two nodes touch where any of their points share a graph edge."""
    coo = graph.tocoo()
    a, b = skeleton.point_node[coo.row], skeleton.point_node[coo.col]
    keep = (a >= 0) & (b >= 0) & (a != b)
    m = len(skeleton.parent)
    return coo_matrix((np.ones(keep.sum()), (a[keep], b[keep])), shape=(m, m)).tocsr()


def _tree_length(skeleton: Skeleton, nodes: np.ndarray) -> float:
    """Total length of the skeleton edges inside a set of nodes."""
    inside = np.zeros(len(skeleton.parent), bool)
    inside[nodes] = True
    child = nodes[(skeleton.parent[nodes] >= 0)]
    child = child[inside[skeleton.parent[child]]]
    return float(np.linalg.norm(skeleton.positions[child] - skeleton.positions[skeleton.parent[child]], axis=1).sum())


@dataclass(frozen=True)
class _ThinStructure:
    component: int
    nodes: np.ndarray
    length_mm: float


def isolate_tiller(points_mm: np.ndarray, colors: np.ndarray, params: TillerParams, what: str) -> Isolation:
    """The tiller's points (one connected structure) and its stem-base end; `what` names the sample.

    Raises InputError when the scene holds no tiller or more than one.
    """
    n_input = len(points_mm)
    if n_input < params.min_component_points:
        raise InputError(what, f"the model has only {n_input} points", "check the dense reconstruction of this sample")
    pts, cols = voxel_downsample(points_mm, brightened(colors, params), params.voxel_mm)
    span = float(np.linalg.norm(np.ptp(np.percentile(pts, [1, 99], axis=0), axis=0)))
    if span < params.min_tiller_mm:
        raise InputError(what, f"the model spans only {span:.3g} units across (1st to 99th percentile of its "
                               f"points), less than a tiller in millimetres (tiller.min_tiller_mm is "
                               f"{params.min_tiller_mm:g})",
                         "the tiller stage reads models in millimetres, as the scale rule writes them: "
                         "convert a model in metres or centimetres (CloudCompare: Edit > Multiply/Scale), "
                         "or check that it holds the whole tiller")
    flags: list[str] = []
    gains = None
    wall = fit_wall(pts, params)
    if wall is None:
        flags.append("wall_not_found")
        front = np.ones(len(pts), bool)
    else:
        signed = pts @ wall.normal + wall.offset_mm
        front = (signed > params.front_min_mm) & (signed < params.front_max_mm)
        gains = wall_gains(cols, np.abs(signed) <= params.wall_distance_mm)
        if gains is not None and params.white_balance == "wall":
            cols = np.clip(cols * gains, 0.0, 1.0)
            if np.abs(gains - 1.0).max() > params.white_balance_flag_above:
                flags.append("colour_cast")
    pts, cols = pts[front], cols[front]
    for _ in range(params.extra_planes):
        keep = _drop_large_plane(pts, params)
        if keep is None:
            break
        pts, cols = pts[keep], cols[keep]
    n_wall = int(n_input - len(pts))
    graph, pieces = tiller_graph(pts, params)
    label = components(graph)
    sizes = np.bincount(label)
    kept = np.flatnonzero(sizes >= params.min_component_points)
    if len(kept) == 0:
        raise InputError(what, f"no connected structure of {params.min_component_points} points or more "
                               "(in front of the wall, if one was found): only scattered points",
                         "check that the model covers the tiller (tiller.front_max_mm, dense reconstruction)")
    structures: list[_ThinStructure] = []
    skeletons: dict[int, tuple[np.ndarray, Skeleton, object]] = {}
    bulky = bulky_points(pts, params)
    use_colour = colour_usable(cols, params)
    if not use_colour:
        flags.append("colour_not_used")
    for comp in kept:
        idx = np.flatnonzero(label == comp)
        sub = graph[idx][:, idx]
        root = _extremity(pts[idx], sub)
        skel = level_set_skeleton(pts[idx], sub, np.array([root]), params.slice_mm)
        neutral = neutral_nodes(skel, cols[idx] if use_colour else None, params)
        node_graph = _node_graph(skel, sub)
        thin = close_thin_gaps(skel, node_graph, thin_nodes(skel, params, bulky[idx], neutral), params)
        skeletons[comp] = (idx, skel, sub, thin, neutral)
        thin_idx = np.flatnonzero(thin)
        _, thin_label = connected_components(node_graph[thin_idx][:, thin_idx], directed=False)
        for lab in np.unique(thin_label):
            nodes = thin_idx[thin_label == lab]
            structures.append(_ThinStructure(int(comp), nodes, _tree_length(skel, nodes)))
    structures.sort(key=lambda s: -s.length_mm)
    if not structures or structures[0].length_mm < params.min_tiller_mm:
        longest = structures[0].length_mm if structures else 0.0
        raise InputError(what, f"no tiller found in front of the wall (longest thin structure {longest:.0f} mm, "
                               f"tiller.min_tiller_mm is {params.min_tiller_mm:g})",
                         "check that the model holds the tiller and that the scale is right")
    main = structures[0]
    rivals = [s for s in structures[1:] if s.component != main.component and s.length_mm >= params.min_tiller_mm
              and s.length_mm >= params.second_tiller_fraction * main.length_mm]
    if rivals:
        main_tree = cKDTree(pts[skeletons[main.component][0]])
        gap = min(float(main_tree.query(pts[skeletons[s.component][0]])[0].min()) for s in rivals)
        raise InputError(what, f"the scene holds {1 + len(rivals)} separate tiller-like structures "
                               f"({', '.join(f'{s.length_mm:.0f} mm' for s in [main, *rivals])} of thin skeleton), "
                               f"{gap:.0f} mm apart at the nearest",
                         "capture one tiller at a time, or crop the model to one tiller in CloudCompare; "
                         "if they are pieces of one tiller, the dense model has a hole wider than "
                         "tiller.auto.fragment_gap_mm there: reconstruct it again, or raise that setting")
    idx, skel, sub, thin, neutral = skeletons[main.component]
    node_graph = _node_graph(skel, sub)
    plant = plant_coloured(cols[idx], params) if use_colour else None
    base_end, support_nodes, stem_end, base_flags = _base_and_support(skel, node_graph, main.nodes, thin, neutral,
                                                                      pts[idx], plant, params)
    flags.extend(base_flags)
    keep_nodes = _grow_without(node_graph, main.nodes, support_nodes)
    in_tiller = np.isin(skel.point_node, keep_nodes)
    in_tiller[stem_end] = True
    tiller_idx = idx[in_tiller]
    if _spans_pieces(pieces[tiller_idx], params.min_component_points):
        flags.append("tiller_fragmented")
    n_support = int(len(idx) - in_tiller.sum()) + int(sum(sizes[c] for c in kept if c != main.component))
    n_stray = int(len(pts) - sizes[kept].sum())
    dropped = pts[~np.isin(label, kept)]
    return Isolation(pts[tiller_idx], cols[tiller_idx], base_end, wall, n_input, n_wall, n_stray, n_support,
                     tuple(flags), dropped, gains)


def tiller_graph(points: np.ndarray, params: TillerParams) -> tuple[csr_matrix, np.ndarray]:
    """The neighbour graph the tiller is followed on, and each point's piece before large holes
    were bridged.

    Small holes (`bridge_mm`) are bridged between any pieces; larger ones (`fragment_gap_mm`) only
    between large pieces. A tiller made of several such pieces is broken (flag tiller_fragmented);
    pieces of the wall or the frame joined elsewhere in the scene are not. Isolation and the
    skeleton use the same graph, so the skeleton reaches every piece isolation kept."""
    graph = bridge_gaps(points, knn_graph(points, params.knn, params.link_mm), params)
    pieces = components(graph)
    return bridge_gaps(points, graph, params, params.fragment_gap_mm, params.min_component_points), pieces


def _spans_pieces(pieces: np.ndarray, min_points: int) -> bool:
    """Whether more than one piece holds at least `min_points` of these points."""
    return int(np.sum(np.bincount(pieces) >= min_points)) > 1


def bridge_gaps(points: np.ndarray, graph, params: TillerParams, bridge_mm: float | None = None,
                min_points: int | None = None):
    """Join pieces split by reconstruction holes: an edge between the closest points of any two
    pieces (of at least `min_points`, default bridge_min_points) that come within `bridge_mm`
    (default tiller.bridge_mm) of each other."""
    bridge_mm = params.bridge_mm if bridge_mm is None else bridge_mm
    label = components(graph)
    sizes = np.bincount(label)
    min_points = params.bridge_min_points if min_points is None else min_points
    pieces = [np.flatnonzero(label == c) for c in np.flatnonzero(sizes >= min_points)]
    if len(pieces) < 2:
        return graph
    trees = [cKDTree(points[p]) for p in pieces]
    lo = np.array([points[p].min(axis=0) for p in pieces])
    hi = np.array([points[p].max(axis=0) for p in pieces])
    edges = []
    for a in range(len(pieces)):
        for b in range(a + 1, len(pieces)):
            if np.any(lo[a] - hi[b] > bridge_mm) or np.any(lo[b] - hi[a] > bridge_mm):
                continue
            d, j = trees[b].query(points[pieces[a]], distance_upper_bound=bridge_mm)
            i = int(np.argmin(d))
            if np.isfinite(d[i]):
                edges.append((int(pieces[a][i]), int(pieces[b][j[i]]), max(float(d[i]), 1e-6)))
    return with_edges(graph, edges)


def _extremity(points: np.ndarray, graph) -> int:
    """A point at the far end of the structure: the geodesically farthest from its most central point."""
    from scipy.sparse.csgraph import dijkstra

    start = int(np.argmin(np.linalg.norm(points - points.mean(axis=0), axis=1)))
    dist = dijkstra(graph, directed=False, indices=start)
    dist[~np.isfinite(dist)] = -1
    return int(np.argmax(dist))


def _drop_large_plane(points: np.ndarray, params: TillerParams) -> np.ndarray | None:
    """Keep-mask without another large plane (the floor, a table) and what lies beyond it, or None
    when the dominant remaining plane is small (a leaf blade is never `plane_min_extent_mm` wide)."""
    if len(points) < 3 * params.min_component_points:
        return None
    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
    o3d.utility.random.seed(params.seed)
    (a, b, c, d), inliers = cloud.segment_plane(params.wall_distance_mm, 3, params.wall_iterations)
    on_plane = points[inliers]
    centre = on_plane.mean(axis=0)
    extents = np.sqrt(12.0 * np.clip(np.linalg.eigvalsh(np.cov((on_plane - centre).T)), 0, None))
    if len(inliers) < params.min_component_points or extents[1] < params.plane_min_extent_mm:
        return None
    if _plane_fill(on_plane - centre, params.plane_fill_cell_mm) < params.plane_min_fill:
        return None  # a sparse plane through thin organs (the leaves of a flat tiller), not a surface
    signed = points @ np.array([a, b, c]) + d
    far_side = np.sign(np.median(signed[np.abs(signed) > params.front_min_mm])) * -1 if np.any(
        np.abs(signed) > params.front_min_mm) else 0
    keep = np.abs(signed) > params.wall_distance_mm
    if far_side:
        keep &= np.sign(signed) != far_side
    return keep


def _plane_fill(offsets: np.ndarray, cell_mm: float) -> float:
    """Share of the plane's extent (in its own axes) that its points cover, on a grid.

    A real wall is reconstructed in patches (only its textured markers match), so the cells are
    coarse, and the extent is taken between the 2nd and 98th percentiles so that a few stray
    inliers far out do not inflate it; a plane through the thin organs of a flat tiller covers
    little of its extent either way.
    """
    axes = np.linalg.svd(offsets, full_matrices=False)[2][:2]
    uv = offsets @ axes.T
    lo, hi = np.percentile(uv, [_FILL_TRIM_PERCENT, 100 - _FILL_TRIM_PERCENT], axis=0)
    uv = uv[np.all((uv >= lo) & (uv <= hi), axis=1)]
    cells = np.floor((uv - lo) / cell_mm).astype(np.int64)
    shape = cells.max(axis=0) + 1
    return len(np.unique(cells[:, 0] * shape[1] + cells[:, 1])) / float(shape[0] * shape[1])


def _thin_length_beyond(skel: Skeleton, node_graph, thin_nodes: np.ndarray, thick_nodes: np.ndarray,
                        thin: np.ndarray) -> float:
    """Thin skeleton length reached through `thick_nodes` without crossing the main thin structure."""
    blocked = np.zeros(node_graph.shape[0], bool)
    blocked[thin_nodes] = True
    reach = _grow_without(node_graph, thick_nodes, np.flatnonzero(blocked))
    reach = reach[~blocked[reach]]
    return _tree_length(skel, reach[thin[reach]])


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
        side = _grow_without(node_graph, tiller, np.concatenate(grey))
        on_side = skel.n_points[side].sum()
        for k, part in enumerate(grey):
            blocked = np.concatenate([side, *(g for j, g in enumerate(grey) if j != k)])
            beyond = _grow_without(node_graph, part, blocked)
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


def _extent(points: np.ndarray) -> float:
    """Diagonal of the points' bounding box."""
    return float(np.linalg.norm(points.max(axis=0) - points.min(axis=0)))


def _grow_without(node_graph, seeds: np.ndarray, blocked: np.ndarray) -> np.ndarray:
    """Nodes connected to `seeds` once the `blocked` nodes are taken out."""
    m = node_graph.shape[0]
    allowed = np.ones(m, bool)
    allowed[blocked] = False
    allowed[seeds] = True
    allowed_idx = np.flatnonzero(allowed)
    _, lab = connected_components(node_graph[allowed_idx][:, allowed_idx], directed=False)
    seed_pos = np.searchsorted(allowed_idx, seeds)
    return allowed_idx[np.isin(lab, np.unique(lab[seed_pos]))]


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
    return _tree_length(skel, cut_off[on_line])


def _run_length(ahead: np.ndarray, max_gap: float) -> int:
    """How many of the sorted distances `ahead` follow on from 0 with no gap wider than `max_gap`."""
    gaps = np.diff(np.concatenate([[0.0], ahead])) > max_gap
    return int(np.argmax(gaps)) if np.any(gaps) else len(ahead)


def _base_and_support(skel: Skeleton, node_graph, thin_nodes: np.ndarray, thin: np.ndarray,
                      neutral: np.ndarray | None, points: np.ndarray, plant: np.ndarray | None,
                      params: TillerParams) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[str]]:
    """The stem-base end of the thin structure, the support (clamp, pole) nodes to drop, the points
    of theirs that are the stem's end all the same (indices), and flags.

    The thin structure's two ends along its main direction are candidates. The clamp is thick
    material touching the thin structure right at one end; without it, the base is the sparse end
    (the leaves and the panicle hang towards the other end). Only a grey clamp tells the stem's
    end inside it by colour (`plant`: per point, None without colour).
    """
    flags: list[str] = []
    thick_idx = np.flatnonzero(~thin)
    _, thick_label = connected_components(node_graph[thick_idx][:, thick_idx], directed=False)
    grey = []
    if neutral is not None:
        for lab in np.unique(thick_label):
            nodes = thick_idx[thick_label == lab]
            if neutral[nodes].mean() >= 0.5 and skel.n_points[nodes].sum() >= params.min_component_points:
                grey.append(nodes)
    thin_nodes, grey = _absorb_grey_stretches(skel, node_graph, thin_nodes, grey, thin, params)
    pos = skel.positions[thin_nodes]
    weight = skel.n_points[thin_nodes].astype(float)
    centre, axis = principal_axis(pos, weights=weight)
    t = (pos - centre) @ axis
    ends = [thin_nodes[np.argmin(t)], thin_nodes[np.argmax(t)]]
    touching = node_graph[thin_nodes][:, thick_idx]
    touch_thin, touch_thick = touching.nonzero()
    near_end = []
    for end in ends:
        d = np.linalg.norm(skel.positions[thin_nodes[touch_thin]] - skel.positions[end], axis=1)
        near_end.append(np.unique(thick_label[touch_thick[d <= params.end_radius_mm]]))
    mean_t = float(np.average(t, weights=weight))
    mass_vote = 0 if mean_t > 0.5 * (t.min() + t.max()) else 1  # the base is the sparse end
    if grey:
        support = np.concatenate(grey)
        # the stem base is the thin node next to the clamp: the grey part nearest an end of the
        # thin structure (a grey blob beside a leaf is not where the tiller hangs from)
        end_gap = [float(cKDTree(skel.positions[part]).query(skel.positions[ends])[0].min()) for part in grey]
        clamp = grey[int(np.argmin(end_gap))]
        kept = _grow_without(node_graph, thin_nodes, support)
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
    else:
        has_thick = [len(n) > 0 for n in near_end]
        beyond = [_thin_length_beyond(skel, node_graph, thin_nodes, thick_idx[np.isin(thick_label, n)], thin)
                  if len(n) else 0.0 for n in near_end]
        if has_thick[0] and has_thick[1]:
            base = int(np.argmin(beyond))  # the panicle, not the clamp, carries thin branches
        elif has_thick[0] != has_thick[1]:
            base = 0 if has_thick[0] else 1
            if beyond[base] >= params.min_tiller_mm:
                base = 1 - base
        else:
            base = mass_vote
            flags.append("clamp_not_found")
        support = thick_idx[np.isin(thick_label, near_end[base])]
    if base != mass_vote:
        flags.append("stem_base_end_uncertain")
    return skel.positions[ends[base]], support, np.zeros(0, int), flags
