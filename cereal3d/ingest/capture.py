"""Ingest one tiller capture: check every input file, and stage the usable ones for COLMAP.

A capture is a folder of phone photos (or a phone video) plus, optionally, a folder of depth
frames, each a uint16 PNG in mm aligned to its own colour frame (`<frame>.depth.png` with
`<frame>.color.<ext>`), and optionally the depth camera's `calibration.json`. Without depth frames
the capture has no scale: structure from motion and dense stereo run, and the model stays in SfM
units. Every input file ends up in the manifest,
accepted or rejected with a reason, and the accepted images are laid out in the staging folder
that structure from motion reads: `phone/<name>` and `depth/<frame>.color.<ext>`. Staged images
are symlinks to the inputs; only HEIC photos, photos that EXIF says are rotated, and video
frames are written as new JPEG files. Inputs are never modified or moved.

Input paths are judged as what they are: an image's pixel count is read from its header and
checked against `max_image_pixels` before it is decoded (a decompression bomb is one rejected
file, not a failed sample), a depth frame's median valid depth must lie in the sensor's working
range (a frame in other units than mm would give a scale off by that factor), and a symlink whose
target lies outside the input folder is rejected rather than followed.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections import Counter
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import pillow_heif
from PIL import Image, ImageOps, UnidentifiedImageError

from cereal3d.errors import InputError
from cereal3d.ingest.calibration import check_photo_size, read_phone_calibration
from cereal3d.io import atomic_directory
from cereal3d.ingest.video import VideoParams, candidate_frames, sharpness, thumbnail, thumbnail_difference

pillow_heif.register_heif_opener()
# The pixel limit is ingest.max_image_pixels, checked from the header before decoding; Pillow's
# own, lower default would raise (not reject) for a large but genuine photo.
Image.MAX_IMAGE_PIXELS = None

PHOTO_EXTENSIONS = {".jpg", ".jpeg", ".png", ".tif", ".tiff", ".heic", ".heif"}
VIDEO_EXTENSIONS = {".mp4", ".mov", ".m4v"}
CONVERTED_EXTENSIONS = {".heic", ".heif"}  # COLMAP cannot read these; they are staged as JPEG
IMAGE_SIGNATURES = (b"\xff\xd8\xff", b"\x89PNG", b"II*\x00", b"MM\x00*")
CALIBRATION_NAME = "calibration.json"
CALIBRATION_KEYS = ("width", "height", "fx", "fy", "cx", "cy")
PHONE, DEPTH = "phone", "depth"  # camera groups, also the staging sub-folders
EXIF_IFD, EXIF_ORIENTATION, EXIF_MAKE, EXIF_MODEL = 0x8769, 0x0112, 0x010F, 0x0110
EXIF_FOCAL_MM, EXIF_FOCAL_35MM = 0x920A, 0xA405
FULL_FRAME_DIAGONAL_MM = float(np.hypot(36.0, 24.0))


@dataclass(frozen=True)
class IngestParams:
    """Config section `ingest`."""

    min_images: int
    min_side_px: int
    sharpness_max_side_px: int
    blur_relative_min: float
    depth_min_valid_fraction: float
    depth_range_mm: tuple[float, float]  # the sensor's working range: a frame's median must lie in it
    max_image_pixels: int
    jpeg_quality: int
    video: VideoParams

    @classmethod
    def from_config(cls, cfg: dict[str, Any]) -> IngestParams:
        depth_range = (float(cfg["depth_range_mm"]["min"]), float(cfg["depth_range_mm"]["max"]))
        return cls(**{**cfg, "depth_range_mm": depth_range, "video": VideoParams(**cfg["video"])})


@dataclass
class FileRecord:
    """The verdict on one input file (or one video frame)."""

    path: str
    kind: str  # photo | video | video_frame | depth | depth_color | calibration | other
    status: str = "accepted"
    reason: str | None = None  # unreadable | truncated | wrong_type | too_small | blurred | ...
    detail: str | None = None
    image_name: str | None = None

    def reject(self, reason: str, detail: str) -> FileRecord:
        self.status, self.reason, self.detail = "rejected", reason, detail
        return self


@dataclass
class Candidate:
    """A decodable image waiting for the blur, duplicate and staging decisions."""

    record: FileRecord
    group: str
    width: int
    height: int
    sharpness: float
    digest: str
    exif: dict[str, Any] = field(default_factory=dict)
    needs_conversion: bool = False
    video_frame: np.ndarray | None = None  # BGR pixels of a frame taken from a video
    frame: str | None = None  # depth frame name, for depth colour images


def ingest_capture(
    sample: str, images_path: Path, depth_path: Path | None, staging: Path, params: IngestParams,
    phone_calibration: Path | None = None,
) -> dict[str, Any]:
    """Check all inputs of one capture, stage the usable images under `staging`, return the manifest.

    `depth_path` None is a capture without depth frames (an SfM-only sample);
    `phone_calibration` a calibration.json with the phone's intrinsics, checked against the photos.
    The manifest is returned even when too few images are usable; `check_usable` turns that into
    the error, so the caller can log the per-file verdicts first.
    """
    records: list[FileRecord] = []
    phone = _phone_candidates(Path(images_path), params, records)
    phone = _reject_blurred(phone, params.blur_relative_min)
    calibration_of_phone = None
    if phone_calibration is not None:
        calibration_of_phone = read_phone_calibration(phone_calibration)
        for candidate in phone:
            if candidate.record.status == "accepted":
                check_photo_size(calibration_of_phone, _stored_size(candidate), candidate.record.path)
    depth_frames, depth_colour, calibration = [], [], None
    if depth_path is not None:
        depth_frames, depth_colour, calibration = _depth_candidates(Path(depth_path), params, records)
    staging.mkdir(parents=True, exist_ok=True)
    for group, candidates in ((PHONE, phone), (DEPTH, depth_colour)):
        (staging / group).mkdir()
        for candidate in candidates:
            if candidate.record.status == "accepted":
                _stage(candidate, staging, params.jpeg_quality)
    names = {c.frame: c.record.image_name for c in depth_colour}
    for frame in depth_frames:
        frame["image_name"] = names[frame["frame"]]
    images = [_image_entry(c) for c in phone + depth_colour if c.record.status == "accepted"]
    return {
        "sample": sample,
        "images_input": os.fspath(images_path),
        "depth_input": os.fspath(depth_path) if depth_path is not None else None,
        "groups": _group_summary(images, records),
        "images": images,
        "depth_frames": depth_frames,
        "calibration": calibration,
        "phone_calibration": calibration_of_phone,
        "files": [asdict(r) for r in records],
    }


def stage_capture(
    sample: str, images_path: Path, depth_path: Path | None, staging: Path, params: IngestParams,
    phone_calibration: Path | None = None,
) -> dict[str, Any]:
    """`ingest_capture` into a sibling of `staging` that is renamed into place when complete."""
    return atomic_directory(
        lambda tmp: ingest_capture(sample, images_path, depth_path, tmp, params, phone_calibration),
        staging,
    )


def check_usable(manifest: dict[str, Any], params: IngestParams) -> None:
    """Fail with one message naming the sample, folders and counts when a capture is unusable.

    A capture given a depth folder needs a usable depth frame in it; one without is SfM-only.
    """
    phone = manifest["groups"][PHONE]
    n_depth = len(manifest["depth_frames"])
    depth_missing = manifest["depth_input"] is not None and n_depth == 0
    if phone["accepted"] >= params.min_images and not depth_missing:
        return
    reasons = Counter(
        r["reason"] for r in manifest["files"] if r["status"] == "rejected" and r["kind"] != "other"
    )
    rejected = ", ".join(f"{n} {reason}" for reason, n in sorted(reasons.items())) or "none"
    examples = [f"{r['path']}: {r['reason']} ({(r['detail'] or '')[:100]})" for r in manifest["files"]
                if r["status"] == "rejected" and r["kind"] != "other"][:3]
    if examples:
        rejected += "; e.g. " + ", ".join(examples)
    problems = []
    if phone["accepted"] < params.min_images:
        problems.append(
            f"only {phone['accepted']} usable images in {manifest['images_input']} "
            f"(at least {params.min_images} needed)"
        )
    if depth_missing:
        problems.append(f"no usable depth frame in {manifest['depth_input']}")
    raise InputError(
        f"sample {manifest['sample']}",
        "; ".join(problems) + f" [rejected: {rejected}]",
        "see the reasons per file in the ingest log; add sharper photos or fix the depth folder "
        "(<frame>.depth.png, uint16 mm, aligned to <frame>.color.jpg), or lower ingest.min_images",
    )


# ---------------------------------------------------------------------------- phone images


def _phone_candidates(
    images_path: Path, params: IngestParams, records: list[FileRecord]
) -> list[Candidate]:
    if images_path.is_file():
        paths = [images_path]
    else:
        paths = sorted(p for p in images_path.iterdir() if not p.is_dir())
    candidates: list[Candidate] = []
    seen: dict[str, str] = {}
    for path in paths:
        extension = path.suffix.lower()
        if _links_outside(path, images_path):
            records.append(FileRecord(os.fspath(path), "photo").reject(
                "outside_input", "a symlink to a file outside the images folder; copy the file in"))
            continue
        if extension in VIDEO_EXTENSIONS:
            candidates += _video_candidates(path, params, records)
            continue
        record = FileRecord(os.fspath(path), "photo")
        records.append(record)
        if extension not in PHOTO_EXTENSIONS:
            record.reject("wrong_type", f"'{extension or path.name}' is not a photo or video type")
            continue
        candidate = _read_candidate(record, PHONE, params)
        if candidate is None:
            continue
        if candidate.digest in seen:
            record.reject("duplicate", f"same pixels as {seen[candidate.digest]}")
            continue
        seen[candidate.digest] = record.path
        candidates.append(candidate)
    return candidates


def _video_candidates(
    path: Path, params: IngestParams, records: list[FileRecord]
) -> list[Candidate]:
    """Frames of one video: sampled, sharpest per window, near-duplicates of the last kept dropped."""
    video_record = FileRecord(os.fspath(path), "video")
    records.append(video_record)
    candidates: list[Candidate] = []
    last_kept: np.ndarray | None = None
    try:
        frames = list(candidate_frames(path, params.video, params.sharpness_max_side_px))
    except InputError as error:
        video_record.reject("unreadable", error.problem)
        return []
    if not frames:
        video_record.reject("unreadable", "no frame of the video could be decoded (its container "
                            "announces frames, the codec yields none); re-export it as MP4 (H.264)")
        return []
    for frame in frames:
        record = FileRecord(f"{path}#frame={frame.index}", "video_frame")
        records.append(record)
        height, width = frame.bgr.shape[:2]
        if min(height, width) < params.min_side_px:
            record.reject("too_small", f"{width}x{height} px, under {params.min_side_px} px")
            continue
        thumb = thumbnail(cv2.cvtColor(frame.bgr, cv2.COLOR_BGR2GRAY))
        difference = 1.0 if last_kept is None else thumbnail_difference(thumb, last_kept)
        if difference < params.video.duplicate_max_difference:
            record.reject("duplicate", f"differs by {difference:.4f} from the previous kept frame")
            continue
        last_kept = thumb
        record.image_name = f"{PHONE}/{path.stem}_{frame.index:06d}.jpg"
        candidates.append(
            Candidate(record, PHONE, width, height, frame.sharpness, "", video_frame=frame.bgr)
        )
    video_record.detail = f"{len(candidates)} frames kept of {len(frames)} sampled"
    return candidates


def _reject_blurred(candidates: list[Candidate], relative_min: float) -> list[Candidate]:
    """Reject images whose sharpness is under `relative_min` times the group's median.

    Relative to the capture's own median, because absolute variance-of-Laplacian values depend on
    the scene, the lighting and the camera.
    """
    if not candidates:
        return candidates
    median = float(np.median([c.sharpness for c in candidates]))
    for candidate in candidates:
        ratio = candidate.sharpness / median if median > 0 else 1.0
        if ratio < relative_min:
            candidate.record.reject(
                "blurred", f"sharpness {candidate.sharpness:.1f} is {ratio:.2f} x the median"
            )
    return candidates


# ---------------------------------------------------------------------------- depth frames


def _depth_candidates(
    depth_path: Path, params: IngestParams, records: list[FileRecord]
) -> tuple[list[dict[str, Any]], list[Candidate], dict[str, Any] | None]:
    """Pair `<frame>.depth.png` with `<frame>.color.<ext>`, check both, read calibration.json."""
    if not depth_path.is_dir():
        raise InputError(
            str(depth_path),
            "the depth path is not a folder",
            "point the sample's depth column at "
            "the folder holding <frame>.depth.png, <frame>.color.jpg and calibration.json",
        )
    depth_files: dict[str, Path] = {}
    colour_files: dict[str, Path] = {}
    calibration = None
    for path in sorted(p for p in depth_path.iterdir() if not p.is_dir()):
        name = path.name
        if _links_outside(path, depth_path):
            records.append(FileRecord(os.fspath(path), "other").reject(
                "outside_input", "a symlink to a file outside the depth folder; copy the file in"))
        elif name == CALIBRATION_NAME:
            calibration = _read_calibration(path)
            records.append(FileRecord(os.fspath(path), "calibration"))
        elif name.lower().endswith(".depth.png"):
            depth_files[name[: -len(".depth.png")]] = path
        elif ".color." in name and path.suffix.lower() in PHOTO_EXTENSIONS:
            colour_files[name[: name.index(".color.")]] = path
        else:
            records.append(
                FileRecord(os.fspath(path), "other").reject(
                    "wrong_type", "not <frame>.depth.png, <frame>.color.<ext> or calibration.json"
                )
            )
    frames: list[dict[str, Any]] = []
    colours: list[Candidate] = []
    for frame in sorted(set(depth_files) | set(colour_files)):
        entry = _check_depth_pair(
            frame, depth_files.get(frame), colour_files.get(frame), params, records
        )
        if entry is not None:
            frames.append(entry[0])
            colours.append(entry[1])
    if calibration is not None:
        _check_calibration(calibration, colours, depth_path)
    return frames, colours, calibration


def _check_depth_pair(
    frame: str,
    depth: Path | None,
    colour: Path | None,
    params: IngestParams,
    records: list[FileRecord],
) -> tuple[dict[str, Any], Candidate] | None:
    depth_record = FileRecord(os.fspath(depth), "depth") if depth else None
    colour_record = FileRecord(os.fspath(colour), "depth_color") if colour else None
    records.extend(r for r in (depth_record, colour_record) if r is not None)
    if depth_record is None or colour_record is None:
        lone = depth_record or colour_record
        missing = f"{frame}.color.jpg" if depth_record else f"{frame}.depth.png"
        lone.reject("unpaired", f"no {missing} beside it")
        return None
    colour_candidate = _read_candidate(colour_record, DEPTH, params)
    depth_image = _open_image(depth_record, params.max_image_pixels)
    if colour_candidate is None or depth_image is None:
        if colour_candidate is None and depth_record.status == "accepted":
            depth_record.reject(
                "unpaired", f"its colour frame was rejected ({colour_record.reason})"
            )
        elif colour_candidate is not None:
            colour_record.reject(
                "unpaired", f"its depth frame was rejected ({depth_record.reason})"
            )
        return None
    depth_mm = np.asarray(depth_image)
    problem = _depth_problem(depth_mm, colour_candidate, params.depth_min_valid_fraction,
                             params.depth_range_mm)
    if problem is not None:
        depth_record.reject(*problem)
        colour_record.reject("unpaired", f"its depth frame was rejected ({problem[0]})")
        return None
    colour_record.image_name = f"{DEPTH}/{colour.name}"
    if colour_candidate.needs_conversion:
        colour_record.image_name = f"{DEPTH}/{frame}.color.jpg"
    colour_candidate.frame = frame
    entry = {
        "frame": frame,
        "image_name": colour_record.image_name,
        "color": os.fspath(colour),
        "depth": os.fspath(depth),
        "width": colour_candidate.width,
        "height": colour_candidate.height,
        "valid_fraction": float(np.mean(depth_mm > 0)),
    }
    return entry, colour_candidate


def _depth_problem(
    depth_mm: np.ndarray, colour: Candidate, min_valid_fraction: float,
    depth_range_mm: tuple[float, float],
) -> tuple[str, str] | None:
    """Why a decoded depth image cannot be used with its colour frame, or None."""
    if depth_mm.dtype != np.uint16 or depth_mm.ndim != 2:
        return (
            "wrong_type",
            f"depth must be a single-channel uint16 PNG in mm, this is {depth_mm.dtype} with shape "
            f"{depth_mm.shape}",
        )
    height, width = depth_mm.shape
    if (width, height) != (colour.width, colour.height):
        return (
            "misaligned",
            f"depth is {width}x{height} but its colour frame is {colour.width}x{colour.height}; "
            "export depth with 'transformed depth' (aligned to colour)",
        )
    valid = float(np.mean(depth_mm > 0))
    if valid < min_valid_fraction:
        return ("too_few_valid_pixels", f"{valid:.1%} valid pixels, under {min_valid_fraction:.0%}")
    median = float(np.median(depth_mm[depth_mm > 0]))
    low, high = depth_range_mm
    if not low <= median <= high:
        return (
            "implausible_depth",
            f"the median valid depth is {median:.0f}, outside the sensor's working range "
            f"{low:.0f}-{high:.0f} mm (ingest.depth_range_mm): depth must be in mm; a frame in "
            "other units would give a scale off by that factor. Export the raw depth in mm",
        )
    return None


def _read_calibration(path: Path) -> dict[str, Any]:
    try:
        calibration = json.loads(path.read_text())
        missing = [k for k in CALIBRATION_KEYS if k not in calibration]
    except (OSError, ValueError, TypeError) as error:
        raise InputError(
            str(path), f"cannot be read as JSON ({error})", "fix or remove it"
        ) from None
    if missing:
        raise InputError(
            str(path),
            f"lacks {', '.join(missing)}",
            f"write the colour camera's intrinsics as {{{', '.join(CALIBRATION_KEYS)}}} or remove it",
        )
    not_numbers = [k for k in CALIBRATION_KEYS if not _is_positive_number(calibration[k])]
    fractional = [k for k in ("width", "height") if k not in not_numbers
                  and float(calibration[k]) != int(calibration[k])]
    if not_numbers or fractional:
        raise InputError(
            str(path),
            f"{', '.join(not_numbers + fractional)} must be positive numbers (width and height "
            "whole pixels), written without quotes",
            'write e.g. "width": 1280, "fx": 605.2 (not "1280"), or remove the file',
        )
    return {k: calibration[k] for k in CALIBRATION_KEYS}


def _is_positive_number(value: Any) -> bool:
    return (isinstance(value, (int, float)) and not isinstance(value, bool)
            and bool(np.isfinite(value)) and value > 0)


def _check_calibration(calibration: dict[str, Any], colours: list[Candidate], folder: Path) -> None:
    for candidate in colours:
        if (candidate.width, candidate.height) != (calibration["width"], calibration["height"]):
            raise InputError(
                str(folder / CALIBRATION_NAME),
                f"is for {calibration['width']}x{calibration['height']} images but "
                f"{candidate.record.path} is {candidate.width}x{candidate.height}",
                "export the calibration of the colour resolution you recorded, or remove the file",
            )


# ---------------------------------------------------------------------------- shared image checks


def _open_image(record: FileRecord, max_pixels: int) -> Image.Image | None:
    """Decode a file fully; on failure reject its record with the reason and return None.

    The pixel count comes from the header and is checked before decoding, so an image that would
    decompress to gigabytes is rejected without being decoded.
    """
    path = Path(record.path)
    try:
        if path.stat().st_size == 0:
            record.reject("truncated", "the file is empty")
            return None
        image = Image.open(path)
        width, height = image.size
        if width * height > max_pixels:
            image.close()
            record.reject("too_large", f"{width}x{height} px ({width * height / 1e6:.0f} "
                          f"megapixels) is over ingest.max_image_pixels ({max_pixels / 1e6:.0f} "
                          "megapixels): a decompression bomb, or not a photo of this capture")
            return None
        image.load()
        return image
    except UnidentifiedImageError:
        if _has_image_signature(path):
            record.reject("unreadable", "an image header that cannot be decoded (corrupt file)")
        else:
            record.reject("wrong_type", "the content is not a JPEG, PNG, TIFF or HEIC image")
    except OSError as error:
        if "truncated" in str(error).lower():
            record.reject("truncated", str(error))
        else:
            record.reject("unreadable", str(error))
    except (ValueError, SyntaxError, RuntimeError) as error:  # corrupt headers (PIL, pillow_heif)
        record.reject("unreadable", str(error))
    return None


def _has_image_signature(path: Path) -> bool:
    """True when the first bytes are those of a JPEG, PNG, TIFF or HEIC file."""
    with open(path, "rb") as handle:
        head = handle.read(12)
    return head.startswith(IMAGE_SIGNATURES) or head[4:8] == b"ftyp"


def _links_outside(path: Path, folder: Path) -> bool:
    """True for a symlink whose target lies outside `folder` (inputs are read only from there)."""
    return path.is_symlink() and not path.resolve().is_relative_to(folder.resolve())


def _read_candidate(record: FileRecord, group: str, params: IngestParams) -> Candidate | None:
    image = _open_image(record, params.max_image_pixels)
    if image is None:
        return None
    exif = image.getexif()
    orientation = int(exif.get(EXIF_ORIENTATION, 1))
    upright = ImageOps.exif_transpose(image) if orientation != 1 else image
    width, height = upright.size
    if min(width, height) < params.min_side_px:
        record.reject("too_small", f"{width}x{height} px, under {params.min_side_px} px")
        return None
    gray = np.asarray(upright.convert("L"))
    extension = Path(record.path).suffix.lower()
    return Candidate(
        record,
        group,
        width,
        height,
        sharpness(gray, params.sharpness_max_side_px),
        hashlib.sha1(gray.tobytes()).hexdigest(),
        exif={**_camera_exif(exif, width, height), "exif_orientation": orientation},
        needs_conversion=extension in CONVERTED_EXTENSIONS or orientation != 1,
    )


def _stored_size(candidate: Candidate) -> tuple[int, int]:
    """Width and height of the pixels as stored: the upright size, unturned for EXIF's quarter turns."""
    if candidate.exif.get("exif_orientation", 1) in (5, 6, 7, 8):
        return candidate.height, candidate.width
    return candidate.width, candidate.height


