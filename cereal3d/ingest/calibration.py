"""A phone's known intrinsics: its calibration.json, checked, and turned into COLMAP cameras.

The file holds the intrinsics of the photos as the phone stores their pixels (before any EXIF
rotation), as OpenCV's calibrateCamera gives them for photos read without rotation:

    {"width": 4032, "height": 3024, "fx": 3050.2, "fy": 3048.9, "cx": 2010.4, "cy": 1507.7,
     "distortion": [k1, k2, p1, p2]}        # or [k1, k2, p1, p2, k3], or [] for none

Photos that EXIF says are shown rotated are staged upright, so their camera is the calibrated
one turned with them: a quarter turn swaps the focal lengths and moves the principal point, and
turns the tangential terms (p1, p2) with the image axes; the radial terms stay.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

from cereal3d.errors import InputError

PHONE_CALIBRATION_KEYS = ("width", "height", "fx", "fy", "cx", "cy", "distortion")
DISTORTION_LENGTHS = {0: "PINHOLE", 4: "OPENCV", 5: "FULL_OPENCV"}
FORMAT_HINT = (
    'write {"width", "height", "fx", "fy", "cx", "cy"} as numbers (pixels) and "distortion" as a '
    "list of 0, 4 or 5 numbers (OpenCV order k1, k2, p1, p2, k3)"
)
QUARTER_TURNS = {1: 0, 6: 1, 3: 2, 8: 3}  # EXIF orientation -> clockwise quarter turns to upright


def read_phone_calibration(path: str | Path) -> dict[str, Any]:
    """The checked calibration: every key present, numbers where numbers belong, sizes positive and
    the principal point inside the image; an InputError naming the file otherwise."""
    path = Path(path)
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError) as error:
        raise InputError(str(path), f"cannot be read as JSON ({error})", FORMAT_HINT) from None
    if not isinstance(data, dict):
        raise InputError(str(path), "holds no JSON object", FORMAT_HINT)
    missing = [key for key in PHONE_CALIBRATION_KEYS if key not in data]
    if missing:
        raise InputError(str(path), f"lacks {', '.join(missing)}", FORMAT_HINT)
    not_numbers = [key for key in PHONE_CALIBRATION_KEYS[:-1] if not _is_number(data[key])]
    distortion = data["distortion"]
    if not isinstance(distortion, list) or not all(_is_number(value) for value in distortion):
        not_numbers.append("distortion")
    if not_numbers:
        shown = ", ".join(f"{key}={data[key]!r}" for key in not_numbers)
        raise InputError(str(path), f"holds values that are not numbers: {shown}", FORMAT_HINT)
    if len(distortion) not in DISTORTION_LENGTHS:
        raise InputError(
            str(path), f"has {len(distortion)} distortion coefficients", FORMAT_HINT
        )
    calibration = {key: float(data[key]) for key in PHONE_CALIBRATION_KEYS[:-1]}
    calibration["width"], calibration["height"] = int(data["width"]), int(data["height"])
    calibration["distortion"] = [float(value) for value in distortion]
    _check_geometry(calibration, path)
    return {**calibration, "path": str(path)}


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _check_geometry(calibration: dict[str, Any], path: Path) -> None:
    width, height = calibration["width"], calibration["height"]
    problems = [f"{key} = {calibration[key]:g} is not positive"
                for key in ("width", "height", "fx", "fy") if calibration[key] <= 0]
    if not 0 <= calibration["cx"] <= width or not 0 <= calibration["cy"] <= height:
        problems.append(
            f"the principal point ({calibration['cx']:g}, {calibration['cy']:g}) lies outside "
            f"the {width}x{height} image"
        )
    if problems:
        raise InputError(str(path), "; ".join(problems), FORMAT_HINT)


def check_photo_size(calibration: dict[str, Any], stored_size: tuple[int, int], photo: str) -> None:
    """The calibration must be for the size the photo's pixels are stored at."""
    expected = (calibration["width"], calibration["height"])
    if tuple(stored_size) != expected:
        raise InputError(
            calibration["path"],
            f"is for {expected[0]}x{expected[1]} photos but {photo} is stored at "
            f"{stored_size[0]}x{stored_size[1]}",
            "calibrate the phone at the resolution of these photos, or leave the sample's "
            "calibration column empty",
        )


def colmap_camera(calibration: dict[str, Any], exif_orientation: int) -> tuple[str, list[float]]:
    """COLMAP model name and parameters of the upright-staged photo of this orientation.

    A clockwise quarter turn maps a stored pixel (x, y) of a W x H image to (H - y, x): fx and fy
    swap, the new cx is H - cy and the new cy is cx; in normalised coordinates x' = -y, y' = x,
    which maps the tangential terms to p1' = p2, p2' = -p1.
    """
    if exif_orientation not in QUARTER_TURNS:
        raise InputError(
            calibration["path"],
            f"cannot be applied to a photo with EXIF orientation {exif_orientation} (mirrored)",
            "export the photos without mirroring, or leave the sample's calibration column empty",
        )
    fx, fy, cx, cy = (calibration[key] for key in ("fx", "fy", "cx", "cy"))
    width, height = calibration["width"], calibration["height"]
    distortion = list(calibration["distortion"])
    for _ in range(QUARTER_TURNS[exif_orientation]):
        fx, fy, cx, cy = fy, fx, height - cy, cx
        width, height = height, width
        if distortion:
            distortion[2], distortion[3] = distortion[3], -distortion[2]
    model = DISTORTION_LENGTHS[len(distortion)]
    extra = [0.0, 0.0, 0.0] if model == "FULL_OPENCV" else []  # k4..k6 of the rational model
    return model, [fx, fy, cx, cy, *distortion, *extra]
