"""Geometric consistency across views, and fusion of the depth maps into one coloured cloud.

A depth-map pixel is kept only when at least `min_consistent_views` of its source views agree:
its 3D point, projected into the source view, lands where the source's own depth is within
`max_relative_depth` of the point's depth there, and the source's 3D point at that pixel projects
back to within `max_reprojection_px` of the reference pixel (a forward-backward check, as in
COLMAP's fusion and in ACMM's geometric filter). Errors that depend on the viewpoint -- the band of
foreground fattening along a stem's silhouette, mismatches on repeated texture -- fail it. Kept
points are averaged with their consistent partners, then merged on a voxel grid whose cell is
`voxel_px` pixels of the views' median footprint, so overlapping views do not stack duplicates.
Before that, two guards for thin stems: the `edge_erosion_px` band on the near side of every depth
jump is dropped (window matching fattens the nearer surface there, and nearby views fatten it
alike, so consistency alone keeps it), and where several views see a place only the points of the
finest views (pixel footprint within `max_footprint_ratio` of the finest) are kept; a view counts
as seeing a place only with `footprint_min_points` points there, so a close-up that caught a few
points of a stem does not erase the distant views that reconstructed it.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import cv2
import numpy as np

from cereal3d.dense.planesweep import DepthMap
from cereal3d.dense.views import View
from cereal3d.grid import occupied_cells


@dataclass(frozen=True)
class FusionParams:
    min_consistent_views: int
    max_relative_depth: float
    max_reprojection_px: float
    voxel_px: float
    edge_erosion_px: int
    edge_depth_jump: float
    max_footprint_ratio: float
    footprint_cell_px: float
    footprint_min_points: int


@dataclass(frozen=True)
class DenseCloud:
    """Points in SfM units with colours (uint8 RGB) and unit normals facing the cameras."""

    xyz: np.ndarray
    rgb: np.ndarray
    normals: np.ndarray

    def __len__(self) -> int:
        return len(self.xyz)


@dataclass(frozen=True)
class ViewPoints:
    """The consistent points of one view, before merging across views."""

    xyz: np.ndarray
    rgb: np.ndarray
    normals: np.ndarray
    footprint: np.ndarray  # size of the pixel on the surface, SfM units


def depth_normals(view: View, depth: np.ndarray) -> np.ndarray:
    """Unit normals (H x W x 3, world) from the depth map's point map, facing the camera; zero
    where a neighbour is missing."""
    v, u = np.mgrid[0 : view.height, 0 : view.width]
    uv = np.column_stack([u.ravel(), v.ravel()]).astype(np.float64)
    points = view.backproject(uv, depth.ravel().astype(np.float64)).reshape(view.height, view.width, 3)
    du = np.zeros_like(points)
    dv = np.zeros_like(points)
    du[:, 1:-1] = points[:, 2:] - points[:, :-2]
    dv[1:-1] = points[2:] - points[:-2]
    valid = depth > 0
    ok = np.zeros_like(valid)
    ok[1:-1, 1:-1] = (
        valid[1:-1, 1:-1] & valid[1:-1, 2:] & valid[1:-1, :-2] & valid[2:, 1:-1] & valid[:-2, 1:-1]
    )
    normals = np.cross(du, dv)
    norm = np.linalg.norm(normals, axis=-1, keepdims=True)
    normals = np.where(ok[..., None] & (norm > 0), normals / np.maximum(norm, 1e-30), 0.0)
    towards = view.center - points
    flip = np.sum(normals * towards, axis=-1) < 0
    normals[flip] *= -1
    return normals


def foreground_edges(depth: np.ndarray, radius_px: int, jump: float) -> np.ndarray:
    """Pixels within `radius_px` of a farther surface (relative depth jump > `jump`): the band
    where a window-based match fattens the nearer surface, so it is dropped."""
    if radius_px <= 0:
        return np.zeros(depth.shape, bool)
    farthest = cv2.dilate(depth, np.ones((2 * radius_px + 1, 2 * radius_px + 1), np.uint8))
    return (depth > 0) & (farthest > depth * (1 + jump))


def consistent_points(
    index: int, views: list[View], depth_maps: Mapping[int, DepthMap], partners: list[int],
    p: FusionParams,
) -> ViewPoints:
    """The points of view `index` that pass the geometric consistency check, averaged with the
    partners' points that agree with them (`depth_maps`: by view index, for `index` and every
    partner)."""
    view, depth = views[index], depth_maps[index].depth
    rows, cols = np.nonzero((depth > 0) & ~foreground_edges(depth, p.edge_erosion_px, p.edge_depth_jump))
    uv = np.column_stack([cols, rows]).astype(np.float64)
    z = depth[rows, cols].astype(np.float64)
    xyz = view.backproject(uv, z)
    total = xyz.copy()
    count = np.zeros(len(z), np.int32)
    for j in partners:
        other, other_depth = views[j], depth_maps[j].depth
        uv_j, z_j = other.project(xyz)
        pix = np.round(uv_j).astype(np.int64)
        inside = (
            (z_j > 0) & (pix[:, 0] >= 0) & (pix[:, 0] < other.width)
            & (pix[:, 1] >= 0) & (pix[:, 1] < other.height)
        )
        d_j = np.zeros(len(z))
        d_j[inside] = other_depth[pix[inside, 1], pix[inside, 0]]
        agree = inside & (d_j > 0) & (np.abs(z_j - d_j) <= p.max_relative_depth * d_j)
        back = other.backproject(pix[agree].astype(np.float64), d_j[agree])  # its measured point
        uv_back, _ = view.project(back)
        close = np.linalg.norm(uv_back - uv[agree], axis=1) <= p.max_reprojection_px
        ids = np.nonzero(agree)[0][close]
        total[ids] += back[close]
        count[ids] += 1
    keep = count >= p.min_consistent_views
    normals = depth_normals(view, depth)[rows[keep], cols[keep]]
    return ViewPoints(
        xyz=total[keep] / (1 + count[keep, None]),
        rgb=view.image_rgb[rows[keep], cols[keep]],
        normals=normals,
        footprint=z[keep] / view.K[0, 0],
    )


def finest_points(xyz: np.ndarray, footprint: np.ndarray, view: np.ndarray, cell: float, max_ratio: float,
                  min_points: int) -> np.ndarray:
    """Mask of the points whose pixel footprint is within `max_ratio` of the finest footprint in
    their cell: where close-ups see a stem, the coarser (and fatter) points of distant views are
    dropped; where only distant views see the wall, they stay.

    Only a view (`view`: its index, per point) with at least `min_points` points in a cell sets
    that cell's finest footprint: a close-up that caught a stray few points of a stem, which
    distant views reconstructed well, would otherwise drop the stem there.
    """
    inverse = occupied_cells(xyz, cell).inverse
    _, in_group, group_count = np.unique(inverse * (int(view.max()) + 1) + view, return_inverse=True,
                                         return_counts=True)
    sees = group_count[in_group.ravel()] >= min_points
    finest = np.full(inverse.max() + 1, np.inf)
    np.minimum.at(finest, inverse[sees], footprint[sees])
    return footprint <= max_ratio * finest[inverse]


def merge_on_voxels(parts: list[ViewPoints], p: FusionParams) -> DenseCloud:
    """Keep the finest points per region, then average the points of all views per voxel
    (cell = voxel_px x median pixel footprint); the output is sorted by voxel, so it does not
    depend on the order work was done in."""
    xyz = np.concatenate([q.xyz for q in parts]) if parts else np.zeros((0, 3))
    if len(xyz) == 0:
        return DenseCloud(np.zeros((0, 3)), np.zeros((0, 3), np.uint8), np.zeros((0, 3)))
    rgb = np.concatenate([q.rgb for q in parts]).astype(np.float64)
    normals = np.concatenate([q.normals for q in parts])
    footprint = np.concatenate([q.footprint for q in parts])
    view = np.concatenate([np.full(len(q.xyz), i) for i, q in enumerate(parts)])
    median = float(np.median(footprint))
    keep = finest_points(xyz, footprint, view, p.footprint_cell_px * median, p.max_footprint_ratio,
                         p.footprint_min_points)
    xyz, rgb, normals = xyz[keep], rgb[keep], normals[keep]
    voxels = occupied_cells(xyz, p.voxel_px * median)

    def mean(values: np.ndarray) -> np.ndarray:
        sums = [np.bincount(voxels.inverse, column, len(voxels)) for column in values.T]
        return np.column_stack(sums) / voxels.counts[:, None]

    merged_normals = mean(normals)
    norm = np.linalg.norm(merged_normals, axis=1, keepdims=True)
    merged_normals = np.where(norm > 0, merged_normals / np.maximum(norm, 1e-30), 0.0)
    return DenseCloud(mean(xyz), np.round(mean(rgb)).astype(np.uint8), merged_normals)
