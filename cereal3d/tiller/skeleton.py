"""Skeleton of a point cloud from geodesic level sets on a k-nearest-neighbour graph.

The level-set method (Verroust & Lazarus 2000; Xu et al. 2007 for plants): geodesic distances
from a root point are cut into slices; each connected piece of a slice becomes a skeleton node at
its centroid, linked to the piece of the previous slice it grew from. It needs no surface normals
and follows thin, curved organs, which is what a tiller is made of.

Also the graph the skeleton is built on (`knn_graph`, `with_edges`, `components`) and helpers on
sets of its nodes (`descendants`, `node_mean`, `node_adjacency`, `tree_length`, `grow_without`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix, csr_matrix
from scipy.sparse.csgraph import connected_components, dijkstra
from scipy.spatial import cKDTree


def knn_graph(points: np.ndarray, k: int, max_edge_mm: float) -> csr_matrix:
    """Symmetric kNN graph weighted by Euclidean length; edges longer than `max_edge_mm` dropped."""
    n = len(points)
    k = min(k, n - 1)
    if k < 1:
        return csr_matrix((n, n))
    dist, idx = cKDTree(points).query(points, k=k + 1)
    rows = np.repeat(np.arange(n), k)
    cols, w = idx[:, 1:].ravel(), dist[:, 1:].ravel()
    keep = w <= max_edge_mm
    rows, cols, w = rows[keep], cols[keep], np.maximum(w[keep], 1e-6)
    directed = coo_matrix((w, (rows, cols)), shape=(n, n)).tocsr()
    return directed.maximum(directed.T).tocsr()


def with_edges(graph: csr_matrix, edges: list[tuple[int, int, float]]) -> csr_matrix:
    """The graph with extra edges (point, point, length), added both ways."""
    if not edges:
        return graph
    a, b, w = (list(column) for column in zip(*edges))
    extra = coo_matrix((w + w, (a + b, b + a)), shape=graph.shape).tocsr()
    return (graph + extra).tocsr()


def components(graph: csr_matrix) -> np.ndarray:
    """Connected-component label per point, largest component first (label 0)."""
    _, labels = connected_components(graph, directed=False)
    order = np.argsort(-np.bincount(labels), kind="stable")
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    return rank[labels]


@dataclass(frozen=True)
class Skeleton:
    """A tree of level-set nodes. Arrays are per node unless named per point."""

    positions: np.ndarray  # (M, 3) centroid of each node's points
    parent: np.ndarray  # (M,) parent node, -1 for a root
    level: np.ndarray  # (M,) slice index
    geodesic_mm: np.ndarray  # (M,) mean geodesic distance of the node's points from the root
    n_points: np.ndarray  # (M,)
    widths_mm: np.ndarray  # (M, 3) uniform-equivalent widths along the principal axes, descending
    point_node: np.ndarray  # (N,) node of each point, -1 where the root does not reach
    point_geodesic_mm: np.ndarray  # (N,)

    def children(self) -> list[list[int]]:
        kids: list[list[int]] = [[] for _ in range(len(self.parent))]
        for node, parent in enumerate(self.parent):
            if parent >= 0:
                kids[parent].append(node)
        return kids

    def path_to_root(self, node: int) -> list[int]:
        path = [node]
        while self.parent[path[-1]] >= 0:
            path.append(int(self.parent[path[-1]]))
        return path


def level_set_skeleton(points: np.ndarray, graph: csr_matrix, sources: np.ndarray,
                       slice_mm: float, phase_mm: float = 0.0) -> Skeleton:
    """Level-set skeleton of the points reachable from `sources` (point indices) on `graph`, its
    slices cut at geodesic distances phase_mm + k * slice_mm (0 <= phase_mm < slice_mm; the
    pieces below the first cut are level 0)."""
    dist, pred, _ = dijkstra(graph, directed=False, indices=sources, min_only=True, return_predecessors=True)
    reached = np.isfinite(dist)
    cut = np.floor((np.where(reached, dist, 0) - phase_mm) / slice_mm) + (phase_mm > 0)
    level = np.where(reached, cut, -1).astype(int)
    coo = graph.tocoo()
    same = (level[coo.row] == level[coo.col]) & (level[coo.row] >= 0)
    intra = csr_matrix((np.ones(same.sum()), (coo.row[same], coo.col[same])), shape=graph.shape)
    _, piece = connected_components(intra, directed=False)
    point_node = np.full(len(points), -1)
    uniq, point_node[reached] = np.unique(piece[reached], return_inverse=True)
    m = len(uniq)
    n_points = np.bincount(point_node[reached], minlength=m)
    idx = point_node[reached]
    p = points[reached]
    centroid = np.stack([np.bincount(idx, p[:, a], m) for a in range(3)], axis=1) / n_points[:, None]
    d = p - centroid[idx]
    cov = np.zeros((m, 3, 3))
    for a in range(3):
        for b in range(a, 3):
            cov[:, a, b] = cov[:, b, a] = np.bincount(idx, d[:, a] * d[:, b], m) / n_points
    widths = np.sqrt(12.0 * np.clip(np.linalg.eigvalsh(cov)[:, ::-1], 0, None))
    node_level = np.zeros(m, int)
    node_level[idx] = level[reached]
    geodesic = np.bincount(idx, dist[reached], m) / n_points
    parent = _parents(point_node, pred, node_level, n_points)
    return Skeleton(centroid, parent, node_level, geodesic, n_points, widths, point_node,
                    np.where(reached, dist, np.inf))


def _parents(point_node: np.ndarray, pred: np.ndarray, node_level: np.ndarray, n_points: np.ndarray) -> np.ndarray:
    """Each node's parent: the lower-slice node that most of its points' shortest paths come from."""
    m = len(n_points)
    has = (pred >= 0) & (point_node >= 0)
    child = point_node[has]
    par = point_node[pred[has]]
    cross = (child != par) & (node_level[par] < node_level[child])
    child, par = child[cross], par[cross]
    parent = np.full(m, -1)
    if len(child):
        votes = coo_matrix((np.ones(len(child)), (child, par)), shape=(m, m)).tocsr()
        has_parent = np.diff(votes.indptr) > 0
        parent[has_parent] = np.asarray(votes[has_parent].argmax(axis=1)).ravel()
    return parent


def subtree_sizes(skeleton: Skeleton, children: list[list[int]]) -> np.ndarray:
    """Points in each node's subtree (the node included)."""
    size = skeleton.n_points.astype(float).copy()
    for node in np.argsort(-skeleton.level, kind="stable"):
        parent = skeleton.parent[node]
        if parent >= 0:
            size[parent] += size[node]
    return size


