"""Tiller outputs: traits.json, organs.ply and skeleton.ply (for CloudCompare), the traits table."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from cereal3d.io import atomic_path, read_json, write_json
from cereal3d.tiller.landmarks import TRAITS, Landmarks
from cereal3d.tiller.measure import Trait
from cereal3d.tiller.organs import ORGANS
from cereal3d.verify import check_ply


def write_ply(path: str | Path, points: np.ndarray, rgb: np.ndarray, organ: np.ndarray) -> None:
    """Binary PLY with colour and an `organ` scalar field (CloudCompare shows it as a scalar field)."""
    n = len(points)
    record = np.zeros(n, dtype=[("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("red", "u1"), ("green", "u1"),
                                ("blue", "u1"), ("organ", "u1")])
    record["x"], record["y"], record["z"] = points[:, 0], points[:, 1], points[:, 2]
    record["red"], record["green"], record["blue"] = rgb[:, 0], rgb[:, 1], rgb[:, 2]
    record["organ"] = organ
    header = ("ply\nformat binary_little_endian 1.0\ncomment cereal3d tiller organs; organ codes: "
              + ", ".join(f"{code}={name}" for name, (code, _) in ORGANS.items())
              + f"\nelement vertex {n}\nproperty float x\nproperty float y\nproperty float z\n"
              "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty uchar organ\nend_header\n")
    with atomic_path(path, check_ply(n)) as tmp:
        with open(tmp, "wb") as handle:
            handle.write(header.encode("ascii"))
            handle.write(record.tobytes())


def organ_colours(codes: np.ndarray) -> np.ndarray:
    table = np.zeros((256, 3), np.uint8)
    for code, colour in ORGANS.values():
        table[code] = colour
    return table[codes]


def write_organs_ply(path: str | Path, points: np.ndarray, point_organ: np.ndarray) -> None:
    codes = np.asarray(point_organ, np.uint8)
    write_ply(path, points, organ_colours(codes), codes)


def write_skeleton_ply(path: str | Path, edges: list[tuple[np.ndarray, np.ndarray, str]], step_mm: float) -> None:
    """The skeleton as points every `step_mm` along its segments, coloured by organ (any viewer shows it)."""
    pts, codes = [np.empty((0, 3))], [np.empty(0, np.uint8)]
    for a, b, organ in edges:
        n = max(2, int(np.ceil(np.linalg.norm(b - a) / step_mm)) + 1)
        t = np.linspace(0, 1, n)[:, None]
        pts.append(a + t * (b - a))
        codes.append(np.full(n, ORGANS[organ][0], np.uint8))
    codes_all = np.concatenate(codes)
    write_ply(path, np.concatenate(pts), organ_colours(codes_all), codes_all)


def landmark_edges(landmarks: Landmarks) -> list[tuple[np.ndarray, np.ndarray, str]]:
    """Polylines through picked landmarks (stem, panicle, leaves), for a skeleton.ply of picks."""
    from cereal3d.tiller.landmarks import LEAVES, stem_polyline

    edges = []
    if {"stem_base", "panicle_base"} <= set(landmarks):
        line = stem_polyline(landmarks)
        edges += [(a, b, "stem") for a, b in zip(line[:-1], line[1:])]
    if {"panicle_base", "panicle_tip"} <= set(landmarks):
        edges.append((landmarks["panicle_base"], landmarks["panicle_tip"], "panicle"))
    for leaf in LEAVES:
        if {f"{leaf}_collar", f"{leaf}_tip"} <= set(landmarks):
            edges.append((landmarks[f"{leaf}_collar"], landmarks[f"{leaf}_tip"], leaf))
    return edges


def write_traits_json(path: str | Path, sample: str, landrace: str, traits: dict[str, Trait],
                      landmarks: Landmarks, extra: dict) -> None:
    write_json(path, {
        "sample": sample,
        "landrace": landrace,
        "traits": {name: traits[name].to_json() for name in TRAITS},
        "landmarks_mm": {name: np.asarray(xyz, float).round(3).tolist() for name, xyz in landmarks.items()},
        **extra,
    })


def traits_table(traits_files: list[str | Path]) -> pd.DataFrame:
    """One row per sample: sample, landrace, the trait columns (units in their names), then the
    `<trait>_flags` columns (';'-joined, empty when clean), then the `<trait>_spread` columns (in
    the trait's unit: how far the automatic mode's slicings spread it; empty for picks)."""
    rows = []
    for path in traits_files:
        data = read_json(path)
        row = {"sample": data["sample"], "landrace": data["landrace"]}
        row.update({name: data["traits"][name]["value"] for name in TRAITS})
        row.update({f"{name}_flags": ";".join(data["traits"][name]["flags"]) for name in TRAITS})
        row.update({f"{name}_spread": data["traits"][name].get("spread") for name in TRAITS})
        rows.append(row)
    columns = ["sample", "landrace", *TRAITS, *(f"{name}_flags" for name in TRAITS),
               *(f"{name}_spread" for name in TRAITS)]
    return pd.DataFrame(rows, columns=columns)
