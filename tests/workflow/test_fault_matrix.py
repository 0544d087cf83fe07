"""The fault matrix: broken inputs and process faults, each with the outcome a user can act on.

One row per fault. Each row builds its broken input in a fresh folder and runs the library call
or rule that meets it first, and the test asserts, for every row:
  - the outcome class: `rejected` (that file is rejected with a reason, the sample continues),
    `error` (the step stops with a message naming the file and the cause) or `flag` (a result is
    written, carrying a flag that qc.tsv shows);
  - that the message names the file;
  - that no input changed (hashes before and after);
  - that no partial output is left that a rerun would trust.
Three rows run Snakemake itself: a batch with `--keep-going` where one sample is broken and the
other completes, and a job killed mid-run, then the rerun.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import re
import signal
import struct
import subprocess
import sys
import textwrap
import time
import zlib
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np
import pandas as pd
import pycolmap
import pytest
from PIL import Image

from cereal3d.config_file import check_config_yaml
from cereal3d.errors import InputError
from cereal3d.gwas.phenotypes import CleaningRules, read_numeric_table
from cereal3d.gwas.plink import read_plink
from cereal3d.ingest.capture import IngestParams, check_usable, stage_capture
from cereal3d.scale.outputs import measure_scale, scale_summary
from cereal3d.sheets import check_something_selected, read_sheet_table
from cereal3d.tiller.landmarks import read_picked_points
from helpers_workflow import copy_workflow, snakemake, write_yaml
from fixtures.defaults import default_config

REPO = Path(__file__).resolve().parents[2]
CONFIG = default_config()
INGEST = dataclasses.replace(IngestParams.from_config(CONFIG["ingest"]), min_images=4)
SIZE = (480, 360)
SHEET_COLUMNS = ("sample", "landrace", "images", "depth")


@dataclass
class Case:
    """A fault, built: what it reads, what to run, and what the outcome must name."""

    inputs: list[Path]  # files and folders that must be unchanged afterwards
    run: Callable[[], str]  # returns the rejection/flag text, or raises the error
    names: str  # the file the message must name
    cause: str  # a regex the message must match
    outputs: list[Path] = field(default_factory=list)  # must not exist after an error


@dataclass(frozen=True)
class Fault:
    name: str
    outcome: str  # rejected | error | flag
    build: Callable[[Path], Case]


# ------------------------------------------------------------------------------- inputs


def texture(seed: int = 0) -> np.ndarray:
    coarse = np.random.default_rng(seed).integers(0, 255, (300, 533, 3), dtype=np.uint8)
    return cv2.resize(coarse, (1600, 900), interpolation=cv2.INTER_CUBIC)


def view(big: np.ndarray, offset_px: int) -> np.ndarray:
    width, height = SIZE
    return np.ascontiguousarray(big[100 : 100 + height, offset_px : offset_px + width])


def capture(root: Path, n_photos: int = 6, calibration: bool = True) -> tuple[Path, Path]:
    """A small capture: `n_photos` sharp photos and one depth frame 400 mm away."""
    big = texture()
    photos, depth = root / "photos", root / "depth"
    photos.mkdir(parents=True)
    depth.mkdir(parents=True)
    for i in range(n_photos):
        Image.fromarray(view(big, 20 * i)).save(photos / f"IMG_{i:04d}.jpg", quality=92)
    Image.fromarray(view(big, 700)).save(depth / "frame_000.color.jpg")
    cv2.imwrite(str(depth / "frame_000.depth.png"), np.full(SIZE[::-1], 400, np.uint16))
    if calibration:
        (depth / "calibration.json").write_text(json.dumps(
            {"width": SIZE[0], "height": SIZE[1], "fx": 400.0, "fy": 400.0, "cx": 240.0, "cy": 180.0}))
    return photos, depth


def ingest(root: Path, photos: Path, depth: Path) -> dict:
    return stage_capture("T01", photos, depth, root / "results" / "images", INGEST)


def rejected_file(root: Path, photos: Path, depth: Path, path: Path) -> str:
    """Ingest, check the sample still goes on, and return the verdict on `path`."""
    manifest = ingest(root, photos, depth)
    check_usable(manifest, INGEST)  # the sample continues
    record = next(r for r in manifest["files"] if r["path"] == str(path))
    assert record["status"] == "rejected"
    return f"{record['path']}: {record['reason']} ({record['detail']})"


def ingest_fails(root: Path, photos: Path, depth: Path) -> str:
    manifest = ingest(root, photos, depth)
    check_usable(manifest, INGEST)
    return "no error"


def png_header_only(path: Path, width: int, height: int) -> None:
    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    ihdr = struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)
    path.write_bytes(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IEND", b""))


def sheet_file(path: Path, rows: list[tuple[str, ...]], separator: str = "\t") -> Path:
    lines = [separator.join(SHEET_COLUMNS)] + [separator.join(row) for row in rows]
    path.write_text("\n".join(lines) + "\n")
    return path


def read_sheet(path: Path) -> str:
    read_sheet_table(path, SHEET_COLUMNS, names=("sample", "landrace"))
    return "no error"


def flat_depth_model(root: Path, depth_value: int) -> tuple[pycolmap.Reconstruction, dict]:
    """A one-image SfM model (0.004 SfM units per mm) of 200 points on a wall 600 mm away, and its
    depth frame (a constant `depth_value`: 600 for mm)."""
    rng = np.random.default_rng(3)
    width, height, focal, k = 640, 480, 500.0, 0.004
    pixels = np.stack([rng.uniform(20, 620, 200), rng.uniform(20, 460, 200)], axis=1)
    z_mm = 600.0 * (1 + 0.001 * rng.standard_normal(200))
    rays = np.column_stack([(pixels - [width / 2, height / 2]) / focal, np.ones(200)])
    camera = pycolmap.Camera(model="PINHOLE", width=width, height=height,
                             params=[focal, focal, width / 2, height / 2], camera_id=1)
    model = pycolmap.Reconstruction()
    model.add_camera_with_trivial_rig(camera)
    image = pycolmap.Image(name="depth/frame_000.color.jpg", keypoints=pixels, camera_id=1, image_id=1)
    model.add_image_with_trivial_frame(image, pycolmap.Rigid3d())
    for index, xyz in enumerate(k * rays * z_mm[:, None]):
        track = pycolmap.Track()
        track.add_element(1, index)
        model.add_point3D(xyz, track)
    depth = root / "frame_000.depth.png"
    cv2.imwrite(str(depth), np.full((height, width), depth_value, np.uint16))
    return model, {"frame": "frame_000", "image_name": image.name, "depth": str(depth),
                   "color": str(root / "frame_000.color.jpg"), "width": width, "height": height}


def under_file_size_limit(code: str, limit_bytes: int) -> str:
    """Run `code` where files cannot grow past `limit_bytes` (a full disk); return its stderr."""
    prelude = ("import resource, signal\nsignal.signal(signal.SIGXFSZ, signal.SIG_IGN)\n"
               f"resource.setrlimit(resource.RLIMIT_FSIZE, ({limit_bytes}, {limit_bytes}))\n")
    done = subprocess.run([sys.executable, "-c", prelude + textwrap.dedent(code)], cwd=REPO,
                          capture_output=True, text=True, timeout=120)
    if done.returncode == 0:
        return "no error"
    raise RuntimeError(done.stderr)


# ------------------------------------------------------------------------------- the rows


def photo_corrupt(root: Path) -> Case:
    photos, depth = capture(root)
    bad = photos / "IMG_9000.jpg"
    bad.write_bytes(b"\xff\xd8\xff\xe0" + os.urandom(4000))
    return Case([photos, depth], lambda: rejected_file(root, photos, depth, bad), str(bad),
                "unreadable|truncated")


def photo_truncated(root: Path) -> Case:
    photos, depth = capture(root)
    bad = photos / "IMG_9001.jpg"
    bad.write_bytes((photos / "IMG_0000.jpg").read_bytes()[:3000])
    return Case([photos, depth], lambda: rejected_file(root, photos, depth, bad), str(bad),
                "truncated")


def photo_empty(root: Path) -> Case:
    photos, depth = capture(root)
    bad = photos / "IMG_9002.jpg"
    bad.touch()
    return Case([photos, depth], lambda: rejected_file(root, photos, depth, bad), str(bad),
                "truncated .*empty")


def photo_not_an_image(root: Path) -> Case:
    photos, depth = capture(root)
    bad = photos / "IMG_9003.jpg"
    bad.write_text("sample,landrace\nA,L1\n")
    return Case([photos, depth], lambda: rejected_file(root, photos, depth, bad), str(bad),
                "wrong_type")


def photo_decompression_bomb(root: Path) -> Case:
    photos, depth = capture(root)
    bad = photos / "IMG_9004.png"
    png_header_only(bad, 50_000, 50_000)
    return Case([photos, depth], lambda: rejected_file(root, photos, depth, bad), str(bad),
                "too_large .*2500 megapixels")


def photo_too_small(root: Path) -> Case:
    photos, depth = capture(root)
    bad = photos / "IMG_9005.jpg"
    Image.fromarray(view(texture(), 0)[:100, :100]).save(bad)
    return Case([photos, depth], lambda: rejected_file(root, photos, depth, bad), str(bad),
                "too_small")


def photo_duplicate(root: Path) -> Case:
    photos, depth = capture(root)
    bad = photos / "IMG_9006.png"
    Image.open(photos / "IMG_0000.jpg").save(bad)
    return Case([photos, depth], lambda: rejected_file(root, photos, depth, bad), str(bad),
                "duplicate")


def photo_symlink_outside(root: Path) -> Case:
    photos, depth = capture(root)
    (root / "private").mkdir()
    Image.fromarray(view(texture(9), 0)).save(root / "private" / "holiday.jpg")
    bad = photos / "IMG_9007.jpg"
    bad.symlink_to(root / "private" / "holiday.jpg")
    return Case([photos, depth, root / "private"], lambda: rejected_file(root, photos, depth, bad),
                str(bad), "outside_input")


def photos_all_unusable(root: Path) -> Case:
    photos, depth = capture(root, n_photos=0)
    for i in range(5):
        (photos / f"IMG_{i:04d}.jpg").write_bytes(b"\xff\xd8\xff" + bytes(100))
    return Case([photos, depth], lambda: ingest_fails(root, photos, depth), str(photos),
                r"only 0 usable images .*5 unreadable")


def video_without_frames(root: Path) -> Case:
    _, depth = capture(root, n_photos=0)
    video = root / "capture.mp4"
    writer = cv2.VideoWriter(str(video), cv2.VideoWriter_fourcc(*"mp4v"), 10, SIZE)
    for i in range(10):
        writer.write(view(texture(), 10 * i))
    writer.release()
    data = bytearray(video.read_bytes())
    start, end = data.find(b"mdat") + 4, data.find(b"moov") - 8
    data[start:end] = bytes(end - start)
    video.write_bytes(data)
    return Case([video, depth], lambda: ingest_fails(root, video, depth), str(video),
                "no frame of the video could be decoded")


def video_not_a_video(root: Path) -> Case:
    _, depth = capture(root, n_photos=0)
    video = root / "capture.mov"
    video.write_bytes(os.urandom(5000))
    return Case([video, depth], lambda: ingest_fails(root, video, depth), str(video),
                "unreadable")


def depth_quarter_mm(root: Path) -> Case:
    photos, depth = capture(root)
    frame = depth / "frame_000.depth.png"
    cv2.imwrite(str(frame), np.full(SIZE[::-1], 4 * 1100, np.uint16))
    return Case([photos, depth], lambda: ingest_fails(root, photos, depth), str(frame),
                "implausible_depth")


def depth_misaligned(root: Path) -> Case:
    photos, depth = capture(root)
    frame = depth / "frame_000.depth.png"
    cv2.imwrite(str(frame), np.full((576, 640), 600, np.uint16))
    return Case([photos, depth], lambda: ingest_fails(root, photos, depth), str(frame),
                "misaligned")


def depth_8_bit(root: Path) -> Case:
    photos, depth = capture(root)
    frame = depth / "frame_000.depth.png"
    cv2.imwrite(str(frame), np.full(SIZE[::-1], 200, np.uint8))
    return Case([photos, depth], lambda: ingest_fails(root, photos, depth), str(frame),
                "wrong_type")


def depth_unpaired(root: Path) -> Case:
    photos, depth = capture(root)
    lone = depth / "frame_001.depth.png"
    cv2.imwrite(str(lone), np.full(SIZE[::-1], 400, np.uint16))
    return Case([photos, depth], lambda: rejected_file(root, photos, depth, lone), str(lone),
                "unpaired")


def depth_in_cm_at_scale(root: Path) -> Case:
    model, frame = flat_depth_model(root, 60)  # the wall at 600 mm, exported in cm

    def run() -> str:
        summary = scale_summary(measure_scale(model, [frame], CONFIG["scale"], "T01"))
        return f"{frame['depth']}: flags {summary['flags']}, scene {summary['scene_extent_mm']:.0f} mm"
    return Case([Path(frame["depth"])], run, frame["depth"], "model_size_implausible")


def calibration_strings(root: Path) -> Case:
    photos, depth = capture(root)
    calibration = depth / "calibration.json"
    calibration.write_text(json.dumps({"width": "480", "height": "360", "fx": "400", "fy": 400,
                                       "cx": 240, "cy": 180}))
    return Case([photos, depth], lambda: ingest_fails(root, photos, depth), str(calibration),
                "width, height, fx must be positive numbers")


def calibration_not_json(root: Path) -> Case:
    photos, depth = capture(root)
    calibration = depth / "calibration.json"
    calibration.write_text("width: 480\nheight: 360\n")
    return Case([photos, depth], lambda: ingest_fails(root, photos, depth), str(calibration),
                "cannot be read as JSON")


def calibration_wrong_size(root: Path) -> Case:
    photos, depth = capture(root)
    calibration = depth / "calibration.json"
    calibration.write_text(json.dumps({"width": 1280, "height": 720, "fx": 605.0, "fy": 605.0,
                                       "cx": 640.0, "cy": 360.0}))
    return Case([photos, depth], lambda: ingest_fails(root, photos, depth), str(calibration),
                "is for 1280x720 images but .* is 480x360")


def sheet_sample_na(root: Path) -> Case:
    sheet = sheet_file(root / "samples.tsv", [("A1", "L1", "p", "d"), ("NA", "L2", "p", "d")])
    return Case([sheet], lambda: read_sheet(sheet), str(sheet), "line 3: sample 'NA' is read as a missing")


def sheet_csv(root: Path) -> Case:
    sheet = sheet_file(root / "samples.tsv", [("A1", "L1", "p", "d")], separator=",")
    return Case([sheet], lambda: read_sheet(sheet), str(sheet), "comma-separated .*save the sheet as tab")


def sheets_header_only(root: Path) -> Case:
    sheet = sheet_file(root / "samples.tsv", [])
    grains = root / "grain_scans.tsv"
    grains.write_text("scan\tply\tspecies\tvariety\tsubspecies\tlabels\n")

    def run() -> str:
        check_something_selected({str(sheet): pd.read_csv(sheet, sep="\t"),
                                  str(grains): pd.read_csv(grains, sep="\t")})
        return "no error"
    return Case([sheet, grains], run, str(sheet), "no sample sheet has any rows")


def config_tab(root: Path) -> Case:
    config = root / "config.yaml"
    config.write_text("demo:\n  enabled: true\n\tseed: 1\n")
    return Case([config], lambda: check_config_yaml(config) or "no error", str(config),
                "line 3, column 1: indented with a tab")


def config_python_tag(root: Path) -> Case:
    config = root / "config.yaml"
    config.write_text(f"demo:\n  seed: !!python/object/apply:os.system ['touch {root}/ran']\n")

    def run() -> str:
        try:
            check_config_yaml(config)
        finally:
            assert not (root / "ran").exists()
        return "no error"
    return Case([config], run, str(config), "line 2, column 9: .*tag")


def landmarks_other_file(root: Path) -> Case:
    other = root / "notes.txt"
    other.write_text("db_password=hunter2-topsecret\n")

    def run() -> str:
        try:
            read_picked_points(other)
        except InputError as error:
            assert "hunter2" not in str(error)  # the other file's content is not echoed
            raise
        return "no error"
    return Case([other], run, str(other), "expected 'name,x,y,z'")


def phenotype_not_numeric(root: Path) -> Case:
    table = root / "phenotypes.tsv"
    table.write_text("landrace\tpanicle_length_cm\nL1\t21.5\nL2\t22,1\n")
    return Case([table], lambda: read_numeric_table(table, ["panicle_length_cm"], ("NA", "-9"),
                                                         CleaningRules.from_config(CONFIG["gwas"]["phenotypes"]).physical_ranges) and "no error",
                str(table), "line 3 column panicle_length_cm")


def genotypes_bed_truncated(root: Path) -> Case:
    prefix = root / "geno"
    (root / "geno.bim").write_text("".join(f"1\ts{i}\t0\t{1000 * i}\tA\tG\n" for i in range(10)))
    (root / "geno.fam").write_text("".join(f"F{i} L{i} 0 0 0 -9\n" for i in range(8)))
    (root / "geno.bed").write_bytes(b"\x6c\x1b\x01" + bytes(2 * 10 - 5))
    return Case([root / "geno.bed", root / "geno.bim", root / "geno.fam"],
                lambda: read_plink(prefix) and "no error", str(root / "geno.bed"),
                "holds 18 bytes but 10 SNPs x 8 individuals need 23")


def genotypes_missing_fam(root: Path) -> Case:
    prefix = root / "geno"
    (root / "geno.bim").write_text("1\ts1\t0\t1000\tA\tG\n")
    (root / "geno.bed").write_bytes(b"\x6c\x1b\x01\x00")
    return Case([root / "geno.bed", root / "geno.bim"], lambda: read_plink(prefix) and "no error",
                str(root / "geno.fam"), "does not exist")


def disk_full_model_ply(root: Path) -> Case:
    source, target = root / "fused.ply", root / "models" / "A.ply"
    points = np.random.default_rng(0).random((20_000, 3)).astype(np.float32)
    import open3d as o3d

    o3d.t.io.write_point_cloud(str(source), o3d.t.geometry.PointCloud(o3d.core.Tensor(points)))
    code = ("from cereal3d.scale.model import scale_point_cloud\n"
            f"scale_point_cloud({str(source)!r}, {str(target)!r}, 2.0)\n")
    return Case([source], lambda: under_file_size_limit(code, 100_000), str(target), "cut short",
                [target])


def disk_full_table(root: Path) -> Case:
    target = root / "tables" / "tiller_traits.tsv"
    code = ("import pandas as pd\nfrom cereal3d.io import write_tsv\n"
            f"write_tsv({str(target)!r}, pd.DataFrame({{'length_mm': range(50000)}}))\n")
    return Case([], lambda: under_file_size_limit(code, 20_000), "tiller_traits.tsv",
                "could not be written \\(File too large\\)", [target])


FAULTS = [
    Fault("photo_corrupt", "rejected", photo_corrupt),
    Fault("photo_truncated", "rejected", photo_truncated),
    Fault("photo_empty", "rejected", photo_empty),
    Fault("photo_not_an_image", "rejected", photo_not_an_image),
    Fault("photo_decompression_bomb", "rejected", photo_decompression_bomb),
    Fault("photo_too_small", "rejected", photo_too_small),
    Fault("photo_duplicate", "rejected", photo_duplicate),
    Fault("photo_symlink_outside_input", "rejected", photo_symlink_outside),
    Fault("photos_all_unusable", "error", photos_all_unusable),
    Fault("video_without_decodable_frames", "error", video_without_frames),
    Fault("video_not_a_video", "error", video_not_a_video),
    Fault("depth_in_quarter_mm", "error", depth_quarter_mm),
    Fault("depth_not_aligned_to_colour", "error", depth_misaligned),
    Fault("depth_8_bit", "error", depth_8_bit),
    Fault("depth_without_colour_frame", "rejected", depth_unpaired),
    Fault("depth_in_cm_reaches_scale", "flag", depth_in_cm_at_scale),
    Fault("calibration_strings_for_numbers", "error", calibration_strings),
    Fault("calibration_not_json", "error", calibration_not_json),
    Fault("calibration_other_resolution", "error", calibration_wrong_size),
    Fault("sheet_sample_named_na", "error", sheet_sample_na),
    Fault("sheet_saved_as_csv", "error", sheet_csv),
    Fault("sheets_header_only", "error", sheets_header_only),
    Fault("config_tab_indent", "error", config_tab),
    Fault("config_python_tag", "error", config_python_tag),
    Fault("landmarks_path_at_another_file", "error", landmarks_other_file),
    Fault("phenotype_not_a_number", "error", phenotype_not_numeric),
    Fault("genotypes_bed_cut_short", "error", genotypes_bed_truncated),
    Fault("genotypes_fam_missing", "error", genotypes_missing_fam),
    Fault("disk_full_writing_the_model", "error", disk_full_model_ply),
    Fault("disk_full_writing_a_table", "error", disk_full_table),
]


def digest(paths: list[Path]) -> dict[str, str]:
    """sha1 of every file under `paths` (symlinks by their target path, not followed)."""
    digests = {}
    for path in paths:
        for item in sorted([path, *path.rglob("*")] if path.is_dir() else [path]):
            if item.is_symlink():
                digests[str(item)] = os.readlink(item)
            elif item.is_file():
                digests[str(item)] = hashlib.sha1(item.read_bytes()).hexdigest()
    return digests


@pytest.mark.parametrize("fault", FAULTS, ids=[f.name for f in FAULTS])
def test_fault(fault: Fault, tmp_path: Path) -> None:
    case = fault.build(tmp_path)
    before = digest(case.inputs)
    if fault.outcome == "error":
        with pytest.raises(Exception) as caught:
            case.run()
        message = str(caught.value)
        assert not isinstance(caught.value, (AssertionError, KeyError, TypeError, AttributeError)), \
            message  # a clear error, not an internal one
    else:
        message = case.run()
    assert case.names in message, message
    assert re.search(case.cause, message, re.S), message
    assert digest(case.inputs) == before  # no input changed
    for output in case.outputs:
        assert not output.exists(), f"{output} was left behind"


def test_the_matrix_covers_at_least_25_faults_of_every_outcome_class() -> None:
    assert len(FAULTS) >= 25
    assert {f.outcome for f in FAULTS} == {"rejected", "error", "flag"}


# ------------------------------------------------------------------ through Snakemake itself


@pytest.fixture()
def batch(tmp_path: Path) -> Path:
    """A copy of the workflow with a two-sample sheet: A (a good capture) and B (its photos all
    corrupt), demo off."""
    work = copy_workflow(tmp_path / "work")
    capture(work / "captures" / "A", n_photos=6)
    photos_b, _ = capture(work / "captures" / "B", n_photos=0)
    for i in range(5):
        (photos_b / f"IMG_{i:04d}.jpg").write_bytes(b"\xff\xd8\xff" + bytes(100))
    pd.DataFrame({
        "sample": ["A", "B"], "landrace": ["L001", "L002"],
        "images": ["captures/A/photos", "captures/B/photos"],
        "depth": ["captures/A/depth", "captures/B/depth"],
    }).to_csv(work / "samples.tsv", sep="\t", index=False)
    write_yaml(work / "override.yaml", {"samples": "samples.tsv", "grain_scans": None, "demo": {"enabled": False},
                                        "ingest": {"min_images": 4}})
    return work


def run_batch(work: Path, *args: str) -> subprocess.CompletedProcess[str]:
    return snakemake(work, *args, "--cores", "1", "--configfile", "config/config.yaml",
                     "override.yaml", env={"PYTHONPATH": str(REPO)})


def test_with_keep_going_a_broken_sample_fails_with_its_log_and_the_other_completes(batch: Path):
    before = digest([batch / "captures"])
    done = run_batch(batch, "--keep-going", "results/ingest/A/manifest.json",
                     "results/ingest/B/manifest.json")
    assert done.returncode != 0
    manifest = json.loads((batch / "results/ingest/A/manifest.json").read_text())
    assert manifest["groups"]["phone"]["accepted"] == 6
    assert not (batch / "results/ingest/B").exists() or not any((batch / "results/ingest/B").iterdir())
    log = (batch / "logs/ingest/B.log").read_text()
    assert "ERROR" in log and "sample B: only 0 usable images in captures/B/photos" in log
    qc = pd.read_csv(batch / "results/tables/qc.tsv", sep="\t", keep_default_na=False).set_index("sample")
    assert qc.loc["B", "status"] == "failed" and qc.loc["B", "failed_stage"] == "ingest"
    assert qc.loc["B", "log"] == "logs/ingest/B.log"
    assert qc.loc["A", "status"] == "not run" and qc.loc["A", "not_run_stage"] == "sfm"
    assert digest([batch / "captures"]) == before


def test_a_job_killed_mid_run_leaves_no_output_and_the_rerun_completes_it(batch: Path):
    photos = batch / "captures" / "A" / "photos"
    for i in range(6, 400):  # enough photos (copies: each is decoded, then rejected as duplicate)
        (photos / f"IMG_{i:04d}.jpg").write_bytes((photos / f"IMG_{i % 6:04d}.jpg").read_bytes())
    before = digest([batch / "captures"])
    target = "results/ingest/A/manifest.json"
    job = subprocess.Popen(
        [sys.executable, "-m", "snakemake", target, "--cores", "1", "--configfile",
         "config/config.yaml", "override.yaml"], cwd=batch, start_new_session=True,
        env={**os.environ, "XDG_CACHE_HOME": str(batch / ".cache"), "PYTHONPATH": str(REPO)},
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    log = batch / "logs" / "ingest" / "A.log"
    deadline = time.monotonic() + 120
    while not log.exists():  # the script has started (its logger opened the log)
        assert job.poll() is None and time.monotonic() < deadline, "ingest never started"
        time.sleep(0.05)
    os.killpg(job.pid, signal.SIGKILL)  # the node dies: Snakemake and its job at once
    job.wait(timeout=30)
    assert not (batch / target).exists()  # nothing a rerun would trust
    assert not (batch / "results/ingest/A/images").exists()
    locked = run_batch(batch, target)
    assert locked.returncode != 0 and "--unlock" in locked.stdout + locked.stderr
    assert run_batch(batch, "--unlock").returncode == 0
    rerun = run_batch(batch, target)
    assert rerun.returncode == 0, rerun.stdout[-3000:]
    manifest = json.loads((batch / target).read_text())
    assert manifest["groups"]["phone"]["accepted"] + manifest["groups"]["phone"]["rejected"] == 400
    assert digest([batch / "captures"]) == before
