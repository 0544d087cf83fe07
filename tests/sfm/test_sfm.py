"""Structure from motion: every image of a small synthetic capture registers, the depth colour frame
too, camera centres match the truth, pairs scale, and a capture that cannot register fails clearly.
"""

from __future__ import annotations

import dataclasses

import cv2
import numpy as np
import pycolmap
import pytest
from PIL import Image

from cereal3d.errors import InputError
from cereal3d.io import read_json
from cereal3d.ingest.capture import IngestParams
from cereal3d.io import atomic_directory
from cereal3d.sfm.run import SfmParams, check_registration, choose_pairs
from cereal3d.evaluation.sfm import camera_centre_error, model_camera_centres, read_true_cameras
from conftest import ingest_and_map
from fixtures.defaults import default_config

CONFIG = default_config()
INGEST = IngestParams.from_config(CONFIG["ingest"])
SFM = SfmParams.from_config(CONFIG["sfm"])  # the defaults the demo runs with


@pytest.mark.slow
def test_small_capture_registers_every_image_and_the_depth_colour_frame(small_sfm):
    summary = small_sfm.result.summary
    n_phone = len(list((small_sfm.capture / "images").glob("*.jpg")))
    assert summary["groups"]["phone"] == {"registered": n_phone, "total": n_phone}
    assert summary["groups"]["depth"] == {"registered": 1, "total": 1}
    assert summary["depth_frame_registered"] and summary["unregistered"] == []
    assert summary["mean_reprojection_error_px"] < 1.0
    check_registration(summary, small_sfm.staging, SFM)


@pytest.mark.slow
def test_camera_centres_match_truth_within_0p1_percent_of_capture_radius(small_sfm):
    truth = read_true_cameras(small_sfm.capture / "truth" / "cameras.json")
    error = camera_centre_error(model_camera_centres(small_sfm.result.reconstruction), truth)
    assert error.n_cameras == len(truth.centres)
    assert error.rms_fraction_of_radius <= 0.001


@pytest.mark.slow
def test_depth_camera_keeps_its_calibration_and_phone_its_exif_focal(small_sfm):
    reconstruction = small_sfm.result.reconstruction
    calibration = small_sfm.manifest["calibration"]
    depth = reconstruction.find_image_with_name("depth/frame_000.color.jpg").camera
    assert depth.model == pycolmap.CameraModelId.PINHOLE
    assert np.allclose(depth.params, [calibration[k] for k in ("fx", "fy", "cx", "cy")])
    truth = read_true_cameras(small_sfm.capture / "truth" / "cameras.json")
    name = "phone/IMG_0001.jpg"
    true_fx = read_json(small_sfm.capture / "truth" / "cameras.json")[name]["fx"]
    phone = reconstruction.find_image_with_name(name).camera
    assert abs(phone.mean_focal_length() - true_fx) / true_fx < 0.01
    assert name in truth.centres


@pytest.mark.slow
def test_pairing_follows_the_sequence_closes_loops_and_pairs_the_depth_frame_with_all(small_sfm):
    pairs = set(choose_pairs(small_sfm.work_dir / "database.db", SFM))
    phone = sorted(i["name"] for i in small_sfm.manifest["images"] if i["group"] == "phone")
    depth = "depth/frame_000.color.jpg"
    assert all(tuple(sorted((depth, name))) in pairs for name in phone)
    assert all((a, b) in pairs for a, b in zip(phone, phone[1:]))
    index = {name: i for i, name in enumerate(phone)}
    loops = [
        p
        for p in pairs
        if depth not in p and abs(index[p[0]] - index[p[1]]) > SFM.sequential_overlap
    ]
    assert len(loops) >= len(phone)  # retrieval adds pairs beyond the sequential window
    n = len(phone) + 1
    assert len(pairs) < n * (n - 1) / 2
    assert small_sfm.result.summary["image_pairs"] == len(pairs)


@pytest.mark.slow
def test_model_is_written_as_a_colmap_binary_model(small_sfm, tmp_path):
    sparse = tmp_path / "sparse"
    atomic_directory(small_sfm.result.reconstruction.write, sparse)
    assert sorted(p.name for p in sparse.iterdir()) == [
        "cameras.bin",
        "frames.bin",
        "images.bin",
        "points3D.bin",
        "rigs.bin",
    ]
    reread = pycolmap.Reconstruction(sparse)
    assert reread.num_reg_images() == small_sfm.result.summary["registered"]


def test_capture_that_cannot_register_fails_naming_sample_and_counts(tmp_path):
    """Unrelated noise images share no features, so nothing can register."""
    rng = np.random.default_rng(3)
    capture = tmp_path / "NOISE"
    (capture / "images").mkdir(parents=True)
    (capture / "depth").mkdir()
    for i in range(6):
        noise = cv2.resize(rng.integers(0, 255, (60, 80, 3), dtype=np.uint8), (480, 360))
        Image.fromarray(noise).save(capture / "images" / f"IMG_{i:04d}.jpg")
    Image.fromarray(cv2.resize(rng.integers(0, 255, (60, 80, 3), dtype=np.uint8), (480, 360))).save(
        capture / "depth" / "frame_000.color.jpg"
    )
    cv2.imwrite(str(capture / "depth" / "frame_000.depth.png"), np.full((360, 480), 800, np.uint16))
    ingest = dataclasses.replace(INGEST, min_images=5)
    sfm = dataclasses.replace(SFM, max_num_features=1024)
    run = ingest_and_map(capture, tmp_path / "out", ingest, sfm)
    with pytest.raises(InputError) as error:
        check_registration(run.result.summary, run.staging, SFM)
    message = str(error.value)
    assert message.startswith("sample NOISE: structure from motion registered only 0 of 7 images")
    assert str(run.staging) in message and "phone: 0/6, depth: 0/1" in message
