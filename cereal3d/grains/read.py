"""Read a structured-light grain scan (PLY, PCD or XYZ/ASC text) as an (n, 3) array in mm.

Scanners export clouds as PLY or PCD (read with Open3D) or as text with one point per line, the
first three columns x y z, separated by whitespace or commas; header and comment lines (anything
whose first three fields are not numbers) are skipped. A scan is refused, with an InputError that
names it, when it is empty or unreadable, holds non-finite coordinates, has too few points, or
has an extent that says metres or centimetres rather than millimetres.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import open3d as o3d

from cereal3d.errors import InputError

OPEN3D_SUFFIXES = (".ply", ".pcd")
TEXT_SUFFIXES = (".xyz", ".asc", ".txt")
_FIELD_SPLIT = re.compile(r"[\s,;]+")
# Unit factors tried, in order, when a cloud's extent does not match the layout's in mm.
_UNITS = (("metres", 1000.0), ("centimetres", 10.0), ("inches", 25.4))


def read_scan(path: str | Path, what: str, min_points: int) -> np.ndarray:
    """The scan's points as float64 (n, 3); refuses an empty, unreadable or non-finite cloud."""
    path = Path(path)
    where = f"{what} ({path})"
    if not path.is_file():
        raise InputError(where, "the scan file does not exist", "fix the scan's path in the grain-scan sheet")
    suffix = path.suffix.lower()
    if suffix in OPEN3D_SUFFIXES:
        points = _read_open3d(path)
    elif suffix in TEXT_SUFFIXES:
        points = _read_text(path)
    else:
        raise InputError(where, f"unknown scan format '{suffix}'",
                         "export the scan as PLY, PCD or XYZ/ASC text (x y z per line)")
    if len(points) == 0:
        raise InputError(where, "the file holds no points (empty or unreadable)",
                         "re-export the scan from the scanner software")
    if not np.isfinite(points).all():
        bad = int((~np.isfinite(points)).any(axis=1).sum())
        raise InputError(where, f"{bad} of {len(points)} points have NaN or infinite coordinates",
                         "remove invalid points when exporting (or export only the merged, cleaned cloud)")
    if len(points) < min_points:
        raise InputError(where, f"only {len(points)} points (fewer than grains.min_scan_points = {min_points})",
                         "export the full merged cloud of all turns, not a subsample")
    return points


def check_units(points: np.ndarray, expected_extent_mm: float, what: str) -> None:
    """Refuse a cloud whose extent says it is not in mm (the layout says how wide the stage is).

    The extent (largest side of the bounding box) must lie within a factor 4 of the layout's: a
    6 x 4 stage is ~100-140 mm across, so a cloud ~0.1 across is in metres and ~10 in centimetres.
    """
    extent = float(np.ptp(points, axis=0).max())
    low, high = expected_extent_mm / 4.0, expected_extent_mm * 4.0
    if low <= extent <= high:
        return
    for unit, factor in _UNITS:
        if low <= extent * factor <= high:
            raise InputError(what, f"the cloud is {extent:.4g} units across but the layout is "
                                   f"~{expected_extent_mm:.0f} mm: it looks like it is in {unit}",
                             f"export it in mm, or multiply its coordinates by {factor:g}")
    raise InputError(what, f"the cloud is {extent:.4g} units across but the layout is ~{expected_extent_mm:.0f} mm",
                     "check the scan's units (mm expected) and that the sheet's layout is this stage's")


def _read_open3d(path: Path) -> np.ndarray:
    cloud = o3d.io.read_point_cloud(str(path), remove_nan_points=False, remove_infinite_points=False)
    return np.asarray(cloud.points, dtype=np.float64).reshape(-1, 3)


def _read_text(path: Path) -> np.ndarray:
    """x y z from the first three fields of each line whose first three fields are numbers."""
    rows = []
    with path.open("r", errors="replace") as handle:
        for line in handle:
            fields = _FIELD_SPLIT.split(line.strip())
            if len(fields) < 3:
                continue
            try:
                rows.append((float(fields[0]), float(fields[1]), float(fields[2])))
            except ValueError:
                continue
    return np.asarray(rows, dtype=np.float64).reshape(-1, 3)


def layout_extent_mm(sites_xy_mm: np.ndarray, pitch_mm: float) -> float:
    """The extent a scan of this layout should have in mm: the positions' span plus a pitch each side."""
    return float(np.ptp(sites_xy_mm, axis=0).max()) + 2 * pitch_mm
