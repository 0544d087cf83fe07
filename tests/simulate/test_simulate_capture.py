"""Promises of the synthetic tiller capture (issue 3, tiller-scene half).

That COLMAP registers every image of it, at the true camera centres, is asserted on the same
shared capture in tests/test_sfm.py.
"""

from __future__ import annotations

import dataclasses
import filecmp
import json
from pathlib import Path

import cv2
import numpy as np
import open3d as o3d
import pytest
from PIL import Image

from cereal3d.tiller.landmarks import TRAITS, read_picked_points, traits_from_landmarks
from cereal3d.simulate.camera import PinholeCamera, focal_px_from_35mm
from cereal3d.simulate.capture import CaptureConfig, build_capture_scene, write_capture
from cereal3d.simulate.depth import depth_edge_band
from cereal3d.simulate.tiller import build_tiller, draw_tiller_params

from conftest import small_capture_config


def _truth(capture: Path, name: str):
    return json.loads((capture / "truth" / name).read_text())


def _landmarks(capture: Path) -> dict[str, np.ndarray]:
    return {k: np.asarray(v) for k, v in _truth(capture, "landmarks.json").items()}


# ---------------------------------------------------------------- geometry and truth


def test_traits_recomputed_from_landmarks_equal_generator_parameters(small_capture):
    settings = small_capture_config()
    measured = traits_from_landmarks(_landmarks(small_capture))
    wanted = dict(settings["traits"])
    wanted["tiller_length_cm"] = wanted["stem_length_cm"] + wanted["panicle_length_cm"]
    assert set(measured) == set(TRAITS)
    for name in TRAITS:
        assert measured[name] == pytest.approx(wanted[name], abs=1e-6), name
    assert _truth(small_capture, "truth.json")["traits"] == pytest.approx(measured, abs=1e-9)


@pytest.mark.parametrize("seed", range(4))
def test_traits_equal_parameters_across_the_population_ranges(seed):
    """Extremes of the paper's ranges (short stem with a long first internode, erect and drooping leaves)."""
    rng = np.random.default_rng(seed)
    traits = {
        "flag_leaf_length_cm": rng.uniform(10, 47),
        "panicle_length_cm": rng.uniform(11, 30),
        "first_internode_length_cm": rng.uniform(18, 46),
        "stem_length_cm": rng.uniform(55, 150),
        "flag_leaf_angle_deg": rng.uniform(10, 60),
        "second_leaf_angle_deg": rng.uniform(15, 75),
        "third_leaf_angle_deg": rng.uniform(20, 85),
    }
    traits["stem_length_cm"] = max(
        traits["stem_length_cm"], traits["first_internode_length_cm"] + 8
    )
    shape = CaptureConfig.from_config(small_capture_config()["capture"]).tiller
    tiller = build_tiller(draw_tiller_params(traits, shape, rng))
    measured = traits_from_landmarks(tiller.landmarks)
    for name, value in traits.items():
        assert measured[name] == pytest.approx(value, abs=1e-6), name


def test_landmark_picks_file_matches_landmarks_json(small_capture):
    picks = read_picked_points(small_capture / "truth" / "landmarks.pp")
    landmarks = _landmarks(small_capture)
    assert set(picks) == set(landmarks)
    for name, xyz in landmarks.items():
        np.testing.assert_allclose(picks[name], xyz, atol=1e-5)


def test_tiller_hangs_panicle_down_in_front_of_the_wall(small_capture):
    marks = _landmarks(small_capture)
    truth = _truth(small_capture, "truth.json")
    assert (
        marks["panicle_tip"][2]
        < marks["panicle_base"][2]
        < marks["node_1"][2]
        < marks["stem_base"][2]
    )
    mesh = o3d.io.read_triangle_mesh(str(small_capture / "truth" / "tiller_mesh.ply"))
    y = np.asarray(mesh.vertices)[:, 1]
    assert 100.0 <= truth["tiller_wall_distance_mm"] <= 300.0
    assert y.min() > 0.0  # nothing of the plant touches or passes through the wall (y = 0)


def test_close_stem_views_resolve_the_4_mm_stem(small_capture):
    """Some phone views are close enough that the stem spans several pixels (>= 4 px) in them."""
    marks = _landmarks(small_capture)
    diameter_mm = CaptureConfig.from_config(
        small_capture_config()["capture"]
    ).tiller.stem_diameter_mm[1]
    axis = np.linspace(marks["stem_base"], marks["panicle_base"], 200)
    widths = []
    for name, data in _truth(small_capture, "cameras.json").items():
        camera = PinholeCamera.from_dict(data)
        uv, z = camera.project(axis)
        inside = (
            (z > 0)
            & (uv[:, 0] >= 0)
            & (uv[:, 0] < camera.width)
            & (uv[:, 1] >= 0)
            & (uv[:, 1] < camera.height)
        )
        if inside.any():
            widths.append(camera.fx * diameter_mm / z[inside].min())
    assert sum(w >= 4.0 for w in widths) >= 5