def farthest_descendant(skeleton: Skeleton, children: list[list[int]]) -> np.ndarray:
    """For each node, the descendant (itself included) with the largest geodesic distance."""
    best = np.arange(len(skeleton.parent))
    for node in np.argsort(-skeleton.level, kind="stable"):
        parent = skeleton.parent[node]
        if parent >= 0 and skeleton.geodesic_mm[best[node]] > skeleton.geodesic_mm[best[parent]]:
            best[parent] = best[node]
    return best


def descendants(node: int, children: list[list[int]]) -> np.ndarray:
    """The node and every node below it (its subtree: a branch's nodes, the panicle's)."""
    out, stack = [], [node]
    while stack:
        n = stack.pop()
        out.append(n)
        stack.extend(children[n])
    return np.array(out)


def node_mean(skeleton: Skeleton, values: np.ndarray) -> np.ndarray:
    """Mean of a per-point quantity (N or N x k) over each skeleton node's points."""
    m = len(skeleton.parent)
    reached = skeleton.point_node >= 0
    v = values.reshape(len(values), -1)[reached].astype(float)
    sums = np.stack([np.bincount(skeleton.point_node[reached], v[:, a], m) for a in range(v.shape[1])], axis=1)
    mean = sums / np.maximum(skeleton.n_points, 1)[:, None]
    return mean[:, 0] if values.ndim == 1 else mean


def node_adjacency(skeleton: Skeleton, graph: csr_matrix) -> csr_matrix:
    """Node adjacency: two nodes touch where any of their points share a graph edge."""
    coo = graph.tocoo()
    a, b = skeleton.point_node[coo.row], skeleton.point_node[coo.col]
    keep = (a >= 0) & (b >= 0) & (a != b)
    m = len(skeleton.parent)
    return coo_matrix((np.ones(keep.sum()), (a[keep], b[keep])), shape=(m, m)).tocsr()


def tree_length(skeleton: Skeleton, nodes: np.ndarray) -> float:
    """Total length of the skeleton edges inside a set of nodes."""
    inside = np.zeros(len(skeleton.parent), bool)
    inside[nodes] = True
    child = nodes[(skeleton.parent[nodes] >= 0)]
    child = child[inside[skeleton.parent[child]]]
    return float(np.linalg.norm(skeleton.positions[child] - skeleton.positions[skeleton.parent[child]], axis=1).sum())


def grow_without(node_graph, seeds: np.ndarray, blocked: np.ndarray) -> np.ndarray:
    """Nodes connected to `seeds` once the `blocked` nodes are taken out."""
    m = node_graph.shape[0]
    allowed = np.ones(m, bool)
    allowed[blocked] = False
    allowed[seeds] = True
    allowed_idx = np.flatnonzero(allowed)
    _, lab = connected_components(node_graph[allowed_idx][:, allowed_idx], directed=False)
    seed_pos = np.searchsorted(allowed_idx, seeds)
    return allowed_idx[np.isin(lab, np.unique(lab[seed_pos]))]
