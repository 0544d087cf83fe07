"""Read-back checks for written outputs, run before an output is moved into place.

Some writers report success on a failed write: Open3D's `write_point_cloud` and pycolmap's
`Reconstruction.write_binary` return normally when the disk fills up and the file is cut short.
A truncated output that reached its final name would be trusted by every later run, so each
writer of cereal3d hands one of these checks to `cereal3d.io.atomic_path` (or
`atomic_directory`): the temporary file is read back, and only a complete one is renamed.
Each check raises `OutputWriteError` naming the output and what is wrong with it.
"""

from __future__ import annotations

import json
import os
import struct
from collections.abc import Callable
from pathlib import Path

import pandas as pd

from cereal3d.errors import OutputWriteError

Verify = Callable[[Path], None]

PLY_TYPE_BYTES = {
    "char": 1, "uchar": 1, "int8": 1, "uint8": 1, "short": 2, "ushort": 2, "int16": 2,
    "uint16": 2, "int": 4, "uint": 4, "int32": 4, "uint32": 4, "float": 4, "float32": 4,
    "double": 8, "float64": 8,
}


def check_json(path: Path) -> None:
    """The file parses as JSON."""
    try:
        json.loads(path.read_text())
    except (OSError, ValueError) as error:
        raise OutputWriteError(path, f"does not read back as JSON ({error})") from None


def check_text(expected: str) -> Verify:
    """The file reads back as the text written (a page or a note, all of it)."""
    def check(path: Path) -> None:
        try:
            written = path.read_text(encoding="utf-8")
        except (OSError, ValueError) as error:
            raise OutputWriteError(path, f"does not read back as text ({error})") from None
        if written != expected:
            raise OutputWriteError(path, f"reads back {len(written)} of {len(expected)} characters")
    return check


def check_tsv(n_rows: int) -> Verify:
    """The TSV reads back with `n_rows` data rows."""
    def check(path: Path) -> None:
        try:
            table = pd.read_csv(path, sep="\t", dtype=str, keep_default_na=False)
        except (OSError, ValueError) as error:
            raise OutputWriteError(path, f"does not read back as TSV ({error})") from None
        if len(table) != n_rows:
            raise OutputWriteError(path, f"reads back {len(table)} rows of {n_rows} written")
    return check


def ply_layout(path: Path) -> tuple[str, dict[str, int], int, int | None]:
    """(format, element counts, header bytes, body bytes a binary file must hold; None for ASCII or
    list properties) from a PLY header."""
    counts: dict[str, int] = {}
    strides: dict[str, int | None] = {}
    element = None
    fmt = None
    with open(path, "rb") as handle:
        if handle.readline().strip() != b"ply":
            raise OutputWriteError(path, "is not a PLY file (no 'ply' magic line)")
        for raw in handle:
            words = raw.decode("ascii", "replace").split()
            if not words:
                continue
            if words[0] == "format" and len(words) > 1:
                fmt = words[1]
            elif words[0] == "element" and len(words) == 3:
                element = words[1]
                counts[element] = int(words[2])
                strides[element] = 0
            elif words[0] == "property" and element is not None:
                size = None if words[1] == "list" else PLY_TYPE_BYTES.get(words[1])
                strides[element] = None if size is None or strides[element] is None \
                    else strides[element] + size
            elif words[0] == "end_header":
                header_bytes = handle.tell()
                break
        else:
            raise OutputWriteError(path, "has no complete PLY header (the file is cut short)")
    if fmt is None:
        raise OutputWriteError(path, "has no 'format' line in its PLY header")
    body = None
    if fmt.startswith("binary") and all(s is not None for s in strides.values()):
        body = sum(counts[name] * strides[name] for name in counts)  # type: ignore[operator]
    return fmt, counts, header_bytes, body


