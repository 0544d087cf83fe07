"""Pinhole cameras in COLMAP's convention, so that true poses compare directly with SfM models.

x_cam = R @ x_world + t; the camera looks along +z, x to the right and y down in the image; the world
is in mm. Pixel (u, v) = (0, 0) is the top-left corner of the top-left pixel, so the centre of that
pixel is (0.5, 0.5), as in COLMAP.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

#: Diagonal of the 36 x 24 mm film frame: "35 mm-equivalent" focal lengths refer to it (CIPA DC-004).
FILM_DIAGONAL_MM = float(np.hypot(36.0, 24.0))


@dataclass(frozen=True, eq=False)
class PinholeCamera:
    """A calibrated pinhole camera and its pose (COLMAP PINHOLE model, world units mm)."""

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float
    R: np.ndarray
    t: np.ndarray

    @property
    def K(self) -> np.ndarray:
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    @property
    def centre(self) -> np.ndarray:
        """The projection centre in world coordinates (mm)."""
        return -self.R.T @ self.t

    @property
    def forward(self) -> np.ndarray:
        """The optical axis as a world direction."""
        return self.R[2]

    def to_camera(self, points_world: np.ndarray) -> np.ndarray:
        return np.asarray(points_world, float) @ self.R.T + self.t

    def project(self, points_world: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Pixel coordinates (N x 2) and z-depth (N, mm) of world points; z <= 0 is behind the camera."""
        cam = self.to_camera(np.atleast_2d(points_world))
        z = cam[:, 2]
        with np.errstate(divide="ignore", invalid="ignore"):
            uv = np.stack(
                [self.fx * cam[:, 0] / z + self.cx, self.fy * cam[:, 1] / z + self.cy], axis=1
            )
        return uv, z

    def ray_directions(self, pixels: np.ndarray) -> np.ndarray:
        """World directions of the rays through pixels (N x 2), scaled to unit z in the camera.

        A ray hit at parameter t along such a direction lies at z-depth t, which is what depth
        sensors report.
        """
        pixels = np.asarray(pixels, np.float32)
        R = np.asarray(self.R, np.float32)
        x = (pixels[:, 0:1] - np.float32(self.cx)) / np.float32(self.fx)
        y = (pixels[:, 1:2] - np.float32(self.cy)) / np.float32(self.fy)
        return x * R[0] + y * R[1] + R[2]  # R^T (x, y, 1), in float32 to keep renders fast

    def with_size(self, width: int, height: int) -> PinholeCamera:
        """The same lens and pose at another resolution (intrinsics scaled)."""
        sx, sy = width / self.width, height / self.height
        return PinholeCamera(
            width, height, self.fx * sx, self.fy * sy, self.cx * sx, self.cy * sy, self.R, self.t
        )

    def to_dict(self) -> dict[str, Any]:
        """The cameras.json entry: intrinsics, R (3x3 world->camera) and t (3)."""
        return {
            "width": int(self.width),
            "height": int(self.height),
            "fx": float(self.fx),
            "fy": float(self.fy),
            "cx": float(self.cx),
            "cy": float(self.cy),
            "R": np.asarray(self.R, float).tolist(),
            "t": np.asarray(self.t, float).tolist(),
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> PinholeCamera:
        return cls(
            int(data["width"]),
            int(data["height"]),
            float(data["fx"]),
            float(data["fy"]),
            float(data["cx"]),
            float(data["cy"]),
            np.asarray(data["R"], float),
            np.asarray(data["t"], float),
        )


def rotation_look_at(centre: np.ndarray, target: np.ndarray, up: np.ndarray) -> np.ndarray:
    """World->camera rotation of a camera at `centre` looking at `target`, with `up` up in the image."""
    forward = np.asarray(target, float) - np.asarray(centre, float)
    forward /= np.linalg.norm(forward)
    right = np.cross(forward, np.asarray(up, float))
    norm = np.linalg.norm(right)
    if norm < 1e-9:
        raise ValueError("look_at: the up vector is parallel to the viewing direction")
    right /= norm
    down = np.cross(forward, right)
    return np.stack([right, down, forward])


def look_at(
    centre: np.ndarray,
    target: np.ndarray,
    width: int,
    height: int,
    fx: float,
    fy: float | None = None,
    cx: float | None = None,
    cy: float | None = None,
    up: np.ndarray = (0.0, 0.0, 1.0),
) -> PinholeCamera:
    """A camera at `centre` (mm) looking at `target`; principal point at the image centre by default."""
    R = rotation_look_at(
        np.asarray(centre, float), np.asarray(target, float), np.asarray(up, float)
    )
    t = -R @ np.asarray(centre, float)
    return PinholeCamera(
        int(width),
        int(height),
        float(fx),
        float(fy if fy is not None else fx),
        float(cx if cx is not None else width / 2.0),
        float(cy if cy is not None else height / 2.0),
        R,
        t,
    )


def focal_px_from_35mm(width: int, height: int, focal_length_35mm: float) -> float:
    """Focal length in pixels of a lens with the given 35 mm-equivalent focal length (diagonal rule)."""
    return float(focal_length_35mm / FILM_DIAGONAL_MM * np.hypot(width, height))
