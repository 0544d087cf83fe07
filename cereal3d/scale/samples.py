"""Pairs (SfM depth, sensor depth) for the sparse points seen by a registered depth frame.

For each depth-camera colour image registered in the SfM model and each sparse point observed in
it: s_i = the point's z in that camera (SfM units) and d_i = the sensor depth at the observation's
pixel (mm, bilinear over the four neighbouring pixels, all of which must be valid). A pair is kept
only when its depth is trustworthy; every rejection is counted by reason, so a sample that loses
most of its points says why:

  behind_camera       z <= 0 in the depth camera (a degenerate or mis-triangulated point)
  reprojection_error  the observation is farther than max_reprojection_error_px from the point's
                      projection (a wrong match or a poorly triangulated point)
  outside_image       the pixel's bilinear neighbourhood leaves the depth image
  invalid_depth       a bilinear neighbour has no depth (0)
  near_invalid_depth  too many pixels around it have no depth (the sensor drops returns at edges)
  depth_edge          the local depth gradient is steep: a silhouette, or a flying pixel with a
                      depth between foreground and background

COLMAP's pixel convention: (0, 0) is the top-left corner of the top-left pixel, whose centre is
(0.5, 0.5); so pixel (u, v) sits at array position (u - 0.5, v - 0.5).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import pycolmap

from cereal3d.errors import InputError

REJECTION_REASONS = (
    "behind_camera",
    "reprojection_error",
    "outside_image",
    "invalid_depth",
    "near_invalid_depth",
    "depth_edge",
)


@dataclass(frozen=True)
class SampleSettings:
    """Which (SfM, sensor) depth pairs to trust (built from config `scale`)."""

    max_reprojection_error_px: float
    edge_window_px: int  # half-size of the window around a pixel tested for edges and holes
    max_depth_step_rel: float  # largest step between adjacent pixels, relative to the depth
    max_invalid_fraction: float  # largest share of pixels without depth in that window

    @classmethod
    def from_config(cls, cfg: Mapping[str, Any]) -> SampleSettings:
        return cls(
            max_reprojection_error_px=float(cfg["max_reprojection_error_px"]),
            edge_window_px=int(cfg["edge_window_px"]),
            max_depth_step_rel=float(cfg["max_depth_step_rel"]),
            max_invalid_fraction=float(cfg["max_invalid_fraction"]),
        )


@dataclass(frozen=True, eq=False)
class DepthFramePoints:
    """The kept depth pairs of one depth frame and the count of pairs rejected by reason."""

    frame: str
    image_name: str
    depth_path: str
    n_observed: int
    sfm_depth: np.ndarray  # s_i, SfM units
    sensor_depth_mm: np.ndarray  # d_i, mm
    pixel_xy: np.ndarray  # (n, 2) observation pixels (COLMAP convention), for plots
    rejected: Mapping[str, int]

    @property
    def sfm_units_per_mm(self) -> np.ndarray:
        """The ratios k_i = s_i / d_i."""
        return self.sfm_depth / self.sensor_depth_mm


def read_depth_mm(path: str | Path, width: int, height: int, sample: str) -> np.ndarray:
    """The depth PNG as float mm (0 = invalid), checked against its colour frame's size."""
    depth = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    what = f"sample {sample}: {path}"
    if depth is None:
        raise InputError(what, "cannot be read as an image", "re-export the depth frame as PNG")
    if depth.dtype != np.uint16 or depth.ndim != 2:
        raise InputError(
            what,
            f"depth must be a single-channel uint16 PNG in mm, this is {depth.dtype} with shape "
            f"{depth.shape}",
            "export the raw depth (uint16, mm) from the Azure Kinect SDK",
        )
    if depth.shape != (height, width):
        raise InputError(
            what,
            f"depth is {depth.shape[1]}x{depth.shape[0]} but its colour frame is {width}x{height} "
            "(depth not aligned to colour)",
            "export depth with 'transformed depth' (aligned to the colour camera)",
        )
    if not depth.any():
        raise InputError(
            what,
            "every pixel of the depth frame is invalid (0)",
            "re-capture it with the scene within the sensor's working range "
            "(Azure Kinect NFOV: 0.5-3.9 m)",
        )
    return depth.astype(np.float64)


@dataclass(frozen=True, eq=False)
class _Bilinear:
    value: np.ndarray  # bilinear depth (meaningful where valid)
    corner: np.ndarray  # (n, 2) array column, row of the top-left neighbour (clipped into image)
    inside: np.ndarray  # all four neighbours inside the image
    valid: np.ndarray  # ... and all four have a depth


def _bilinear(depth: np.ndarray, xy: np.ndarray) -> _Bilinear:
    """Bilinear depth at array positions xy (columns, rows)."""
    height, width = depth.shape
    corner = np.floor(xy).astype(np.int64)
    inside = (corner[:, 0] >= 0) & (corner[:, 1] >= 0)
    inside &= (corner[:, 0] + 1 < width) & (corner[:, 1] + 1 < height)
    cx = np.clip(corner[:, 0], 0, width - 2)
    cy = np.clip(corner[:, 1], 0, height - 2)
    fx, fy = xy[:, 0] - cx, xy[:, 1] - cy
    d00, d01 = depth[cy, cx], depth[cy, cx + 1]
    d10, d11 = depth[cy + 1, cx], depth[cy + 1, cx + 1]
    valid = (d00 > 0) & (d01 > 0) & (d10 > 0) & (d11 > 0)
    value = (1 - fy) * ((1 - fx) * d00 + fx * d01) + fy * ((1 - fx) * d10 + fx * d11)
    return _Bilinear(value, np.stack([cx, cy], axis=1), inside, inside & valid)


