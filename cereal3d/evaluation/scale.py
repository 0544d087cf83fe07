"""Validation of the depth-frame scale against simulated truth (reads truth; never used by
processing).

The true mm per SfM unit is the scale of the least-squares similarity that carries the SfM camera
centres onto the true ones (truth/cameras.json, world in mm): with a few dozen cameras it is known
far more precisely than the 0.3 % the depth-frame scale is asked for.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import pycolmap

from cereal3d.evaluation.sfm import camera_centre_error, model_camera_centres, read_true_cameras


@dataclass(frozen=True)
class ScaleError:
    """The estimated scale against the truth."""

    estimated_mm_per_sfm_unit: float
    true_mm_per_sfm_unit: float
    error_rel: float  # estimated / true - 1
    ci_covers_truth: bool
    n_cameras_aligned: int

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def true_mm_per_sfm_unit(
    reconstruction: pycolmap.Reconstruction, cameras_json: Path
) -> tuple[float, int]:
    """Scale of the similarity from the SfM camera centres to the true ones; number of cameras."""
    error = camera_centre_error(
        model_camera_centres(reconstruction), read_true_cameras(cameras_json)
    )
    return error.scale_truth_per_sfm_unit, error.n_cameras


def scale_error(
    scale: dict[str, Any], reconstruction: pycolmap.Reconstruction, cameras_json: Path
) -> ScaleError:
    """Compare a scale.json summary with the truth of the capture the model came from."""
    truth, n_cameras = true_mm_per_sfm_unit(reconstruction, cameras_json)
    estimated = float(scale["mm_per_sfm_unit"])
    ci = scale["ci"]
    return ScaleError(
        estimated_mm_per_sfm_unit=estimated,
        true_mm_per_sfm_unit=truth,
        error_rel=estimated / truth - 1,
        ci_covers_truth=bool(ci["low_mm_per_sfm_unit"] <= truth <= ci["high_mm_per_sfm_unit"]),
        n_cameras_aligned=n_cameras,
    )
