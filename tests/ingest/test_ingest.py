"""Ingest: every file accepted or rejected with a reason, video frames, depth pairing, clear failures."""

from __future__ import annotations

import dataclasses
import hashlib
import json
from pathlib import Path

import cv2
import numpy as np
import pytest
from PIL import Image

from cereal3d.errors import InputError
from cereal3d.ingest.capture import IngestParams, check_usable, stage_capture
from fixtures.defaults import default_config

CONFIG = default_config()
PARAMS = dataclasses.replace(IngestParams.from_config(CONFIG["ingest"]), min_images=5)
SIZE = (480, 360)


def texture(seed: int = 0) -> np.ndarray:
    """A large, feature-rich colour texture that views are cropped from."""
    rng = np.random.default_rng(seed)
    coarse = rng.integers(0, 255, (300, 533, 3), dtype=np.uint8)
    return cv2.resize(coarse, (1600, 900), interpolation=cv2.INTER_CUBIC)


def view(big: np.ndarray, offset_px: int) -> np.ndarray:
    """One RGB view: a crop shifted by `offset_px`."""
    width, height = SIZE
    return np.ascontiguousarray(big[100 : 100 + height, offset_px : offset_px + width])


def write_depth_folder(folder: Path, big: np.ndarray, calibration: bool = True) -> None:
    folder.mkdir(parents=True)
    Image.fromarray(view(big, 700)).save(folder / "frame_000.color.jpg")
    depth = np.full(SIZE[::-1], 400, np.uint16)
    cv2.imwrite(str(folder / "frame_000.depth.png"), depth)
    if calibration:
        intrinsics = {
            "width": SIZE[0],
            "height": SIZE[1],
            "fx": 400.0,
            "fy": 400.0,
            "cx": 240.0,
            "cy": 180.0,
        }
        (folder / "calibration.json").write_text(json.dumps(intrinsics))


def write_photo_folder(folder: Path, big: np.ndarray, n: int) -> None:
    folder.mkdir(parents=True)
    for i in range(n):
        Image.fromarray(view(big, 20 * i)).save(folder / f"IMG_{i:04d}.jpg", quality=92)


def run_ingest(tmp_path: Path, images: Path, depth: Path, params: IngestParams = PARAMS) -> dict:
    staging = tmp_path / "results" / "images"
    return stage_capture("T01", images, depth, staging, params)


def verdicts(manifest: dict) -> dict[str, tuple[str, str | None]]:
    return {Path(r["path"]).name: (r["status"], r["reason"]) for r in manifest["files"]}


