"""The 25 grain traits on shapes whose values are known in closed form."""

from __future__ import annotations

import math

import numpy as np
import open3d as o3d
import pytest
from scipy import integrate
from scipy.spatial.transform import Rotation

from cereal3d.grains.traits import (
    GRAIN_TRAITS,
    SILHOUETTE_PIXELS,
    TRAIT_COLUMNS,
    principal_frame,
    silhouette_area_perimeter,
    traits_from_mesh,
)


def _sphere_mesh(
    radii: tuple[float, float, float], resolution: int = 120
) -> tuple[np.ndarray, np.ndarray]:
    mesh = o3d.geometry.TriangleMesh.create_sphere(1.0, resolution=resolution)
    return np.asarray(mesh.vertices) * np.asarray(radii), np.asarray(mesh.triangles)


def _prism(polygon: np.ndarray, centre: np.ndarray, height: float) -> tuple[np.ndarray, np.ndarray]:
    """A closed prism over a counter-clockwise polygon star-shaped from `centre`."""
    n = len(polygon)
    ring = np.vstack([centre, polygon])
    vertices = np.vstack([np.c_[ring, np.zeros(n + 1)], np.c_[ring, np.full(n + 1, height)]])
    top = n + 1
    triangles = []
    for i in range(n):
        a, b = 1 + i, 1 + (i + 1) % n
        triangles += [(0, b, a), (top, top + a, top + b), (a, b, top + b), (a, top + b, top + a)]
    return vertices, np.array(triangles)


def _ramanujan(a: float, b: float) -> float:
    h = ((a - b) / (a + b)) ** 2
    return math.pi * (a + b) * (1 + 3 * h / (10 + math.sqrt(4 - 3 * h)))


def _ellipsoid_area(a: float, b: float, c: float) -> float:
    def element(phi: float, theta: float) -> float:
        st, ct, sp, cp = math.sin(theta), math.cos(theta), math.sin(phi), math.cos(phi)
        return st * math.sqrt((b * c * st * cp) ** 2 + (a * c * st * sp) ** 2 + (a * b * ct) ** 2)

    return integrate.dblquad(element, 0, math.pi, 0, 2 * math.pi, epsabs=1e-10)[0]


def _rel(measured: float, expected: float) -> float:
    return abs(measured / expected - 1)


def test_trait_table_has_the_papers_25_traits_in_order() -> None:
    assert [t.number for t in GRAIN_TRAITS] == list(range(1, 26))
    assert TRAIT_COLUMNS[:5] == ("l_mm", "w_mm", "h_mm", "V_mm3", "S_mm2")
    assert TRAIT_COLUMNS[-3:] == ("c_yz", "c_xz", "c_xy")
    assert len(set(TRAIT_COLUMNS)) == 25


def test_sphere_r10_area_volume_and_projections_within_0p1_percent() -> None:
    r = 10.0
    traits = traits_from_mesh(*_sphere_mesh((r, r, r)))
    assert _rel(traits["V_mm3"], 4 / 3 * math.pi * r**3) < 1e-3
    assert _rel(traits["S_mm2"], 4 * math.pi * r**2) < 1e-3
    for plane in ("yz", "xz", "xy"):
        assert _rel(traits[f"S_{plane}_mm2"], math.pi * r**2) < 1e-3
        assert _rel(traits[f"C_{plane}_mm"], 2 * math.pi * r) < 1e-3
        assert traits[f"c_{plane}"] == pytest.approx(1.0, abs=3e-3)
    assert traits["l_mm"] == pytest.approx(2 * r, rel=1e-3)


def test_rotated_ellipsoid_traits_within_0p1_percent() -> None:
    a, b, c = 3.5, 1.1, 0.9  # a slender rice grain's half axes
    vertices, triangles = _sphere_mesh((a, b, c), resolution=150)
    turned = Rotation.from_euler("xyz", [31, -47, 118], degrees=True).apply(vertices) + [5, -2, 7]
    traits = traits_from_mesh(turned, triangles)
    assert (traits["l_mm"], traits["w_mm"], traits["h_mm"]) == pytest.approx(
        (2 * a, 2 * b, 2 * c), rel=1e-3
    )
    assert _rel(traits["V_mm3"], 4 / 3 * math.pi * a * b * c) < 1e-3
    assert _rel(traits["S_mm2"], _ellipsoid_area(a, b, c)) < 1e-3
    for plane, (p, q) in {"yz": (b, c), "xz": (a, c), "xy": (a, b)}.items():
        assert _rel(traits[f"S_{plane}_mm2"], math.pi * p * q) < 1e-3
        assert _rel(traits[f"C_{plane}_mm"], _ramanujan(p, q)) < 1e-3
    assert traits["l_w"] == pytest.approx(a / b, rel=2e-3)
    assert traits["V_obb_mm3"] == pytest.approx(8 * a * b * c, rel=3e-3)


