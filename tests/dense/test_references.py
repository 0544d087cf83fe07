"""Reference views: few depth maps, yet every part of the tiller seen from every side by enough."""

from __future__ import annotations

import numpy as np

from cereal3d.dense.references import ReferenceParams, coverage_points, select_reference_views
from cereal3d.dense.region import Region
from cereal3d.dense.views import View
from fixtures.defaults import default_config
from fixtures.pinhole import pinhole_view

PARAMS = ReferenceParams(**{**default_config()["dense"]["cpu"]["references"], "enabled": True})
WALL_NORMAL = np.array([0.0, 1.0, 0.0])
TILLER_AXIS = np.array([0.0, 0.0, 1.0])


def tiller_region() -> Region:
    """A 1 m vertical tiller 0.2 m in front of a wall (normal +y), its sparse points on its axis."""
    axes = np.array([TILLER_AXIS, np.cross(WALL_NORMAL, TILLER_AXIS), WALL_NORMAL])
    foreground = np.column_stack([np.zeros(19), np.zeros(19), np.linspace(-0.45, 0.45, 19)])
    return Region(np.array([0.0, -0.2, 0.0]), axes, np.array([-0.5, -0.2, -0.01]),
                  np.array([0.5, 0.2, 0.3]), True, foreground)


def ring(n: int, radius: float, height: float, target_height: float, name: str) -> list[View]:
    """`n` views on a half circle about the tiller (0-180 deg, on the cameras' side of the wall)."""
    angles = np.radians(np.linspace(2.0, 178.0, n))
    return [pinhole_view(f"{name}{i}", np.array([radius * np.cos(a), radius * np.sin(a), height]),
                         np.array([0.0, 0.0, target_height])) for i, a in enumerate(angles)]


def sides(views: list[View], point: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per view: whether `point` is in its image, and the direction bin it is seen from."""
    seen, bins = [], []
    for view in views:
        uv, depth = view.project(point[None])
        seen.append(bool(depth[0] > 0 and 0 <= uv[0, 0] <= view.width and 0 <= uv[0, 1] <= view.height))
        towards = view.center - point
        bins.append(int(np.degrees(np.arctan2(towards[1], towards[0])) % 360 // PARAMS.direction_bin_deg))
    return np.array(seen), np.array(bins)


def test_every_tiller_point_is_seen_by_k_references_from_each_side_on_a_ring_of_36():
    views = ring(36, 1.5, 0.0, 0.0, "far")
    chosen = select_reference_views(views, tiller_region(), PARAMS)
    assert 2 <= len(chosen) <= 36 // 4
    for point in coverage_points(tiller_region(), PARAMS):
        seen, bins = sides(views, point)
        for b in np.unique(bins[seen]):
            available = np.sum(seen & (bins == b))
            assert np.sum(seen[chosen] & (bins[chosen] == b)) >= min(PARAMS.views_per_direction, available)


def test_close_ups_of_the_panicle_are_kept_where_distant_views_alone_would_cover_it():
    far = ring(36, 1.5, 0.0, 0.0, "far")
    close = ring(6, 0.3, 0.4, 0.4, "close")  # 5x finer pixels on the top of the tiller
    chosen = select_reference_views(far + close, tiller_region(), PARAMS)
    chosen_close = [i - len(far) for i in chosen if i >= len(far)]
    _, bins = sides(close, np.array([0.0, 0.0, 0.4]))
    for b in np.unique(bins):
        assert np.sum(bins[chosen_close] == b) >= min(PARAMS.views_per_direction, np.sum(bins == b))
    assert len(chosen) <= 36 // 4 + len(close)


def test_disabled_every_view_is_a_reference():
    views = ring(12, 1.5, 0.0, 0.0, "far")
    params = ReferenceParams(**{**PARAMS.__dict__, "enabled": False})
    assert select_reference_views(views, tiller_region(), params) == list(range(12))
