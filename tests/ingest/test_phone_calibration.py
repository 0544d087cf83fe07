"""A phone's calibration.json: refused with the file named when keys are missing or values are not
numbers; turned with the photo for EXIF-rotated photos; held fixed or refined by config."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pycolmap
import pytest

from cereal3d.errors import InputError
from cereal3d.ingest.calibration import colmap_camera, read_phone_calibration
from cereal3d.sfm.run import CALIBRATED_PHONE, DEPTH, PHONE, SfmParams, fixed_cameras

GOOD = {"width": 1600, "height": 1200, "fx": 1300.0, "fy": 1310.0, "cx": 790.0, "cy": 610.0,
        "distortion": [0.02, -0.01, 0.001, -0.002]}


def _write(tmp_path: Path, content) -> Path:
    path = tmp_path / "calibration.json"
    path.write_text(json.dumps(content))
    return path


def test_strings_instead_of_numbers_are_refused_naming_the_file_and_keys(tmp_path):
    path = _write(tmp_path, {**GOOD, "fx": "1300", "distortion": ["0.02", 0, 0, 0]})
    with pytest.raises(InputError) as error:
        read_phone_calibration(path)
    assert str(path) in str(error.value)
    assert "fx='1300'" in str(error.value) and "distortion=" in str(error.value)


def test_missing_keys_are_refused_naming_the_file_and_keys(tmp_path):
    path = _write(tmp_path, {k: v for k, v in GOOD.items() if k not in ("cy", "distortion")})
    with pytest.raises(InputError, match=r"lacks cy, distortion") as error:
        read_phone_calibration(path)
    assert str(path) in str(error.value)


def test_a_principal_point_outside_the_image_is_refused(tmp_path):
    with pytest.raises(InputError, match="outside the 1600x1200 image"):
        read_phone_calibration(_write(tmp_path, {**GOOD, "cx": 2000.0}))


@pytest.mark.parametrize("orientation, turns", [(6, 1), (3, 2), (8, 3)])
def test_a_rotated_photo_gets_the_calibrated_camera_turned_with_it(tmp_path, orientation, turns):
    """Project points with the stored camera, turn the pixels as EXIF says the photo is shown
    (clockwise quarter turns: (x, y) -> (H - y, x)), and compare with the turned camera."""
    calibration = read_phone_calibration(_write(tmp_path, GOOD))
    stored = _camera(*colmap_camera(calibration, 1), (1600, 1200))
    rng = np.random.default_rng(0)
    points = np.column_stack([rng.uniform(-0.5, 0.5, (50, 2)), np.ones(50)])
    pixels, size = stored.img_from_cam(points), (1600, 1200)
    rotated_points = points.copy()
    for _ in range(turns):
        pixels = np.column_stack([size[1] - pixels[:, 1], pixels[:, 0]])
        rotated_points = np.column_stack([-rotated_points[:, 1], rotated_points[:, 0], rotated_points[:, 2]])
        size = size[::-1]
    turned = _camera(*colmap_camera(calibration, orientation), size)
    assert np.abs(turned.img_from_cam(rotated_points) - pixels).max() < 1e-6


def _camera(model: str, params: list[float], size: tuple[int, int]) -> pycolmap.Camera:
    camera = pycolmap.Camera.create_from_model_name(1, model, 1.0, *size)
    camera.params = params
    return camera


def test_a_mirrored_orientation_is_refused(tmp_path):
    calibration = read_phone_calibration(_write(tmp_path, GOOD))
    with pytest.raises(InputError, match="EXIF orientation 2"):
        colmap_camera(calibration, 2)


@pytest.mark.parametrize("phone, depth, expected", [("fixed", "fixed", {1, 3}), ("prior", "fixed", {3}),
                                                    ("fixed", "prior", {1}), ("prior", "prior", set())])
def test_calibrated_phone_cameras_are_held_fixed_or_refined_by_config(phone, depth, expected):
    params = SfmParams(pairing="exhaustive", sequential_overlap=1, retrieval_neighbors=0, retrieval_words=2,
                       retrieval_descriptors_per_image=1, depth_pairs=0, max_image_size_px=100,
                       max_num_features=10, phone_camera_model="SIMPLE_RADIAL", depth_camera_intrinsics=depth,
                       phone_intrinsics=phone, min_registered_fraction=0.5, seed=0,
                       deterministic_mapping=True, final_ba_cauchy_scale_px=0.0)
    camera_ids = {PHONE: [1, 2], CALIBRATED_PHONE: [1], DEPTH: [3]}  # camera 2: uncalibrated phone
    assert fixed_cameras(camera_ids, params) == expected
