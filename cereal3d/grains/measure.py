"""One scan from points to a table: stage frame, clusters, layout positions, completed surfaces, traits.

Every position of the layout gets one row. A position is flagged, with its traits left empty, when
no grain stands there (missing), when what stands there is too small, too tall or too wide to be a
grain (not_a_grain), or when the grain reaches the edge of the scan (cut_by_edge: part of it was
not scanned). Grains split from a touching group (split_from_touching; one pushed up to a pitch
off its position, against its neighbour, takes the free position beside the pair: displaced), a surface seen over less
than `min_coverage` of its visible part (low_coverage) and a bottom placed without the fixture
depth (bottom_extrapolated) keep their traits and are flagged. Objects matching no position are
counted in the QC (extra_objects), never renumbered into a free position.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd
from scipy.spatial import cKDTree

from cereal3d.grains.clusters import Cluster, find_clusters
from cereal3d.grains.complete import GrainSurface, complete_grain
from cereal3d.grains.match import LayoutMatch, assign_displaced, match_layout
from cereal3d.grains.params import GrainParams
from cereal3d.grains.plane import fit_stage, pca_frame, thin
from cereal3d.grains.traits import TRAIT_COLUMNS, traits_from_mesh

ID_COLUMNS = ("scan", "position", "row", "column")


@dataclasses.dataclass(frozen=True)
class ScanResult:
    """A scan's traits (one row per layout position), a label per input point and its QC."""

    traits: pd.DataFrame  # scan, position, row, column, the 25 trait columns, n_points, flags
    point_labels: np.ndarray  # per input point: 0 = not a grain, else its layout position
    stage_points: np.ndarray  # the thinned cloud in the stage frame (for figures)
    stage_labels: np.ndarray  # ... and its labels
    match: LayoutMatch
    surfaces: dict[int, GrainSurface]
    qc: dict


def measure_scan(points: np.ndarray, layout: pd.DataFrame, params: GrainParams, scan: str,
                 fixture_depth_mm: float | None = None) -> ScanResult:
    """Measure every grain of one scan (points in mm; layout: position, row, column, x_mm, y_mm)."""
    what = f"scan {scan}"
    centre, axes = pca_frame(points)
    thinned = thin((points - centre) @ axes.T, params)
    frame = fit_stage(thinned, params, what).after(centre, axes)
    stage = (thinned @ axes + centre - frame.origin) @ frame.rotation.T
    clusters = find_clusters(stage, params)
    centres = np.array([c.centre_xy_mm for c in clusters]).reshape(-1, 2)
    match = match_layout(centres, layout, params.match_tolerance_mm, what)
    islands = np.array([c.island for c in clusters], dtype=int)
    position_of, displaced = assign_displaced(centres, islands, match, layout, params.match_tolerance_mm)
    stage_labels = np.zeros(len(stage), dtype=int)
    rows, surfaces = [], {}
    by_position = {int(p): i for i, p in enumerate(position_of) if p > 0}
    low, high = stage[:, :2].min(axis=0), stage[:, :2].max(axis=0)
    for site in layout.itertuples(index=False):
        row = {"scan": scan, "position": int(site.position), "row": int(site.row), "column": int(site.column)}
        flags: list[str] = []
        traits = dict.fromkeys(TRAIT_COLUMNS, np.nan)
        n_points = 0
        if site.position not in by_position:
            flags.append("missing")
        else:
            cluster = clusters[by_position[site.position]]
            stage_labels[cluster.index] = site.position
            grain = stage[cluster.index]
            n_points = len(grain)
            flags += _cluster_flags(cluster, grain, low, high, params)
            if displaced[by_position[site.position]]:
                flags.append("displaced")
            if not {"not_a_grain", "cut_by_edge"} & set(flags):
                surface = complete_grain(grain, cluster.support_mm, fixture_depth_mm, params)
                surfaces[int(site.position)] = surface
                traits = traits_from_mesh(surface.vertices_mm, surface.triangles)
                if surface.coverage < params.min_coverage:
                    flags.append("low_coverage")
                if surface.bottom_extrapolated:
                    flags.append("bottom_extrapolated")
        rows.append({**row, **traits, "n_points": n_points, "flags": ";".join(flags)})
    extra = [c for c, p in zip(clusters, position_of) if p == 0]
    qc = {"n_points": len(points), "n_thinned": len(stage), "plane_rms_mm": frame.plane_rms_mm,
          "plane_fraction": frame.plane_fraction, "n_clusters": len(clusters),
          "n_missing": sum("missing" in r["flags"].split(";") for r in rows),
          "extra_objects": [_describe_extra(c, match, layout) for c in extra],
          "layout_rotation_deg": match.rotation_deg, "layout_mirrored": match.mirrored,
          "layout_residual_mm": float(np.nanmax(match.residual_mm)) if by_position else None}
    labels = label_points(frame.to_stage(points), stage, stage_labels, params)
    return ScanResult(pd.DataFrame(rows), labels, stage, stage_labels, match, surfaces, qc)


def _describe_extra(cluster: Cluster, match: LayoutMatch, layout: pd.DataFrame) -> dict:
    """Where an object matching no position stands: its nearest position and how far from it."""
    distance = np.linalg.norm(match.sites_xy_mm - cluster.centre_xy_mm, axis=1)
    return {"nearest_position": int(layout["position"].iloc[int(np.argmin(distance))]),
            "distance_mm": float(distance.min()), "height_mm": cluster.height_mm, "n_points": len(cluster.index)}


def _cluster_flags(cluster: Cluster, grain: np.ndarray, low: np.ndarray, high: np.ndarray,
                   params: GrainParams) -> list[str]:
    flags = []
    width = float(np.ptp(grain[:, :2], axis=0).max())
    if not params.min_grain_height_mm <= cluster.height_mm <= params.max_grain_height_mm \
            or width > params.max_grain_width_mm:
        flags.append("not_a_grain")
    if (grain[:, :2].min(axis=0) - low < params.edge_margin_mm).any() \
            or (high - grain[:, :2].max(axis=0) < params.edge_margin_mm).any():
        flags.append("cut_by_edge")
    if cluster.split_from > 1:
        flags.append("split_from_touching")
    return flags


def label_points(points: np.ndarray, stage: np.ndarray, stage_labels: np.ndarray, params: GrainParams) -> np.ndarray:
    """Each input point (stage frame) takes the label of its nearest thinned point above the plane."""
    labels = np.zeros(len(points), dtype=int)
    above = points[:, 2] > params.above_plane_mm
    _, nearest = cKDTree(stage).query(points[above], distance_upper_bound=2 * params.voxel_mm)
    found = nearest < len(stage)
    index = np.flatnonzero(above)[found]
    labels[index] = stage_labels[nearest[found]]
    return labels