def test_box_traits_exact_and_derived_traits_follow_their_definitions() -> None:
    box = o3d.geometry.TriangleMesh.create_box(8.0, 4.0, 2.0)
    vertices = Rotation.from_euler("zyx", [20, 10, -35], degrees=True).apply(
        np.asarray(box.vertices)
    )
    traits = traits_from_mesh(vertices, np.asarray(box.triangles))
    assert traits["V_mm3"] == pytest.approx(64.0, rel=1e-9)
    assert traits["S_mm2"] == pytest.approx(112.0, rel=1e-9)
    expected = {"yz": (8.0, 12.0), "xz": (16.0, 20.0), "xy": (32.0, 24.0)}
    for plane, (area, perimeter) in expected.items():
        assert traits[f"S_{plane}_mm2"] == pytest.approx(area, rel=1e-3)
        assert traits[f"C_{plane}_mm"] == pytest.approx(perimeter, rel=1e-3)
        assert traits[f"c_{plane}"] == pytest.approx(perimeter**2 / (4 * math.pi * area), rel=3e-3)
    assert traits["V_obb_mm3"] == pytest.approx(64.0, rel=1e-6)
    assert traits["S_V_per_mm"] == pytest.approx(112 / 64, rel=1e-6)
    assert (traits["S_l_mm"], traits["S_w_mm"], traits["S_h_mm"]) == pytest.approx(
        (14, 28, 56), rel=1e-6
    )
    assert (traits["V_l_mm2"], traits["V_w_mm2"], traits["V_h_mm2"]) == pytest.approx(
        (8, 16, 32), rel=1e-6
    )
    assert (traits["l_w"], traits["l_h"], traits["w_h"]) == pytest.approx((2, 4, 2), rel=1e-6)


def test_notched_prism_concave_silhouette_and_volume_within_0p1_percent() -> None:
    # A 10 x 6 block with a V-notch 2.5 mm deep and 3 mm wide in one long side, 3 mm thick: its
    # horizontal projection is concave, as a creased grain's cross section is.
    polygon = np.array([[0, 0], [10, 0], [10, 6], [6.5, 6], [5, 3.5], [3.5, 6], [0, 6]], float)
    notch_side = math.hypot(1.5, 2.5)
    area = 60 - 0.5 * 3 * 2.5
    perimeter = 10 + 6 + 3.5 + 2 * notch_side + 3.5 + 6
    traits = traits_from_mesh(*_prism(polygon, np.array([5.0, 2.0]), 3.0))
    assert traits["V_mm3"] == pytest.approx(3 * area, rel=1e-9)
    assert traits["S_mm2"] == pytest.approx(2 * area + 3 * perimeter, rel=1e-9)
    assert _rel(traits["S_xy_mm2"], area) < 1e-3
    assert _rel(traits["C_xy_mm"], perimeter) < 1e-3
    assert _rel(traits["S_xz_mm2"], 30.0) < 1e-3  # the notch does not show from the side


def test_raster_outline_is_not_biased_high_like_a_pixel_staircase() -> None:
    theta = np.linspace(0, 2 * math.pi, 3000, endpoint=False)
    disc = np.vstack([[0.0, 0.0], np.c_[np.cos(theta), np.sin(theta)]])
    fan = np.array([(0, 1 + i, 1 + (i + 1) % 3000) for i in range(3000)])
    # A pixel staircase would be 4/pi - 1 = 27 % (4-connected) or ~5 % (8-connected) too long.
    for pixels, tolerance in ((300, 3e-3), (SILHOUETTE_PIXELS, 5e-4)):
        area, perimeter = silhouette_area_perimeter(disc, fan, pixels=pixels)
        assert _rel(perimeter, 2 * math.pi) < tolerance, pixels
        assert _rel(area, math.pi) < tolerance, pixels


def test_principal_frame_is_right_handed_and_ordered_by_extent() -> None:
    vertices, triangles = _sphere_mesh((1.0, 4.0, 2.0))
    frame = principal_frame(vertices, triangles)
    assert np.linalg.det(frame.axes) == pytest.approx(1.0)
    assert abs(frame.axes[0] @ [0, 1, 0]) == pytest.approx(1.0, abs=1e-6)
    assert abs(frame.axes[1] @ [0, 0, 1]) == pytest.approx(1.0, abs=1e-6)
    assert np.allclose(frame.origin, 0, atol=1e-9)


def test_open_or_inside_out_mesh_is_refused() -> None:
    vertices, triangles = _sphere_mesh((1.0, 1.0, 1.0), resolution=20)
    with pytest.raises(ValueError, match="closed with outward normals"):
        traits_from_mesh(vertices, triangles[:, ::-1])