def test_phone_exif_focal_length_gives_the_true_intrinsics(small_capture):
    cameras = _truth(small_capture, "cameras.json")
    image = Image.open(small_capture / "images" / "IMG_0001.jpg")
    exif = image.getexif()
    sub = exif.get_ifd(0x8769)
    focal_px = focal_px_from_35mm(image.width, image.height, float(sub[0xA405]))
    assert exif[0x010F] and exif[0x0110] and float(sub[0x920A]) > 0
    assert image.width * 3 == image.height * 4 or image.width * 4 == image.height * 3
    assert cameras["phone/IMG_0001.jpg"]["fx"] == pytest.approx(focal_px, rel=0.02)
    assert len([k for k in cameras if k.startswith("phone/")]) == len(
        list((small_capture / "images").glob("*.jpg"))
    )


# ---------------------------------------------------------------- depth frame


def _true_depth(capture: Path, camera: PinholeCamera) -> tuple[np.ndarray, np.ndarray]:
    """z-depth of the truth mesh, the wall (y = 0) and the floor (z = 0) seen by `camera`; tiller mask."""
    scene = o3d.t.geometry.RaycastingScene()
    mesh = o3d.t.geometry.TriangleMesh.from_legacy(
        o3d.io.read_triangle_mesh(str(capture / "truth" / "tiller_mesh.ply"))
    )
    scene.add_triangles(
        mesh.vertex.positions.to(o3d.core.float32), mesh.triangle.indices.to(o3d.core.uint32)
    )
    wall = np.array([[-1e4, 0, -1e4], [1e4, 0, -1e4], [1e4, 0, 1e4], [-1e4, 0, 1e4]], np.float32)
    floor = np.array([[-1e4, 0, 0], [1e4, 0, 0], [1e4, 1e4, 0], [-1e4, 1e4, 0]], np.float32)
    for plane in (wall, floor):
        scene.add_triangles(
            o3d.core.Tensor(plane), o3d.core.Tensor(np.array([[0, 1, 2], [0, 2, 3]], np.uint32))
        )
    u, v = np.meshgrid(np.arange(camera.width) + 0.5, np.arange(camera.height) + 0.5)
    dirs = camera.ray_directions(np.stack([u.ravel(), v.ravel()], 1))
    rays = np.concatenate([np.broadcast_to(camera.centre, dirs.shape), dirs], 1).astype(np.float32)
    hit = scene.cast_rays(o3d.core.Tensor(rays))
    z = hit["t_hit"].numpy().reshape(camera.height, camera.width)
    gid = hit["geometry_ids"].numpy().reshape(camera.height, camera.width)
    return np.where(np.isfinite(z), z, 0.0), gid == 0


def _depth_inputs(capture: Path):
    model = CaptureConfig.from_config(small_capture_config()["capture"]).depth_model
    camera = PinholeCamera.from_dict(_truth(capture, "cameras.json")["depth/frame_000.color.jpg"])
    measured = cv2.imread(str(capture / "depth" / "frame_000.depth.png"), cv2.IMREAD_UNCHANGED)
    true_z, tiller = _true_depth(capture, camera)
    return model, camera, measured, true_z, tiller


def test_depth_frame_agrees_with_the_mesh_within_the_noise_model(small_capture):
    model, camera, measured, true_z, tiller = _depth_inputs(small_capture)
    calibration = json.loads((small_capture / "depth" / "calibration.json").read_text())
    assert measured.dtype == np.uint16 and measured.shape == (camera.height, camera.width)
    assert {k: calibration[k] for k in ("fx", "fy", "cx", "cy")} == pytest.approx(
        {k: getattr(camera, k) for k in ("fx", "fy", "cx", "cy")}
    )
    usable = (measured > 0) & (true_z > 0) & ~depth_edge_band(true_z.astype(np.float32), model)
    residual = (measured[usable] - true_z[usable]) / model.sigma_mm(true_z[usable])
    # Rounding to whole mm adds 1/sqrt(12) mm of noise; the T-frame (not in the truth mesh) a few outliers,
    # so the spread is taken within 4 sigma (a median-based one would be quantised by the rounding).
    inflation = np.sqrt(1 + (1 / 12) / model.sigma_mm(true_z[usable]) ** 2)
    inliers = np.abs(residual) < 4
    assert usable.mean() > 0.8
    assert inliers.mean() > 0.97
    assert abs(np.mean(residual[inliers])) < 0.1
    assert np.std(residual[inliers] / inflation[inliers]) == pytest.approx(1.0, abs=0.1)