def digest_tree(folder: Path) -> dict[str, str]:
    return {
        str(p.relative_to(folder)): hashlib.sha1(p.read_bytes()).hexdigest()
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


def test_corrupt_truncated_non_image_small_and_duplicate_files_are_rejected_with_reasons(tmp_path):
    big = texture()
    images = tmp_path / "capture" / "images"
    write_photo_folder(images, big, 6)
    good = (images / "IMG_0000.jpg").read_bytes()
    (images / "corrupt.jpg").write_bytes(good[:3] + bytes(600) + good[603:])
    (images / "text.jpg").write_text("not a photo")
    (images / "truncated.jpg").write_bytes(good[: len(good) // 2])
    (images / "empty.png").write_bytes(b"")
    (images / "notes.txt").write_text("tiller 1, 24 cm")
    Image.fromarray(view(big, 3)[:100, :150]).save(images / "thumb.png")
    Image.open(images / "IMG_0003.jpg").save(images / "copy_of_0003.png")
    write_depth_folder(tmp_path / "capture" / "depth", big)
    manifest = run_ingest(tmp_path, images, tmp_path / "capture" / "depth")
    got = verdicts(manifest)
    assert got["corrupt.jpg"] == ("rejected", "unreadable")
    assert got["text.jpg"] == ("rejected", "wrong_type")
    assert got["truncated.jpg"] == ("rejected", "truncated")
    assert got["empty.png"] == ("rejected", "truncated")
    assert got["notes.txt"] == ("rejected", "wrong_type")
    assert got["thumb.png"] == ("rejected", "too_small")
    assert got["copy_of_0003.png"] == ("rejected", "duplicate")
    assert all(got[f"IMG_{i:04d}.jpg"] == ("accepted", None) for i in range(6))
    assert all(r["detail"] for r in manifest["files"] if r["status"] == "rejected")


def test_blurred_photos_are_rejected_relative_to_the_capture(tmp_path):
    big = texture()
    images = tmp_path / "images"
    write_photo_folder(images, big, 8)
    blurred = cv2.GaussianBlur(view(big, 500), (0, 0), 6)
    Image.fromarray(blurred).save(images / "IMG_0100.jpg")
    write_depth_folder(tmp_path / "depth", big)
    manifest = run_ingest(tmp_path, images, tmp_path / "depth")
    assert verdicts(manifest)["IMG_0100.jpg"] == ("rejected", "blurred")
    sharpness = {i["name"]: i["sharpness"] for i in manifest["images"]}
    assert len(sharpness) == 9 and all(value > 0 for value in sharpness.values())


def test_staging_links_inputs_converts_heic_and_never_touches_inputs(tmp_path):
    big = texture()
    images = tmp_path / "images"
    write_photo_folder(images, big, 5)
    Image.fromarray(view(big, 300)).save(images / "IMG_0200.heic")
    write_depth_folder(tmp_path / "depth", big)
    before = digest_tree(tmp_path)
    manifest = run_ingest(tmp_path, images, tmp_path / "depth")
    staging = tmp_path / "results" / "images"
    assert digest_tree(images) == {
        k[len("images/") :]: v for k, v in before.items() if k.startswith("images/")
    }
    names = sorted(i["name"] for i in manifest["images"])
    assert "phone/IMG_0200.jpg" in names and "depth/frame_000.color.jpg" in names
    assert (staging / "phone" / "IMG_0001.jpg").is_symlink()
    assert (staging / "phone" / "IMG_0001.jpg").resolve() == (images / "IMG_0001.jpg").resolve()
    with Image.open(staging / "phone" / "IMG_0200.jpg") as converted:
        assert converted.format == "JPEG" and converted.size == SIZE
    assert manifest["depth_frames"][0]["image_name"] == "depth/frame_000.color.jpg"
    assert manifest["calibration"]["fx"] == 400.0


def test_video_yields_sharp_distinct_frames(tmp_path):
    big = texture(1)
    video = tmp_path / "capture.mp4"
    writer = cv2.VideoWriter(str(video), cv2.VideoWriter_fourcc(*"mp4v"), 10, SIZE)
    offsets = [8 * i for i in range(45)] + [8 * 44] * 15  # the phone stops for the last 15 frames
    for index, offset in enumerate(offsets):
        frame = cv2.cvtColor(view(big, offset), cv2.COLOR_RGB2BGR)
        if 18 <= index < 24:  # two whole sampling windows smeared by motion
            frame = cv2.GaussianBlur(frame, (0, 0), 5)
        writer.write(frame)
    writer.release()
    write_depth_folder(tmp_path / "depth", big)
    params = dataclasses.replace(PARAMS, video=dataclasses.replace(PARAMS.video, target_frames=20))
    manifest = run_ingest(tmp_path, video, tmp_path / "depth", params)
    frames = {
        int(r["path"].split("=")[1]): r for r in manifest["files"] if r["kind"] == "video_frame"
    }
    kept = sorted(i for i, r in frames.items() if r["status"] == "accepted")
    assert len(frames) == 20
    assert all(frames[i]["reason"] == "blurred" for i in frames if 18 <= i < 24)
    assert sum(frames[i]["reason"] == "duplicate" for i in frames if i >= 45) >= 4
    assert 10 <= len(kept) <= 16 and all(not 18 <= i < 24 for i in kept)
    staged = tmp_path / "results" / "images" / "phone"
    assert sorted(p.name for p in staged.iterdir()) == [f"capture_{i:06d}.jpg" for i in kept]
    assert cv2.imread(str(staged / f"capture_{kept[0]:06d}.jpg")).shape == (SIZE[1], SIZE[0], 3)


def test_depth_frames_are_paired_and_checked(tmp_path):
    big = texture()
    images = tmp_path / "images"
    write_photo_folder(images, big, 5)
    depth = tmp_path / "depth"
    write_depth_folder(depth, big)
    Image.fromarray(view(big, 10)).save(depth / "frame_001.color.jpg")  # no depth beside it
    cv2.imwrite(str(depth / "frame_002.depth.png"), np.full((10, 10), 300, np.uint16))  # no colour
    Image.fromarray(view(big, 30)).save(depth / "frame_003.color.jpg")
    cv2.imwrite(str(depth / "frame_003.depth.png"), np.full((576, 640), 300, np.uint16))
    Image.fromarray(view(big, 50)).save(depth / "frame_004.color.jpg")
    cv2.imwrite(str(depth / "frame_004.depth.png"), np.full(SIZE[::-1], 200, np.uint8))
    Image.fromarray(view(big, 70)).save(depth / "frame_005.color.jpg")
    cv2.imwrite(str(depth / "frame_005.depth.png"), np.zeros(SIZE[::-1], np.uint16))
    got = verdicts(run_ingest(tmp_path, images, depth))
    assert got["frame_000.depth.png"] == got["frame_000.color.jpg"] == ("accepted", None)
    assert got["frame_001.color.jpg"] == ("rejected", "unpaired")
    assert got["frame_002.depth.png"] == ("rejected", "unpaired")
    assert got["frame_003.depth.png"] == ("rejected", "misaligned")
    assert got["frame_004.depth.png"] == ("rejected", "wrong_type")
    assert got["frame_005.depth.png"] == ("rejected", "too_few_valid_pixels")


def test_too_few_images_fails_naming_sample_folder_and_counts(tmp_path):
    big = texture()
    images = tmp_path / "images"
    write_photo_folder(images, big, 3)
    (images / "broken.jpg").write_bytes(b"\xff\xd8\xff")
    write_depth_folder(tmp_path / "depth", big)
    manifest = run_ingest(tmp_path, images, tmp_path / "depth")
    with pytest.raises(InputError) as error:
        check_usable(manifest, PARAMS)
    message = str(error.value)
    assert "sample T01" in message and str(images) in message
    assert "only 3 usable images" in message and "at least 5" in message
    assert "rejected: 1 unreadable" in message


def test_no_usable_depth_frame_fails_naming_sample_and_folder(tmp_path):
    big = texture()
    images = tmp_path / "images"
    write_photo_folder(images, big, 6)
    depth = tmp_path / "depth"
    depth.mkdir()
    Image.fromarray(view(big, 700)).save(depth / "frame_000.color.jpg")
    cv2.imwrite(str(depth / "frame_000.depth.png"), np.zeros(SIZE[::-1], np.uint16))
    manifest = run_ingest(tmp_path, images, depth)
    with pytest.raises(InputError) as error:
        check_usable(manifest, PARAMS)
    message = str(error.value)
    assert "sample T01" in message and f"no usable depth frame in {depth}" in message
    assert "1 too_few_valid_pixels" in message


# ------------------------------------------------------------------ hostile and mistaken inputs


def write_png_header_only(path: Path, width: int, height: int) -> None:
    """A PNG whose header announces width x height pixels of 8-bit grey, with no pixel data: what
    Pillow sees first of a decompression bomb."""
    import struct
    import zlib

    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    header = struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)
    path.write_bytes(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IEND", b""))


def test_a_decompression_bomb_is_one_rejected_file_and_the_sample_continues(tmp_path):
    big = texture()
    write_photo_folder(tmp_path / "photos", big, 6)
    write_depth_folder(tmp_path / "depth", big)
    write_png_header_only(tmp_path / "photos" / "IMG_9999.png", 40_000, 40_000)
    manifest = run_ingest(tmp_path, tmp_path / "photos", tmp_path / "depth")
    record = next(r for r in manifest["files"] if r["path"].endswith("IMG_9999.png"))
    assert record["reason"] == "too_large" and "1600 megapixels" in record["detail"]
    assert manifest["groups"]["phone"]["accepted"] == 6
    check_usable(manifest, PARAMS)


def write_video_without_decodable_frames(path: Path) -> None:
    """An MP4 whose container announces 20 frames but whose frame data is zeroed out."""
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"mp4v"), 10, SIZE)
    for i in range(20):
        writer.write(view(texture(), 10 * i)[:, :, ::-1])
    writer.release()
    data = bytearray(path.read_bytes())
    start, end = data.find(b"mdat") + 4, data.find(b"moov") - 8
    data[start:end] = bytes(end - start)
    path.write_bytes(data)


def test_a_video_with_no_decodable_frame_is_rejected_and_named_in_the_error(tmp_path):
    video = tmp_path / "capture.mp4"
    write_video_without_decodable_frames(video)
    write_depth_folder(tmp_path / "depth", texture())
    manifest = run_ingest(tmp_path, video, tmp_path / "depth")
    record = next(r for r in manifest["files"] if r["kind"] == "video")
    assert record["reason"] == "unreadable" and "no frame of the video could be decoded" in record["detail"]
    with pytest.raises(InputError, match=rf"rejected: 1 unreadable; e.g. {video}: unreadable \(no frame"):
        check_usable(manifest, PARAMS)


def test_a_calibration_with_strings_for_numbers_says_so(tmp_path):
    big = texture()
    write_photo_folder(tmp_path / "photos", big, 6)
    write_depth_folder(tmp_path / "depth", big)
    calibration = tmp_path / "depth" / "calibration.json"
    values = json.loads(calibration.read_text())
    calibration.write_text(json.dumps({**values, "width": "480", "fx": "400.0"}))
    with pytest.raises(InputError, match=rf"{calibration}: width, fx must be positive numbers"):
        run_ingest(tmp_path, tmp_path / "photos", tmp_path / "depth")


def test_depth_in_quarter_millimetres_is_rejected_as_implausible(tmp_path):
    big = texture()
    write_photo_folder(tmp_path / "photos", big, 6)
    write_depth_folder(tmp_path / "depth", big)
    depth = tmp_path / "depth" / "frame_000.depth.png"
    cv2.imwrite(str(depth), np.full(SIZE[::-1], 4 * 1200, np.uint16))  # 1.2 m in 0.25 mm steps
    manifest = run_ingest(tmp_path, tmp_path / "photos", tmp_path / "depth")
    assert verdicts(manifest)["frame_000.depth.png"] == ("rejected", "implausible_depth")
    detail = next(r["detail"] for r in manifest["files"] if r["path"] == str(depth))
    assert "median valid depth is 4800" in detail and "250-3860 mm" in detail
    with pytest.raises(InputError, match="no usable depth frame"):
        check_usable(manifest, PARAMS)


def test_a_symlink_leading_outside_the_input_folder_is_rejected_not_followed(tmp_path):
    big = texture()
    write_photo_folder(tmp_path / "photos", big, 6)
    write_depth_folder(tmp_path / "depth", big)
    elsewhere = tmp_path / "elsewhere"
    write_photo_folder(elsewhere, texture(5), 1)
    (tmp_path / "photos" / "IMG_link.jpg").symlink_to(elsewhere / "IMG_0000.jpg")
    manifest = run_ingest(tmp_path, tmp_path / "photos", tmp_path / "depth")
    assert verdicts(manifest)["IMG_link.jpg"] == ("rejected", "outside_input")
    assert manifest["groups"]["phone"]["accepted"] == 6