def _window_stats(
    depth: np.ndarray, corner: np.ndarray, radius: int
) -> tuple[np.ndarray, np.ndarray]:
    """Per point: largest step between adjacent valid pixels and the share of invalid pixels,
    over the window spanning `radius` pixels beyond its four bilinear neighbours."""
    padded = np.pad(depth, radius + 1)
    offsets = np.arange(-radius, radius + 2)
    rows = corner[:, 1, None, None] + offsets[None, :, None] + radius + 1
    cols = corner[:, 0, None, None] + offsets[None, None, :] + radius + 1
    patch = padded[rows, cols]  # (n, w, w)
    valid = patch > 0
    step_x = np.where(valid[:, :, 1:] & valid[:, :, :-1], np.abs(np.diff(patch, axis=2)), 0.0)
    step_y = np.where(valid[:, 1:, :] & valid[:, :-1, :], np.abs(np.diff(patch, axis=1)), 0.0)
    max_step = np.maximum(step_x.max(axis=(1, 2)), step_y.max(axis=(1, 2)))
    return max_step, 1.0 - valid.mean(axis=(1, 2))


def _observations(
    image: pycolmap.Image, reconstruction: pycolmap.Reconstruction
) -> tuple[np.ndarray, np.ndarray]:
    """World positions (n, 3) and observed pixels (n, 2) of the sparse points the image sees."""
    points2d = [p for p in image.points2D if p.has_point3D()]
    xyz = np.array([reconstruction.points3D[p.point3D_id].xyz for p in points2d]).reshape(-1, 3)
    xy = np.array([p.xy for p in points2d]).reshape(-1, 2)
    return xyz, xy


def frame_points(
    reconstruction: pycolmap.Reconstruction,
    image: pycolmap.Image,
    depth_mm: np.ndarray,
    frame: Mapping[str, Any],
    settings: SampleSettings,
) -> DepthFramePoints:
    """The trusted (s_i, d_i) pairs of one registered depth frame, rejections counted by reason."""
    xyz, observed = _observations(image, reconstruction)
    cam = np.asarray(image.cam_from_world().matrix())
    in_camera = xyz @ cam[:, :3].T + cam[:, 3]
    z = in_camera[:, 2]
    projected = image.camera.img_from_cam(in_camera, check_cheirality=False)
    reprojection_px = np.linalg.norm(projected - observed, axis=1)
    sample = _bilinear(depth_mm, observed - 0.5)
    max_step, invalid_share = _window_stats(depth_mm, sample.corner, settings.edge_window_px)

    reasons = {
        "behind_camera": z <= 0,
        "reprojection_error": ~(reprojection_px <= settings.max_reprojection_error_px),
        "outside_image": ~sample.inside,
        "invalid_depth": ~sample.valid,
        "near_invalid_depth": invalid_share > settings.max_invalid_fraction,
        "depth_edge": max_step > settings.max_depth_step_rel * sample.value,
    }
    kept = np.ones(len(z), bool)
    rejected = {}
    for reason in REJECTION_REASONS:  # each pair counted once, under its first failing test
        hit = kept & reasons[reason]
        rejected[reason] = int(hit.sum())
        kept &= ~hit
    return DepthFramePoints(
        frame=frame["frame"],
        image_name=frame["image_name"],
        depth_path=str(frame["depth"]),
        n_observed=len(z),
        sfm_depth=z[kept],
        sensor_depth_mm=sample.value[kept],
        pixel_xy=observed[kept],
        rejected=rejected,
    )


def collect_depth_points(
    reconstruction: pycolmap.Reconstruction,
    depth_frames: Sequence[Mapping[str, Any]],
    settings: SampleSettings,
    sample: str,
) -> tuple[list[DepthFramePoints], list[str]]:
    """Depth pairs of every registered depth frame, and the frames that were not registered.

    `depth_frames` are the manifest's entries ({"frame", "image_name", "depth", ...}). Raises
    InputError, naming the sample and files, when no depth frame was registered by the SfM.
    """
    collected, unregistered = [], []
    for frame in depth_frames:
        image = reconstruction.find_image_with_name(frame["image_name"])
        if image is None or not image.has_pose:
            unregistered.append(frame["image_name"])
            continue
        camera = image.camera
        depth_mm = read_depth_mm(frame["depth"], camera.width, camera.height, sample)
        collected.append(frame_points(reconstruction, image, depth_mm, frame, settings))
    if not collected:
        names = ", ".join(unregistered) or "none listed in the ingest manifest"
        raise InputError(
            f"sample {sample}",
            f"no depth-camera colour frame is registered in the SfM model (depth frames: {names}), "
            "so there is no physical scale",
            "capture the depth frame from where the phone also filmed, with the marker wall in "
            "view, so that its colour image matches the phone images",
        )
    return collected, unregistered
