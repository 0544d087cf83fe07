"""Validation of a structure-from-motion model against simulated truth (reads truth; never used
by processing).

An SfM model is only defined up to a similarity (rotation, translation, scale), so its camera
centres are aligned to the true ones with the least-squares similarity (Umeyama) and the residuals
are compared with the capture radius: the mean distance of the true camera centres from the point
the cameras look at (the point nearest all their optical axes, i.e. the orbit centre).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pycolmap

from cereal3d.io import read_json


@dataclass(frozen=True)
class CameraCentreError:
    """Residuals of SfM camera centres after the best similarity onto the truth (truth units, mm)."""

    n_cameras: int
    rms_residual_mm: float
    max_residual_mm: float
    capture_radius_mm: float
    rms_fraction_of_radius: float
    max_fraction_of_radius: float
    scale_truth_per_sfm_unit: float

    def to_dict(self) -> dict[str, Any]:
        return self.__dict__.copy()


def similarity_transform(
    source: np.ndarray, target: np.ndarray
) -> tuple[float, np.ndarray, np.ndarray]:
    """Scale s, rotation R and translation t minimising |s R source + t - target|² (Umeyama 1991)."""
    mu_s, mu_t = source.mean(axis=0), target.mean(axis=0)
    a, b = source - mu_s, target - mu_t
    u, singular, vt = np.linalg.svd(b.T @ a / len(source))
    d = np.diag([1.0, 1.0, np.sign(np.linalg.det(u @ vt))])
    rotation = u @ d @ vt
    scale = float(np.trace(np.diag(singular) @ d) / (a**2).sum(axis=1).mean())
    return scale, rotation, mu_t - scale * rotation @ mu_s


@dataclass(frozen=True)
class TrueCameras:
    """Camera centres (mm) and optical axes (unit vectors) from truth/cameras.json, by image name."""

    centres: dict[str, np.ndarray]
    axes: dict[str, np.ndarray]

    @property
    def capture_radius_mm(self) -> float:
        """Mean distance of the centres from the point nearest all optical axes (least squares)."""
        names = sorted(self.centres)
        normal_sum, rhs = np.zeros((3, 3)), np.zeros(3)
        for name in names:
            projector = np.eye(3) - np.outer(self.axes[name], self.axes[name])
            normal_sum += projector
            rhs += projector @ self.centres[name]
        looked_at = np.linalg.solve(normal_sum, rhs)
        return float(np.mean([np.linalg.norm(self.centres[n] - looked_at) for n in names]))


def read_true_cameras(cameras_json: Path) -> TrueCameras:
    """Centres -Rᵀt and axes (third row of R) of the cameras in truth/cameras.json."""
    cameras = read_json(cameras_json)
    rotations = {name: np.asarray(cam["R"], float) for name, cam in cameras.items()}
    return TrueCameras(
        centres={n: -rotations[n].T @ np.asarray(c["t"], float) for n, c in cameras.items()},
        axes={n: rotations[n][2] / np.linalg.norm(rotations[n][2]) for n in cameras},
    )


def model_camera_centres(reconstruction: pycolmap.Reconstruction) -> dict[str, np.ndarray]:
    return {
        reconstruction.images[i].name: np.asarray(reconstruction.images[i].projection_center())
        for i in reconstruction.reg_image_ids()
    }


def camera_centre_error(
    model: dict[str, np.ndarray], true_cameras: TrueCameras
) -> CameraCentreError:
    """Align the model's centres to the truth's (common names) and measure what is left."""
    truth = true_cameras.centres
    names = sorted(set(model) & set(truth))
    if len(names) < 3:
        raise ValueError(f"only {len(names)} cameras in common with the truth; need 3")
    source = np.stack([model[n] for n in names])
    target = np.stack([truth[n] for n in names])
    scale, rotation, translation = similarity_transform(source, target)
    residuals = np.linalg.norm(source @ rotation.T * scale + translation - target, axis=1)
    radius = true_cameras.capture_radius_mm
    rms = float(np.sqrt(np.mean(residuals**2)))
    return CameraCentreError(
        n_cameras=len(names),
        rms_residual_mm=rms,
        max_residual_mm=float(residuals.max()),
        capture_radius_mm=radius,
        rms_fraction_of_radius=rms / radius,
        max_fraction_of_radius=float(residuals.max()) / radius,
        scale_truth_per_sfm_unit=scale,
    )
