"""Holes in a stem that a leaf touching the far side still goes round (cereal3d.tiller.holes)."""

from __future__ import annotations

import numpy as np
import pytest

from cereal3d.tiller.holes import hole_bridges
from cereal3d.tiller.skeleton import knn_graph, level_set_skeleton, with_edges

BRIDGE_MM, LINK_MM, SLICE_MM, LOOK_NODES = 12.0, 4.0, 3.0, 5


def _tube(polyline: np.ndarray, radius: float = 1.5, step: float = 1.0) -> np.ndarray:
    """Points on a thin tube around a polyline: rings of 6 every `step` mm."""
    rings = []
    for a, b in zip(polyline[:-1], polyline[1:]):
        n = max(1, int(np.linalg.norm(b - a) / step))
        for t in np.arange(n) / n:
            centre = a + t * (b - a)
            angle = np.linspace(0, 2 * np.pi, 6, endpoint=False)
            rings.append(centre + radius * np.column_stack([np.cos(angle), np.sin(angle), np.zeros(6)]))
    return np.vstack(rings)


def _stem_and_leaf(hole: bool) -> np.ndarray:
    """A 300 mm stem along z (with an 8 mm hole at z = 200 when `hole`), and from z = 150 a leaf
    that bows 20 mm out and comes back to touch the stem at z = 260."""
    stem = _tube(np.array([[0, 0, 0], [0, 0, 300.0]]))
    if hole:
        stem = stem[(stem[:, 2] < 200.0) | (stem[:, 2] > 208.0)]
    leaf = _tube(np.array([[2.0, 0, 150], [20, 0, 190], [20, 0, 240], [3.0, 0, 260]]))
    return np.vstack([stem, leaf])


def _skeleton(points: np.ndarray, graph=None):
    graph = knn_graph(points, 10, LINK_MM) if graph is None else graph
    sources = np.flatnonzero(points[:, 2] <= points[:, 2].min() + 0.5)
    return level_set_skeleton(points, graph, sources, SLICE_MM), graph, sources


def test_a_hole_the_leaf_goes_round_is_bridged_and_the_stem_followed_straight_on():
    points = _stem_and_leaf(hole=True)
    skel, graph, sources = _skeleton(points)
    above = int(np.argmin(np.linalg.norm(points - [0, 0, 210.0], axis=1)))  # just past the hole
    assert skel.point_geodesic_mm[above] > 300.0  # reached the long way, through the leaf
    bridges = hole_bridges(points, skel, BRIDGE_MM, LOOK_NODES)
    assert len(bridges) == 1
    a, b, length = bridges[0]
    assert sorted([points[a, 2], points[b, 2]]) == [pytest.approx(200.0, abs=1.5), pytest.approx(208.0, abs=1.5)]
    assert length == pytest.approx(np.linalg.norm(points[a] - points[b]))
    bridged = level_set_skeleton(points, with_edges(graph, bridges), sources, SLICE_MM)
    assert bridged.point_geodesic_mm[above] == pytest.approx(210.0, abs=5.0)


def test_no_hole_no_bridge_and_a_leaf_tip_beside_its_stem_is_not_bridged():
    """Without the hole nothing is bridged, though the leaf's tip touches the stem and the stem's
    top is a branch end with the leaf's points within reach."""
    points = _stem_and_leaf(hole=False)
    skel, _, _ = _skeleton(points)
    assert hole_bridges(points, skel, BRIDGE_MM, LOOK_NODES) == []
    hanging = np.vstack([_tube(np.array([[0, 0, 0], [0, 0, 300.0]])),
                         _tube(np.array([[2.0, 0, 150], [25, 0, 200], [8, 0, 240]]))])  # tip 8 mm from the stem
    skel, _, _ = _skeleton(hanging)
    assert hole_bridges(hanging, skel, BRIDGE_MM, LOOK_NODES) == []