def check_ply(expected_vertices: int | None = None) -> Verify:
    """A complete PLY: its header's vertex count is `expected_vertices` (when given) and a binary
    file is exactly as long as the header says (an ASCII one holds at least that many lines)."""
    def check(path: Path) -> None:
        fmt, counts, header_bytes, body = ply_layout(path)
        n = counts.get("vertex", 0)
        if expected_vertices is not None and n != expected_vertices:
            raise OutputWriteError(path, f"holds {n} vertices where {expected_vertices} were written")
        size = path.stat().st_size
        if body is not None and size != header_bytes + body:
            raise OutputWriteError(
                path, f"is {size} bytes where its header calls for {header_bytes + body} "
                f"({n} vertices): the write was cut short")
        if fmt == "ascii":
            with open(path, "rb") as handle:
                handle.seek(header_bytes)
                lines = sum(1 for line in handle if line.strip())
            if lines < sum(counts.values()):
                raise OutputWriteError(path, f"holds {lines} data lines of {sum(counts.values())}")
    return check


def check_png(path: Path) -> None:
    """The file decodes fully as a PNG image."""
    from PIL import Image

    try:
        with Image.open(path) as image:
            if image.format != "PNG":
                raise OutputWriteError(path, f"is {image.format}, not PNG")
            image.load()
    except OutputWriteError:
        raise
    except Exception as error:  # PIL raises OSError, ValueError, SyntaxError for a cut file
        raise OutputWriteError(path, f"does not decode as PNG ({error})") from None


def check_colmap_model(n_images: int, n_points: int) -> Verify:
    """The COLMAP model folder is complete: images.bin and points3D.bin hold every record their
    counts announce, to the last byte, and the model reads back with `n_images` images
    and `n_points` points. The records are walked before pycolmap reads the model, because its
    reader trusts the counts in a cut file (and may allocate without bound)."""
    def check(folder: Path) -> None:
        import pycolmap

        for name, walk, expected in (("images.bin", _walk_images_bin, n_images),
                                     ("points3D.bin", _walk_points3d_bin, n_points)):
            path = folder / name
            if not path.is_file():
                raise OutputWriteError(folder, f"has no {name}")
            found = walk(path.read_bytes())
            if found is None:
                raise OutputWriteError(folder, f"has a {name} cut short: the write did not finish")
            if found != expected:
                raise OutputWriteError(folder, f"holds {found} records in {name} where {expected} "
                                       "were written")
        try:
            model = pycolmap.Reconstruction(os.fspath(folder))
        except Exception as error:  # pycolmap raises ValueError/RuntimeError on a bad file
            raise OutputWriteError(folder, f"does not read back as a COLMAP model ({error})") from None
        found_counts = (model.num_images(), model.num_points3D())
        if found_counts != (n_images, n_points):
            raise OutputWriteError(
                folder, f"reads back {found_counts[0]} images and {found_counts[1]} points where "
                f"{n_images} and {n_points} were written")
    return check


def _walk_points3d_bin(data: bytes) -> int | None:
    """The number of points in a COLMAP points3D.bin, or None unless its records fill it exactly.

    Layout: uint64 count; per point: uint64 id, 3 double xyz, 3 uint8 rgb, double error, uint64
    track length, then (uint32 image id, uint32 point2D index) per track element.
    """
    if len(data) < 8:
        return None
    count = struct.unpack_from("<Q", data, 0)[0]
    offset = 8
    for _ in range(count):
        if offset + 51 > len(data):
            return None
        track_length = struct.unpack_from("<Q", data, offset + 43)[0]
        offset += 51 + 8 * track_length
    return count if offset == len(data) else None


def _walk_images_bin(data: bytes) -> int | None:
    """The number of images in a COLMAP images.bin, or None unless its records fill it exactly.

    Layout: uint64 count; per image: uint32 id, 4 double qvec, 3 double tvec, uint32 camera id,
    NUL-terminated name, uint64 number of 2D points, then (double x, double y, uint64 point3D id)
    per 2D point.
    """
    if len(data) < 8:
        return None
    count = struct.unpack_from("<Q", data, 0)[0]
    offset = 8
    for _ in range(count):
        name_end = data.find(b"\0", offset + 64)
        if name_end < 0 or name_end + 9 > len(data):
            return None
        n_points2d = struct.unpack_from("<Q", data, name_end + 1)[0]
        offset = name_end + 9 + 24 * n_points2d
    return count if offset == len(data) else None
