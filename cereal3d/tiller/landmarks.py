"""Named tiller landmarks, the paper's trait definitions on them, and CloudCompare picked points.

The tiller paper measured every trait from points picked by hand in CloudCompare. This module is
the single definition of those traits from landmarks; the simulator uses it for its reference values, the
landmarks mode for user picks, and the automatic mode for the landmarks it finds.

Landmark names (lengths in the model's units, mm for actual-size models):
  stem_base                      the cut base of the stem (held in the clamp)
  node_1 .. node_N               stem nodes, node_1 the first node below the panicle
  panicle_base, panicle_tip      the neck node and the tip of the panicle
  <leaf>_collar                  where the blade leaves the sheath (leaf = flag_leaf, leaf2, leaf3)
  <leaf>_blade                   a point on the blade close to the collar (blade direction)
  <leaf>_stem                    a point on the stem from the collar towards the panicle
  <leaf>_tip                     the tip of the blade
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from cereal3d.errors import InputError
from cereal3d.io import atomic_path

LEAVES: tuple[str, ...] = ("flag_leaf", "leaf2", "leaf3")
ANGLE_TRAITS: dict[str, str] = {
    "flag_leaf": "flag_leaf_angle_deg",
    "leaf2": "second_leaf_angle_deg",
    "leaf3": "third_leaf_angle_deg",
}
LENGTH_TRAITS: tuple[str, ...] = (
    "flag_leaf_length_cm",
    "panicle_length_cm",
    "first_internode_length_cm",
    "stem_length_cm",
    "tiller_length_cm",
)
#: The seven traits of the tiller paper, in its order, then tiller length (validated against manual).
TRAITS: tuple[str, ...] = (
    "flag_leaf_length_cm",
    "panicle_length_cm",
    "first_internode_length_cm",
    "stem_length_cm",
    "flag_leaf_angle_deg",
    "second_leaf_angle_deg",
    "third_leaf_angle_deg",
    "tiller_length_cm",
)
MM_PER_CM = 10.0

Landmarks = dict[str, np.ndarray]


def node_names(landmarks: Landmarks) -> list[str]:
    """The node landmarks present, ordered from the panicle down (node_1, node_2, ...)."""
    numbered = [(int(m.group(1)), name) for name in landmarks if (m := re.fullmatch(r"node_(\d+)", name))]
    return [name for _, name in sorted(numbered)]


def stem_polyline(landmarks: Landmarks) -> np.ndarray:
    """Stem base, then the nodes from the base upwards, then the panicle base (N x 3)."""
    nodes = node_names(landmarks)
    names = ["stem_base", *reversed(nodes), "panicle_base"]
    return np.array([landmarks[name] for name in names], dtype=float)


def angle_deg(vertex: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    """The angle at `vertex` between the rays to `a` and to `b`, in degrees."""
    u, v = np.asarray(a, float) - vertex, np.asarray(b, float) - vertex
    cos = np.dot(u, v) / (np.linalg.norm(u) * np.linalg.norm(v))
    return float(np.degrees(np.arccos(np.clip(cos, -1.0, 1.0))))


def _distance(landmarks: Landmarks, a: str, b: str) -> float:
    return float(np.linalg.norm(np.asarray(landmarks[a], float) - np.asarray(landmarks[b], float)))


def traits_from_landmarks(landmarks: Landmarks, mm_per_unit: float = 1.0) -> dict[str, float]:
    """The tiller traits by the paper's definitions; a trait whose landmarks are missing is left out.

    Lengths are returned in cm (`mm_per_unit` converts the landmarks' units to mm), angles in degrees.
    """
    cm = mm_per_unit / MM_PER_CM
    have = set(landmarks)
    traits: dict[str, float] = {}
    if {"panicle_base", "panicle_tip"} <= have:
        traits["panicle_length_cm"] = _distance(landmarks, "panicle_base", "panicle_tip") * cm
    if {"flag_leaf_collar", "flag_leaf_tip"} <= have:
        traits["flag_leaf_length_cm"] = _distance(landmarks, "flag_leaf_collar", "flag_leaf_tip") * cm
    if {"panicle_base", "node_1"} <= have:
        traits["first_internode_length_cm"] = _distance(landmarks, "panicle_base", "node_1") * cm
    if {"stem_base", "panicle_base"} <= have:
        segments = np.diff(stem_polyline(landmarks), axis=0)
        traits["stem_length_cm"] = float(np.linalg.norm(segments, axis=1).sum()) * cm
    for leaf, trait in ANGLE_TRAITS.items():
        if {f"{leaf}_collar", f"{leaf}_blade", f"{leaf}_stem"} <= have:
            traits[trait] = angle_deg(
                np.asarray(landmarks[f"{leaf}_collar"], float),
                landmarks[f"{leaf}_stem"],
                landmarks[f"{leaf}_blade"],
            )
    if {"stem_length_cm", "panicle_length_cm"} <= set(traits):
        traits["tiller_length_cm"] = traits["stem_length_cm"] + traits["panicle_length_cm"]
    return {name: traits[name] for name in TRAITS if name in traits}


def write_picked_points(path: str | Path, landmarks: Landmarks) -> None:
    """Write landmarks as a CloudCompare picked-points file (.pp XML), atomically."""
    root = ET.Element("PickedPoints")
    for name, xyz in landmarks.items():
        x, y, z = (f"{float(c):.6f}" for c in xyz)
        ET.SubElement(root, "point", name=name, x=x, y=y, z=z, active="1")
    ET.indent(root)
    with atomic_path(path) as tmp:
        ET.ElementTree(root).write(tmp, encoding="unicode", xml_declaration=False)


def read_picked_points(path: str | Path) -> Landmarks:
    """Read CloudCompare picks: a .pp XML file, or the ASCII export `name,x,y,z` (.txt/.csv).

    Names must be the landmark names above; an unknown or repeated name is an error, since a
    silently ignored pick would give a wrong trait. Errors describe what is wrong without quoting
    the file (a path pointing at another file must not print that file's content), except for a
    name shaped like a landmark name.
    """
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as error:
        raise InputError(str(path), f"cannot read the picked-points file ({error.strerror})",
                         "check the landmarks column of the sample sheet") from None
    except UnicodeDecodeError:
        raise InputError(str(path), "is not a text file, so not CloudCompare picks (.pp or ASCII)",
                         "check the landmarks column of the sample sheet") from None
    rows = _parse_pp(path, text) if text.lstrip().startswith("<") else _parse_ascii(path, text)
    landmarks: Landmarks = {}
    for name, xyz in rows:
        if not _is_known_name(name):
            raise InputError(str(path), f"unknown landmark name {_shown(name)}",
                             "name each pick as listed in README (e.g. stem_base, node_1, flag_leaf_tip)")
        if name in landmarks:
            raise InputError(str(path), f"landmark {_shown(name)} is picked twice", "keep one pick per name")
        landmarks[name] = np.asarray(xyz, dtype=float)
    return landmarks


def _shown(name: str) -> str:
    """A name quoted when it is shaped like a landmark name, else described (never echoed)."""
    return f"'{name}'" if re.fullmatch(r"[A-Za-z][A-Za-z0-9_]{0,39}", name) else "(not a landmark-style name)"


def _is_known_name(name: str) -> bool:
    if name in {"stem_base", "panicle_base", "panicle_tip"} or re.fullmatch(r"node_[1-9]\d*", name):
        return True
    leaf, _, part = name.rpartition("_")
    return leaf in LEAVES and part in {"collar", "blade", "stem", "tip"}


def _parse_pp(path: Path, text: str) -> list[tuple[str, list[float]]]:
    try:
        root = ET.fromstring(text)
    except ET.ParseError as error:
        raise InputError(str(path), f"not a valid CloudCompare .pp file ({error})",
                         "re-export the picks from CloudCompare (Point picking > Save as .pp)") from None
    rows = []
    for point in root.iter("point"):
        try:
            rows.append((point.attrib["name"], [float(point.attrib[k]) for k in ("x", "y", "z")]))
        except (KeyError, ValueError):
            raise InputError(str(path), f"<point> number {len(rows) + 1} lacks a name or numeric x/y/z",
                             "re-export the picks from CloudCompare") from None
    return rows


def _parse_ascii(path: Path, text: str) -> list[tuple[str, list[float]]]:
    rows = []
    for number, line in enumerate(text.splitlines(), start=1):
        fields = [f.strip() for f in re.split(r"[,;\t ]+", line.strip()) if f.strip()]
        if not fields or fields[0].startswith("#") or fields[0].lower() in {"name", "label"}:
            continue
        try:
            rows.append((fields[0], [float(v) for v in fields[1:4]]))
            if len(fields) < 4:
                raise ValueError
        except ValueError:
            raise InputError(f"{path} line {number}",
                             f"expected 'name,x,y,z', got {len(fields)} fields that are not a name "
                             "and three numbers",
                             "export picks as ASCII with the label first, or as .pp") from None
    return rows


def sample_picks_path(sample_row) -> str | None:
    """The sample sheet's `landmarks` cell as a path, or None when the cell is empty or absent."""
    path = sample_row.get("landmarks") if hasattr(sample_row, "get") else None
    return path if isinstance(path, str) and path.strip() else None
