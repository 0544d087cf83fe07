"""Isolate the tiller from a reconstructed scene: wall, things behind it, clamp and pole, strays.

The scene holds one thin, branching plant hanging from a rigid support in front of a planar wall.
The wall is the dominant plane (RANSAC; cereal3d.tiller.planes). The tiller is told from the clamp
and the pole by the width of their geodesic cross-sections and by colour
(cereal3d.tiller.support, cereal3d.tiller.colours): a stem is a few millimetres across and a blade
is a flat strip, while the pole, the clamp (and the bushy panicle) are thick. The stem base is the
end of the thin structure where the clamp sits, or failing that the sparse end: the leaves and
the panicle hang towards the other end (cereal3d.tiller.support). The neighbour graph the tiller
is followed on, with its holes bridged, is built here too (`tiller_graph`, `bridge_gaps`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import open3d as o3d
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components, dijkstra
from scipy.spatial import cKDTree

from cereal3d.errors import InputError
from cereal3d.tiller.colours import brightened, colour_usable, neutral_nodes, plant_coloured, wall_gains
from cereal3d.tiller.params import TillerParams
from cereal3d.tiller.planes import WallPlane, drop_large_plane, fit_wall
from cereal3d.tiller.skeleton import (Skeleton, components, grow_without, knn_graph, level_set_skeleton,
                                      node_adjacency, tree_length, with_edges)
from cereal3d.tiller.support import base_and_support, bulky_points, close_thin_gaps, thin_nodes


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
    colour_gains: np.ndarray | None  # per RGB channel, the wall's white balance (colours.wall_gains), applied or not


@dataclass(frozen=True)
class _ThinStructure:
    component: int
    nodes: np.ndarray
    length_mm: float


@dataclass(frozen=True)
class _Component:
    """A connected piece of the scene, skeletonised from one of its ends."""

    idx: np.ndarray  # its points (indices into the scene's)
    skel: Skeleton
    graph: csr_matrix  # its points' neighbour graph
    node_graph: csr_matrix  # its skeleton nodes' adjacency
    thin: np.ndarray  # per node: thin (stem, sheath, blade, rachis)
    neutral: np.ndarray | None  # per node: grey (support); None without colour


def isolate_tiller(points_mm: np.ndarray, colors: np.ndarray, params: TillerParams, what: str) -> Isolation:
    """The tiller's points (one connected structure) and its stem-base end; `what` names the sample.

    Raises InputError when the scene holds no tiller or more than one.
    """
    n_input = len(points_mm)
    if n_input < params.min_component_points:
        raise InputError(what, f"the model has only {n_input} points", "check the dense reconstruction of this sample")
    pts, cols = voxel_downsample(points_mm, brightened(colors, params), params.voxel_mm)
    _check_millimetres(pts, params, what)
    pts, cols, wall, gains, wall_flags = _in_front_of_wall(pts, cols, params)
    flags = list(wall_flags)
    n_wall = int(n_input - len(pts))
    graph, pieces = tiller_graph(pts, params)
    label = components(graph)
    sizes = np.bincount(label)
    kept = np.flatnonzero(sizes >= params.min_component_points)
    if len(kept) == 0:
        raise InputError(what, f"no connected structure of {params.min_component_points} points or more "
                               "(in front of the wall, if one was found): only scattered points",
                         "check that the model covers the tiller (tiller.front_max_mm, dense reconstruction)")
    bulky = bulky_points(pts, params)
    use_colour = colour_usable(cols, params)
    if not use_colour:
        flags.append("colour_not_used")
    parts = {int(c): _skeletonised(np.flatnonzero(label == c), pts, cols if use_colour else None, graph, bulky, params)
             for c in kept}
    main = _the_tiller(parts, pts, params, what)
    part = parts[main.component]
    plant = plant_coloured(cols[part.idx], params) if use_colour else None
    base_end, support_nodes, stem_end, base_flags = base_and_support(part.skel, part.node_graph, main.nodes, part.thin,
                                                                     part.neutral, pts[part.idx], plant, params)
    flags.extend(base_flags)
    keep_nodes = grow_without(part.node_graph, main.nodes, support_nodes)
    in_tiller = np.isin(part.skel.point_node, keep_nodes)
    in_tiller[stem_end] = True
    tiller_idx = part.idx[in_tiller]
    if _spans_pieces(pieces[tiller_idx], params.min_component_points):
        flags.append("tiller_fragmented")
    n_support = int(len(part.idx) - in_tiller.sum()) + int(sum(sizes[c] for c in kept if c != main.component))
    n_stray = int(len(pts) - sizes[kept].sum())
    dropped = pts[~np.isin(label, kept)]
    return Isolation(pts[tiller_idx], cols[tiller_idx], base_end, wall, n_input, n_wall, n_stray, n_support,
                     tuple(flags), dropped, gains)


def _check_millimetres(pts: np.ndarray, params: TillerParams, what: str) -> None:
    """A clear error for a model too small to hold a tiller in millimetres (one in metres)."""
    span = float(np.linalg.norm(np.ptp(np.percentile(pts, [1, 99], axis=0), axis=0)))
    if span < params.min_tiller_mm:
        raise InputError(what, f"the model spans only {span:.3g} units across (1st to 99th percentile of its "
                               f"points), less than a tiller in millimetres (tiller.min_tiller_mm is "
                               f"{params.min_tiller_mm:g})",
                         "the tiller stage reads models in millimetres, as the scale rule writes them: "
                         "convert a model in metres or centimetres (CloudCompare: Edit > Multiply/Scale), "
                         "or check that it holds the whole tiller")


def _in_front_of_wall(pts: np.ndarray, cols: np.ndarray, params: TillerParams
                      ) -> tuple[np.ndarray, np.ndarray, WallPlane | None, np.ndarray | None, tuple[str, ...]]:
    """The points in front of the wall (all of them, flagged wall_not_found, without one) less
    up to `extra_planes` other large planes, their colours (white-balanced on the wall's with
    `white_balance: wall`), the wall, the wall's gains (colours.wall_gains), and the flags."""
    gains = None
    flags: list[str] = []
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
        keep = drop_large_plane(pts, params)
        if keep is None:
            break
        pts, cols = pts[keep], cols[keep]
    return pts, cols, wall, gains, tuple(flags)


