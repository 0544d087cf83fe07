"""Dense reconstruction: the CPU backend recovers a thin stem; backend choice; COLMAP options."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import open3d as o3d
import pycolmap
import pytest

from cereal3d.dense.colmap_backend import (
    CudaSupport, choose_backend, colmap_binary_has_cuda, colmap_commands, patch_match_options,
    stereo_fusion_options,
)
from cereal3d.dense.cpu import CpuParams, run_cpu_mvs
from cereal3d.dense.fusion import (
    DenseCloud, FusionParams, consistent_points, finest_points, foreground_edges,
)
from cereal3d.dense.planesweep import DepthMap, plane_homography
from cereal3d.dense.ply import ply_vertex_count, write_cloud_ply
from cereal3d.dense.region import RegionParams, tiller_region, view_depth_limits
from cereal3d.dense.views import load_views
from cereal3d.evaluation.dense import dense_accuracy
from fixtures.cylinder_scene import render_cylinder_scene
from fixtures.defaults import default_config
from fixtures.pinhole import pinhole_view

ROOT = Path(__file__).resolve().parents[2]
DENSE_CONFIG = default_config()["dense"]


@pytest.fixture(scope="module")
def cylinder_scene(tmp_path_factory: pytest.TempPathFactory):
    """A 4 mm rod 20 cm in front of the marker wall, 8 true cameras (640 x 480)."""
    return render_cylinder_scene(tmp_path_factory.mktemp("cylinder"), n_views=8)


@pytest.mark.slow
def test_cpu_backend_recovers_4mm_cylinder_within_2mm_and_1mm_median(cylinder_scene):
    params = CpuParams.from_config(DENSE_CONFIG["cpu"])
    views = load_views(cylinder_scene.reconstruction, cylinder_scene.image_dir, params.max_image_size_px)
    result = run_cpu_mvs(cylinder_scene.reconstruction, views, params, threads=2)
    accuracy = dense_accuracy(
        result.cloud.xyz, cylinder_scene.axis_mm, cylinder_scene.rod_vertices,
        cylinder_scene.rod_triangles, radius_mm=2.0,
    )
    assert accuracy.centreline_fraction_within >= 0.95, accuracy
    assert accuracy.median_distance_mm <= 1.0, accuracy
    assert result.region.wall_found


def test_plane_homography_maps_points_of_the_plane_onto_the_source():
    ref = pinhole_view("ref", np.array([0.0, -500, 0]), np.zeros(3))
    src = pinhole_view("src", np.array([120.0, -480, 30]), np.zeros(3))
    rng = np.random.default_rng(1)
    uv = rng.uniform([0, 0], [320, 240], (20, 2))
    depth = 430.0
    points = ref.backproject(uv, np.full(20, depth))
    H = plane_homography(ref, src, depth, (15, 7))
    mapped = np.column_stack([uv - [15, 7], np.ones(20)]) @ H.T
    expected, _ = src.project(points)
    np.testing.assert_allclose(mapped[:, :2] / mapped[:, 2:], expected, atol=1e-6)


def test_region_box_holds_the_tiller_and_the_wall_behind_it_but_not_the_floor_or_far_wall():
    rng = np.random.default_rng(2)
    wall = np.column_stack([rng.uniform(-800, 800, 3000), np.zeros(3000), rng.uniform(0, 1200, 3000)])
    stem = np.column_stack([rng.normal(0, 2, 200), 250 + rng.normal(0, 2, 200), rng.uniform(300, 1000, 200)])
    floor = np.column_stack([rng.uniform(-800, 800, 800), rng.uniform(0, 900, 800), np.zeros(800)])
    centres = np.column_stack([np.linspace(-400, 400, 10), np.full(10, 900.0), np.full(10, 650.0)])
    views = [pinhole_view(f"v{i}", c, np.array([0.0, 250, 650]), f=150.0) for i, c in enumerate(centres)]
    params = RegionParams(**DENSE_CONFIG["cpu"]["region"])
    region = tiller_region(np.concatenate([wall, floor, stem]), views, params)
    assert region.wall_found
    assert region.contains(stem).mean() > 0.95
    behind = np.array([[0.0, 0.0, 650.0], [30.0, 1.0, 400.0]])
    far_wall = np.array([[700.0, 0.0, 650.0], [-700.0, 0.0, 100.0]])
    assert region.contains(behind).all()
    assert not region.contains(far_wall).any()
    assert region.contains(floor).mean() < 0.05


def test_region_box_reaches_down_the_stem_where_it_gave_no_sparse_point():
    """A stem from z = 300 to 1000 mm whose lower part, seen only by the sweep along it, gave no
    sparse point (all of them lie above z = 750): the views aim all along it, so the box holds
    the whole stem, clamp end included."""
    rng = np.random.default_rng(4)
    wall = np.column_stack([rng.uniform(-800, 800, 3000), np.zeros(3000), rng.uniform(0, 1200, 3000)])
    seen = np.column_stack([rng.normal(0, 2, 60), 250 + rng.normal(0, 2, 60), rng.uniform(750, 1000, 60)])
    targets = np.column_stack([np.zeros(10), np.full(10, 250.0), np.linspace(350, 950, 10)])
    views = [pinhole_view(f"v{i}", t + [150.0 * (i % 2) - 75.0, 650.0, 0.0], t, f=150.0)
             for i, t in enumerate(targets)]
    params = RegionParams(**DENSE_CONFIG["cpu"]["region"])
    region = tiller_region(np.concatenate([wall, seen]), views, params)
    whole_stem = np.column_stack([np.zeros(71), np.full(71, 250.0), np.linspace(300, 1000, 71)])
    assert region.wall_found
    assert region.contains(whole_stem).all()


def test_a_view_that_matched_no_stem_point_still_sweeps_the_depths_of_the_stem():
    """A thin stem gives few sparse points; a view that matched none of them (only wall points)
    must still sweep where the stem is, or its stem pixels get depths between stem and wall."""
    rng = np.random.default_rng(3)
    wall = np.column_stack([rng.uniform(-800, 800, 3000), np.zeros(3000), rng.uniform(0, 1200, 3000)])
    stem = np.column_stack([rng.normal(0, 2, 60), 250 + rng.normal(0, 2, 60), rng.uniform(300, 1000, 60)])
    points = np.concatenate([wall, stem])
    xyz_by_id = dict(enumerate(points))
    centres = np.column_stack([np.linspace(-400, 400, 10), np.full(10, 900.0), np.full(10, 650.0)])
    views = [pinhole_view(f"v{i}", c, np.array([0.0, 250, 650]), f=150.0) for i, c in enumerate(centres)]
    params = RegionParams(**DENSE_CONFIG["cpu"]["region"])
    region = tiller_region(points, views, params)
    view = dataclasses.replace(views[4], point3D_ids=frozenset(range(len(wall))))  # wall points only
    near, far = view_depth_limits(view, region, xyz_by_id, params)
    uv, depth = view.project(stem)
    inside = np.all((uv >= 0) & (uv <= [view.width - 1, view.height - 1]), axis=1)
    u, v = np.round(uv[inside]).astype(int).T
    assert inside.sum() > 30
    assert np.all((near[v, u] <= depth[inside]) & (depth[inside] <= far[v, u]))


def test_geometric_consistency_keeps_agreeing_depths_and_drops_view_dependent_ones():
    target = np.zeros(3)
    views = [pinhole_view(f"v{i}", np.array([x, -500.0, 0.0]), target) for i, x in enumerate((-100, 0, 100))]
    plane_y = 0.0  # every view sees the plane y = 0 (depth along each ray to it)
    maps = []
    for view in views:
        v, u = np.mgrid[0 : view.height, 0 : view.width]
        uv = np.column_stack([u.ravel(), v.ravel()]).astype(float)
        rays = view.backproject(uv, np.ones(len(uv))) - view.center
        depth = (plane_y - view.center[1]) / rays[:, 1]
        maps.append(DepthMap(depth.reshape(view.height, view.width).astype(np.float32),
                             np.ones((view.height, view.width), np.float32), 10, (0, 0, 320, 240), 0.0))
    corrupted = maps[1].depth.copy()
    corrupted[100:140, 150:170] *= 0.9  # a patch 10 % too near, in one view only
    maps[1] = DepthMap(corrupted, maps[1].score, 10, maps[1].roi_px, 0.0)
    params = FusionParams(**{**DENSE_CONFIG["cpu"]["fusion"], "min_consistent_views": 2})
    kept = consistent_points(1, views, dict(enumerate(maps)), [0, 2], params)
    patch = views[1].backproject(np.array([[160.0, 120.0]]), np.array([corrupted[120, 160]]))[0]
    assert np.min(np.linalg.norm(kept.xyz - patch, axis=1)) > 5.0
    assert len(kept.xyz) > 0.8 * 320 * 240 - 40 * 20 * 1.2
    np.testing.assert_allclose(kept.xyz[:, 1], 0.0, atol=0.01)


def test_auto_backend_uses_colmap_only_with_a_cuda_build_and_a_visible_device():
    none = CudaSupport(False, None, True)
    build_no_device = CudaSupport(True, None, False)
    ready = CudaSupport(True, None, True)
    binary_ready = CudaSupport(False, "/usr/bin/colmap", True)
    assert choose_backend("auto", none) == "cpu"
    assert choose_backend("auto", build_no_device) == "cpu"
    assert choose_backend("auto", ready) == "colmap"
    assert choose_backend("auto", binary_ready) == "colmap"
    assert choose_backend("cpu", ready) == "cpu"
    with pytest.raises(RuntimeError, match="needs CUDA"):
        choose_backend("colmap", none)


def test_this_pycolmap_without_cuda_is_detected_as_such():
    assert colmap_binary_has_cuda("COLMAP 3.8 -- Structure-from-Motion\n (Commit 43de802 on 2023-01-31 with CUDA)")
    assert not colmap_binary_has_cuda("COLMAP 3.8 -- Structure-from-Motion\n (Commit 43de802 on 2023-01-31 without CUDA)")
    if not pycolmap.has_cuda:
        with pytest.raises(Exception, match="CUDA"):
            pycolmap.patch_match_stereo("/nonexistent-workspace")


def test_colmap_options_and_command_lines_carry_the_config():
    cfg = DENSE_CONFIG["colmap"]
    options = patch_match_options(cfg["patch_match"])
    for key, value in cfg["patch_match"].items():
        assert getattr(options, key) == pytest.approx(value)
    fusion = stereo_fusion_options(cfg["fusion"])
    for key, value in cfg["fusion"].items():
        assert getattr(fusion, key) == pytest.approx(value)
    undistort, stereo, fuse = colmap_commands("colmap", Path("s"), Path("i"), Path("w"), Path("w/f.ply"), cfg)
    assert undistort[1:2] == ["image_undistorter"] and str(cfg["max_image_size_px"]) in undistort
    flags = dict(zip(stereo[2::2], stereo[3::2]))
    assert flags["--PatchMatchStereo.geom_consistency"] == "1"
    assert flags["--PatchMatchStereo.window_radius"] == str(cfg["patch_match"]["window_radius"])
    fuse_flags = dict(zip(fuse[2::2], fuse[3::2]))
    assert fuse_flags["--input_type"] == "geometric" and fuse_flags["--output_type"] == "PLY"
    assert fuse_flags["--StereoFusion.min_num_pixels"] == str(cfg["fusion"]["min_num_pixels"])


def test_fused_ply_opens_in_open3d_with_colours_and_normals(tmp_path):
    rng = np.random.default_rng(3)
    normals = rng.normal(size=(50, 3))
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    cloud = DenseCloud(rng.normal(size=(50, 3)), rng.integers(0, 256, (50, 3)).astype(np.uint8), normals)
    path = tmp_path / "fused.ply"
    write_cloud_ply(path, cloud)
    read = o3d.io.read_point_cloud(str(path))
    assert ply_vertex_count(path) == 50
    np.testing.assert_allclose(np.asarray(read.points), cloud.xyz, atol=1e-6)
    np.testing.assert_allclose(np.asarray(read.colors) * 255, cloud.rgb, atol=0.5)
    np.testing.assert_allclose(np.asarray(read.normals), normals, atol=1e-6)


def test_fusion_drops_the_near_side_of_depth_edges_and_prefers_close_up_points():
    depth = np.full((20, 30), 1000.0, np.float32)
    depth[:, 10:16] = 400.0  # a 6 px stem in front of the wall
    edges = foreground_edges(depth, radius_px=1, jump=0.02)
    assert edges[:, [10, 15]].all() and not edges[:, 11:15].any() and not edges[:, :10].any()
    rng = np.random.default_rng(4)
    stem = rng.uniform(0, 10, (200, 3))
    wall = rng.uniform(0, 10, (100, 3)) + [50, 0, 0]
    xyz = np.concatenate([stem, stem + 0.01, wall])
    footprint = np.concatenate([np.full(200, 0.7), np.full(200, 1.7), np.full(100, 1.7)])
    view = np.repeat([0, 1, 2], [200, 200, 100])
    keep = finest_points(xyz, footprint, view, cell=20.0, max_ratio=1.5, min_points=10)
    assert keep[:200].all() and not keep[200:400].any() and keep[400:].all()


def test_a_close_up_that_caught_a_few_points_does_not_drop_the_distant_views_stem():
    rng = np.random.default_rng(5)
    stem = rng.uniform(0, 10, (200, 3))
    xyz = np.concatenate([stem, stem[:3] + 0.01])  # distant views' stem, three close-up points
    footprint = np.concatenate([np.full(200, 1.7), np.full(3, 0.7)])
    view = np.repeat([0, 1], [200, 3])
    assert finest_points(xyz, footprint, view, cell=20.0, max_ratio=1.5, min_points=10).all()
    assert not finest_points(xyz, footprint, view, cell=20.0, max_ratio=1.5, min_points=3)[:200].any()