def test_depth_frame_is_invalid_at_depth_edges_and_on_thin_structures(small_capture):
    model, camera, measured, true_z, tiller = _depth_inputs(small_capture)
    band = depth_edge_band(true_z.astype(np.float32), model)
    open_wall = (true_z > 0) & ~band & ~tiller
    invalid = measured == 0
    assert tiller.sum() > 500  # the tiller is in view ...
    assert (
        invalid[tiller].mean() > 0.7
    )  # ... but a thin plant is mostly invalid, as on a real sensor
    assert invalid[band].mean() > 1 - model.flying_pixel_fraction - 0.1
    assert invalid[open_wall].mean() < model.dropout_fraction + 0.02
    kept = band & ~invalid  # flying pixels: kept edge pixels whose depth lies off both surfaces
    assert kept.any()
    off = np.abs(measured[kept].astype(float) - true_z[kept]) > 4 * model.sigma_mm(true_z[kept])
    assert off.mean() > 0.2


# ---------------------------------------------------------------- determinism


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_a_tiller_hung_too_near_the_wall_is_moved_out_not_pushed_through_it(seed):
    """Drawn 5 mm from the wall, leaves and the curved panicle would pass through it (demo
    capture D03 once had its panicle tip 68 mm behind the wall): the rig hangs it farther out."""
    cfg = CaptureConfig.from_config(small_capture_config()["capture"])
    cfg = dataclasses.replace(cfg, rig=dataclasses.replace(cfg.rig, tiller_wall_distance_mm=(5.0, 6.0)))
    traits = small_capture_config()["traits"]
    scene = build_capture_scene(traits, cfg, np.random.default_rng(seed))
    nearest = min(float(s.vertices[:, 1].min()) for s in scene.tiller.surfaces)
    assert nearest == pytest.approx(cfg.rig.min_wall_clearance_mm)
    assert scene.wall_distance_mm > 6.0
    assert scene.tiller.landmarks["stem_base"][1] == pytest.approx(scene.wall_distance_mm)


def _tiny_config() -> CaptureConfig:
    cfg = CaptureConfig.from_config(small_capture_config()["capture"])
    dc = cfg.depth_camera
    return dataclasses.replace(
        cfg,
        n_images=6,
        phone=dataclasses.replace(cfg.phone, image_size=(120, 160)),
        rig=dataclasses.replace(cfg.rig, texels_per_marker=32),
        depth_camera=dataclasses.replace(
            dc,
            width=dc.width // 8,
            height=dc.height // 8,
            fx=dc.fx / 8,
            fy=dc.fy / 8,
            cx=dc.cx / 8,
            cy=dc.cy / 8,
        ),
    )


def _tree_equal(a: Path, b: Path) -> bool:
    files_a = sorted(p.relative_to(a) for p in a.rglob("*") if p.is_file())
    files_b = sorted(p.relative_to(b) for p in b.rglob("*") if p.is_file())
    return files_a == files_b and all(filecmp.cmp(a / f, b / f, shallow=False) for f in files_a)


def test_generation_is_deterministic_for_a_fixed_seed(tmp_path):
    settings, cfg = small_capture_config(), _tiny_config()
    for name, seed in (("first", 11), ("again", 11), ("other", 12)):
        write_capture(tmp_path / name, settings["traits"], "L001", "T01", cfg, seed)
    assert _tree_equal(tmp_path / "first", tmp_path / "again")
    assert not _tree_equal(tmp_path / "first", tmp_path / "other")


def test_capture_is_written_atomically_and_replaces_an_old_one(tmp_path, monkeypatch):
    settings, cfg = small_capture_config(), _tiny_config()
    out = tmp_path / "T01"
    write_capture(out, settings["traits"], "L001", "T01", cfg, 1)
    before = (out / "truth" / "truth.json").read_text()

    def fail(*args, **kwargs):
        raise RuntimeError("disk full")

    monkeypatch.setattr("cereal3d.simulate.capture._write_truth", fail)
    with pytest.raises(RuntimeError):
        write_capture(out, settings["traits"], "L001", "T01", cfg, 2)
    assert (out / "truth" / "truth.json").read_text() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["T01"]  # no temporary sibling left


def test_video_of_a_continuous_path_is_written_when_asked(tmp_path):
    cfg = _tiny_config()
    cfg = dataclasses.replace(
        cfg, video=dataclasses.replace(cfg.video, enabled=True, n_frames=10, image_size=(160, 120))
    )
    write_capture(tmp_path / "T01", small_capture_config()["traits"], "L001", "T01", cfg, 3)
    video = cv2.VideoCapture(str(tmp_path / "T01" / "video.mp4"))
    frames = []
    while (frame := video.read())[0]:
        frames.append(frame[1])
    assert len(frames) == 10 and frames[0].shape == (120, 160, 3)
    # a moving camera: consecutive frames differ, but less than the first and the last do
    step = np.abs(frames[1].astype(float) - frames[0]).mean()
    assert 0 < step < np.abs(frames[-1].astype(float) - frames[0]).mean()

