"""Views for multi-view stereo: undistorted pinhole images with poses, read from a COLMAP model.

Every view is brought to a pinhole camera (distortion removed through the camera model's own
projection, so any COLMAP model works) and optionally downscaled, because plane-sweep homographies
only hold for pinhole cameras. Intrinsics are stored in array-index convention (the centre of pixel
(0, 0) is at (0, 0)), while COLMAP puts it at (0.5, 0.5); converting once here keeps every
homography and projection in the stereo code free of half-pixel offsets.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
import pycolmap

from cereal3d.errors import InputError


@dataclass(frozen=True)
class View:
    """One undistorted image with its pose: x_cam = R @ x_world + t, pixel = K @ x_cam."""

    name: str
    K: np.ndarray  # 3x3, array-index convention
    R: np.ndarray  # 3x3 world -> camera
    t: np.ndarray  # 3
    image_rgb: np.ndarray  # H x W x 3 uint8
    point3D_ids: frozenset[int]

    @property
    def height(self) -> int:
        return self.image_rgb.shape[0]

    @property
    def width(self) -> int:
        return self.image_rgb.shape[1]

    @property
    def megapixels(self) -> float:
        return self.width * self.height / 1e6

    @property
    def center(self) -> np.ndarray:
        return -self.R.T @ self.t

    def gray(self) -> np.ndarray:
        """Luminance in [0, 1] as float32, the signal that NCC compares."""
        return cv2.cvtColor(self.image_rgb, cv2.COLOR_RGB2GRAY).astype(np.float32) / 255.0

    def to_camera(self, points_world: np.ndarray) -> np.ndarray:
        return points_world @ self.R.T + self.t

    def project(self, points_world: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Pixel coordinates (N x 2, array-index convention) and depths (N) of world points."""
        cam = self.to_camera(points_world)
        depth = cam[:, 2]
        with np.errstate(divide="ignore", invalid="ignore"):
            uv = (cam[:, :2] / depth[:, None]) * np.diag(self.K)[:2] + self.K[:2, 2]
        return uv, depth

    def backproject(self, uv: np.ndarray, depth: np.ndarray) -> np.ndarray:
        """World points of pixels `uv` (N x 2) at camera depths `depth` (N)."""
        xy = (uv - self.K[:2, 2]) / np.diag(self.K)[:2]
        cam = np.column_stack([xy * depth[:, None], depth])
        return (cam - self.t) @ self.R


def pinhole_from_colmap(camera: pycolmap.Camera, scale: float) -> np.ndarray:
    """Array-index pinhole K for `camera` resized by `scale` (COLMAP pixel centres at +0.5)."""
    fx, fy = camera.focal_length_x, camera.focal_length_y
    cx, cy = camera.principal_point_x, camera.principal_point_y
    return np.array(
        [[fx * scale, 0.0, cx * scale - 0.5], [0.0, fy * scale, cy * scale - 0.5], [0, 0, 1.0]]
    )


def undistortion_map(camera: pycolmap.Camera) -> np.ndarray | None:
    """Per pixel of the pinhole camera with the same focal length and principal point, where to
    sample the distorted image (H x W x 2, float32); None for a camera without distortion. It
    depends on the camera only, so images that share a camera share it."""
    if camera.model.name in ("SIMPLE_PINHOLE", "PINHOLE"):
        return None
    K = pinhole_from_colmap(camera, 1.0)
    v, u = np.mgrid[0 : camera.height, 0 : camera.width].astype(np.float64)
    rays = np.column_stack(
        [(u.ravel() - K[0, 2]) / K[0, 0], (v.ravel() - K[1, 2]) / K[1, 1], np.ones(u.size)]
    )
    distorted = camera.img_from_cam(rays, check_cheirality=False) - 0.5
    return distorted.reshape(camera.height, camera.width, 2).astype(np.float32)


def undistort(image: np.ndarray, map_xy: np.ndarray | None) -> np.ndarray:
    """Resample `image` onto its pinhole camera by its `undistortion_map`."""
    if map_xy is None:
        return image
    return cv2.remap(image, map_xy[..., 0], map_xy[..., 1], cv2.INTER_LINEAR, cv2.BORDER_REPLICATE)


def load_views(
    reconstruction: pycolmap.Reconstruction, image_dir: str | Path, max_image_size_px: int
) -> list[View]:
    """All registered images of `reconstruction` as undistorted views, long side at most
    `max_image_size_px` (0 keeps the full size), sorted by image name for reproducible output."""
    image_dir = Path(image_dir)
    views = []
    maps: dict[int, np.ndarray | None] = {}
    for image in sorted(reconstruction.images.values(), key=lambda im: im.name):
        if not image.has_pose:
            continue
        path = image_dir / image.name
        bgr = cv2.imread(str(path), cv2.IMREAD_COLOR)
        if bgr is None:
            raise InputError(
                str(path),
                f"image '{image.name}' of the SfM model cannot be read",
                "check that the staging folder given to the dense rule is the one SfM used",
            )
        camera = reconstruction.cameras[image.camera_id]
        if bgr.shape[:2] != (camera.height, camera.width):
            raise InputError(
                str(path),
                f"image is {bgr.shape[1]}x{bgr.shape[0]} but its SfM camera is "
                f"{camera.width}x{camera.height}",
                "rerun SfM on the current images",
            )
        if image.camera_id not in maps:
            maps[image.camera_id] = undistortion_map(camera)
        rgb = undistort(cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB), maps[image.camera_id])
        scale = 1.0
        long_side = max(camera.width, camera.height)
        if max_image_size_px and long_side > max_image_size_px:
            scale = max_image_size_px / long_side
            size = (round(camera.width * scale), round(camera.height * scale))
            rgb = cv2.resize(rgb, size, interpolation=cv2.INTER_AREA)
            scale = size[0] / camera.width
        pose = image.cam_from_world()
        ids = frozenset(int(p.point3D_id) for p in image.points2D if p.has_point3D())
        views.append(
            View(
                name=image.name,
                K=pinhole_from_colmap(camera, scale),
                R=np.asarray(pose.rotation.matrix()),
                t=np.asarray(pose.translation),
                image_rgb=rgb,
                point3D_ids=ids,
            )
        )
    return views


def sparse_points(reconstruction: pycolmap.Reconstruction) -> tuple[np.ndarray, np.ndarray]:
    """Ids (N) and positions (N x 3) of the sparse points, in id order."""
    ids = np.array(sorted(reconstruction.points3D), dtype=np.int64)
    xyz = np.array([reconstruction.points3D[i].xyz for i in ids]).reshape(-1, 3)
    return ids, xyz