def _skeletonised(idx: np.ndarray, pts: np.ndarray, cols: np.ndarray | None, graph: csr_matrix, bulky: np.ndarray,
                  params: TillerParams) -> _Component:
    """The connected piece of points `idx`, skeletonised from its far end, with its thin and
    neutral nodes (`cols` None: colour not used)."""
    sub = graph[idx][:, idx]
    skel = level_set_skeleton(pts[idx], sub, np.array([_extremity(pts[idx], sub)]), params.slice_mm)
    neutral = neutral_nodes(skel, None if cols is None else cols[idx], params)
    node_graph = node_adjacency(skel, sub)
    thin = close_thin_gaps(skel, node_graph, thin_nodes(skel, params, bulky[idx], neutral), params)
    return _Component(idx, skel, sub, node_graph, thin, neutral)


def _thin_structures(component: int, part: _Component) -> list[_ThinStructure]:
    """The connected runs of thin nodes of a piece, each with its skeleton length."""
    thin_idx = np.flatnonzero(part.thin)
    _, thin_label = connected_components(part.node_graph[thin_idx][:, thin_idx], directed=False)
    return [_ThinStructure(component, nodes, tree_length(part.skel, nodes))
            for nodes in (thin_idx[thin_label == lab] for lab in np.unique(thin_label))]


def _the_tiller(parts: dict[int, _Component], pts: np.ndarray, params: TillerParams, what: str) -> _ThinStructure:
    """The longest thin structure of the scene's pieces. Raises InputError when it is shorter than
    `min_tiller_mm` (no tiller), or when another piece holds one nearly as long (two tillers)."""
    structures = sorted((s for c, part in parts.items() for s in _thin_structures(c, part)), key=lambda s: -s.length_mm)
    if not structures or structures[0].length_mm < params.min_tiller_mm:
        longest = structures[0].length_mm if structures else 0.0
        raise InputError(what, f"no tiller found in front of the wall (longest thin structure {longest:.0f} mm, "
                               f"tiller.min_tiller_mm is {params.min_tiller_mm:g})",
                         "check that the model holds the tiller and that the scale is right")
    main = structures[0]
    rivals = [s for s in structures[1:] if s.component != main.component and s.length_mm >= params.min_tiller_mm
              and s.length_mm >= params.second_tiller_fraction * main.length_mm]
    if rivals:
        main_tree = cKDTree(pts[parts[main.component].idx])
        gap = min(float(main_tree.query(pts[parts[s.component].idx])[0].min()) for s in rivals)
        raise InputError(what, f"the scene holds {1 + len(rivals)} separate tiller-like structures "
                               f"({', '.join(f'{s.length_mm:.0f} mm' for s in [main, *rivals])} of thin skeleton), "
                               f"{gap:.0f} mm apart at the nearest",
                         "capture one tiller at a time, or crop the model to one tiller in CloudCompare; "
                         "if they are pieces of one tiller, the dense model has a hole wider than "
                         "tiller.auto.isolation.fragment_gap_mm there: reconstruct it again, or raise that setting")
    return main


def voxel_downsample(points: np.ndarray, colors: np.ndarray, voxel_mm: float) -> tuple[np.ndarray, np.ndarray]:
    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
    cloud.colors = o3d.utility.Vector3dVector(colors)
    down = cloud.voxel_down_sample(voxel_mm)
    return np.asarray(down.points), np.asarray(down.colors)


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


def _spans_pieces(pieces: np.ndarray, min_points: int) -> bool:
    """Whether more than one piece holds at least `min_points` of these points."""
    return int(np.sum(np.bincount(pieces) >= min_points)) > 1


def _extremity(points: np.ndarray, graph) -> int:
    """A point at the far end of the structure: the geodesically farthest from its most central point."""
    start = int(np.argmin(np.linalg.norm(points - points.mean(axis=0), axis=1)))
    dist = dijkstra(graph, directed=False, indices=start)
    dist[~np.isfinite(dist)] = -1
    return int(np.argmax(dist))
