"""The stage plane and the stage frame: z along the plane's normal (grains above), z = 0 on it.

The cloud is first put in its PCA frame (centre at the centroid, axes the covariance eigenvectors),
thinned to one centroid per voxel and cleared of statistical outliers; the stage plane is then found
by RANSAC (Open3D segment_plane) and refined by least squares on its inliers, so that heights above
it are exact to well below the scanner's noise. A cloud without a plane holding a good share of its
points is refused: without the stage, neither heights nor the hidden bottoms can be placed.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import open3d as o3d

from cereal3d.errors import InputError
from cereal3d.grains.params import GrainParams


@dataclasses.dataclass(frozen=True)
class StageFrame:
    """A rigid map from scan coordinates to the stage frame: p_stage = (p_scan - origin) @ rotation.T."""

    origin: np.ndarray  # (3,) scan coordinates of the stage frame's origin, on the plane
    rotation: np.ndarray  # (3, 3) rows: the stage frame's x, y, z axes in scan coordinates
    plane_rms_mm: float  # RMS distance of the plane's inliers from it
    plane_fraction: float  # share of the thinned cloud on the plane

    def to_stage(self, points: np.ndarray) -> np.ndarray:
        return (points - self.origin) @ self.rotation.T

    def after(self, centre: np.ndarray, axes: np.ndarray) -> "StageFrame":
        """This frame (fitted in the frame p' = (p - centre) @ axes.T) as a map from p itself."""
        return dataclasses.replace(self, origin=centre + self.origin @ axes, rotation=self.rotation @ axes)


def pca_frame(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Centroid and right-handed rotation (rows: axes by decreasing variance) of a cloud."""
    centre = points.mean(axis=0)
    _, vectors = np.linalg.eigh(np.cov((points - centre).T))
    axes = vectors[:, ::-1].T.copy()
    if np.linalg.det(axes) < 0:
        axes[2] *= -1
    return centre, axes


def thin(points: np.ndarray, params: GrainParams) -> np.ndarray:
    """One centroid per voxel, then statistical outliers removed."""
    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
    cloud = cloud.voxel_down_sample(params.voxel_mm)
    cloud, _ = cloud.remove_statistical_outlier(params.outlier_neighbours, params.outlier_std)
    return np.asarray(cloud.points)


def fit_stage(points: np.ndarray, params: GrainParams, what: str) -> StageFrame:
    """The stage frame of thinned points (already in their PCA frame); refuses a cloud with no plane."""
    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
    o3d.utility.random.seed(params.seed)
    _, inliers = cloud.segment_plane(params.plane_distance_mm, 3, params.plane_iterations)
    fraction = len(inliers) / len(points)
    if fraction < params.plane_min_fraction:
        raise InputError(what, f"no stage plane: the largest plane holds {100 * fraction:.0f} % of the points "
                               f"(grains.plane_min_fraction is {100 * params.plane_min_fraction:.0f} %)",
                         "scan the grains on their stage, with the stage plate in view around them")
    on_plane = points[inliers]
    centre = on_plane.mean(axis=0)
    _, _, vt = np.linalg.svd(on_plane - centre, full_matrices=False)
    normal = vt[2]
    heights = (points - centre) @ normal
    off = np.abs(heights) > 4 * params.plane_distance_mm
    if np.sum(heights[off] > 0) < np.sum(heights[off] < 0):
        normal = -normal  # the grains stand on the side holding more of what is off the plane
    x_axis = vt[0] - (vt[0] @ normal) * normal
    x_axis /= np.linalg.norm(x_axis)
    rotation = np.stack([x_axis, np.cross(normal, x_axis), normal])
    rms = float(np.sqrt(np.mean(((on_plane - centre) @ normal) ** 2)))
    return StageFrame(origin=centre, rotation=rotation, plane_rms_mm=rms, plane_fraction=fraction)