def _camera_exif(exif: Image.Exif, width: int, height: int) -> dict[str, Any]:
    """Make, model and the focal length in pixels from the 35 mm-equivalent focal length.

    EXIF defines the 35 mm equivalent by the diagonal, so f_px = f35 * diagonal_px / 43.27 mm.
    """
    details = exif.get_ifd(EXIF_IFD)
    focal_35mm = details.get(EXIF_FOCAL_35MM)
    focal_mm = details.get(EXIF_FOCAL_MM)
    result: dict[str, Any] = {
        "make": str(exif.get(EXIF_MAKE, "")).strip("\x00 ") or None,
        "model": str(exif.get(EXIF_MODEL, "")).strip("\x00 ") or None,
        "focal_length_mm": float(focal_mm) if focal_mm else None,
        "focal_length_35mm": float(focal_35mm) if focal_35mm else None,
        "focal_px": None,
    }
    if focal_35mm:
        result["focal_px"] = (
            float(focal_35mm) * float(np.hypot(width, height)) / FULL_FRAME_DIAGONAL_MM
        )
    return result


def _stage(candidate: Candidate, staging: Path, jpeg_quality: int) -> None:
    """Link (or, for HEIC, rotated photos and video frames, write) one image into the staging folder."""
    record = candidate.record
    if record.image_name is None:
        source = Path(record.path)
        name = source.name if not candidate.needs_conversion else f"{source.stem}.jpg"
        if (staging / candidate.group / name).exists():
            name = f"{source.name}.jpg"
        record.image_name = f"{candidate.group}/{name}"
    target = staging / record.image_name
    if candidate.video_frame is not None:
        quality = [cv2.IMWRITE_JPEG_QUALITY, jpeg_quality]
        if not cv2.imwrite(os.fspath(target), candidate.video_frame, quality):
            raise OSError(f"cannot write {target}")
    elif candidate.needs_conversion:
        with Image.open(record.path) as image:
            exif = image.getexif()
            upright = ImageOps.exif_transpose(image).convert("RGB")
            exif[EXIF_ORIENTATION] = 1
            upright.save(target, "JPEG", quality=jpeg_quality, exif=exif.tobytes())
    else:
        source = Path(record.path).resolve()
        os.symlink(os.path.relpath(source, target.parent.resolve()), target)


def _image_entry(candidate: Candidate) -> dict[str, Any]:
    return {
        "name": candidate.record.image_name,
        "group": candidate.group,
        "source": candidate.record.path,
        "width": candidate.width,
        "height": candidate.height,
        "sharpness": round(candidate.sharpness, 3),
        **({"frame": candidate.frame} if candidate.frame else {}),
        **candidate.exif,
    }


def _group_summary(images: list[dict[str, Any]], records: list[FileRecord]) -> dict[str, Any]:
    kinds = {PHONE: ("photo", "video_frame"), DEPTH: ("depth_color",)}
    summary = {}
    for group, group_kinds in kinds.items():
        mine = [r for r in records if r.kind in group_kinds]
        accepted = [i for i in images if i["group"] == group]
        focals = [i["focal_px"] for i in accepted if i.get("focal_px")]
        summary[group] = {
            "accepted": len(accepted),
            "rejected": sum(r.status == "rejected" for r in mine),
            "rejected_by_reason": dict(Counter(r.reason for r in mine if r.status == "rejected")),
            "focal_px_exif": float(np.median(focals)) if focals else None,
        }
    return summary
