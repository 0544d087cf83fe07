"""The CPU multi-view stereo backend: views -> region -> reference views -> per-reference plane
sweep -> fusion.

Used where COLMAP's PatchMatch cannot run (it needs CUDA). Only the reference views (chosen to
cover the tiller, `references.py`) get a depth map; every view can serve as a source. Work is per
reference view and independent, so references run on a small thread pool (OpenCV and NumPy
release the GIL); results are collected in view order, so the cloud does not depend on the number
of threads.
"""

from __future__ import annotations

import logging
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import Any

import cv2
import numpy as np
import pycolmap

from cereal3d.dense.fusion import DenseCloud, FusionParams, consistent_points, merge_on_voxels
from cereal3d.dense.neighbours import NeighbourParams, select_source_views
from cereal3d.dense.planesweep import DepthMap, SweepParams, sweep_depth_map
from cereal3d.dense.references import ReferenceParams, select_reference_views
from cereal3d.dense.region import Region, RegionParams, tiller_region, view_depth_limits
from cereal3d.dense.views import View, sparse_points


@dataclass(frozen=True)
class CpuParams:
    max_image_size_px: int
    neighbours: NeighbourParams
    region: RegionParams
    references: ReferenceParams
    sweep: SweepParams
    fusion: FusionParams

    @classmethod
    def from_config(cls, cfg: dict[str, Any]) -> CpuParams:
        """From the validated config's `dense.cpu` section (defaults: its schema entries)."""
        return cls(
            max_image_size_px=int(cfg["max_image_size_px"]),
            neighbours=NeighbourParams(**cfg["neighbours"]),
            region=RegionParams(**cfg["region"]),
            references=ReferenceParams(**cfg["references"]),
            sweep=SweepParams(**cfg["sweep"]),
            fusion=FusionParams(**cfg["fusion"]),
        )


@dataclass(frozen=True)
class ViewReport:
    name: str
    n_source_views: int
    n_planes: int
    megapixels: float
    roi_megapixels: float
    sweep_seconds: float
    n_depth_pixels: int
    n_consistent_points: int


@dataclass(frozen=True)
class CpuResult:
    cloud: DenseCloud
    region: Region
    views: list[ViewReport]  # the reference views
    n_views: int  # all views, references and sources alike
    input_megapixels: float  # of all views (downscaled)
    seconds: float

    @property
    def seconds_per_megapixel(self) -> float:
        """Median over reference views of sweep seconds per megapixel of the (downscaled) image."""
        rates = [v.sweep_seconds / v.megapixels for v in self.views if v.n_planes]
        return float(np.median(rates)) if rates else float("nan")

    @property
    def seconds_per_input_megapixel(self) -> float:
        """Wall seconds of the whole backend per megapixel of all input views: what a capture of
        more photos costs, since not every photo gets a depth map."""
        return self.seconds / self.input_megapixels


def run_cpu_mvs(
    reconstruction: pycolmap.Reconstruction, views: list[View], params: CpuParams, threads: int,
    log: logging.Logger | None = None,
) -> CpuResult:
    """Dense cloud of the region of `reconstruction` seen by `views`."""
    start = time.perf_counter()
    cv2.setNumThreads(max(threads, 1))
    ids, xyz = sparse_points(reconstruction)
    xyz_by_id = dict(zip(ids.tolist(), xyz))
    region = tiller_region(xyz, views, params.region)
    if log:
        log.info(
            "region: wall %s, %d foreground sparse points, box %s",
            "found" if region.wall_found else "not found", region.n_foreground_points,
            np.round(region.hi - region.lo, 4).tolist(),
        )
    references = select_reference_views(views, region, params.references)
    sources, partners = select_source_views(views, xyz_by_id, references, params.neighbours)
    if log:
        log.info("reference views: %d of %d", len(references), len(views))

    def sweep(row: int) -> DepthMap:
        i = references[row]
        near, far = view_depth_limits(views[i], region, xyz_by_id, params.region)
        result = sweep_depth_map(views[i], [views[j] for j in sources[row]], near, far, params.sweep)
        if log:
            log.info(
                "reference %d/%d %s: %d planes, %d sources, %.1f s", row + 1, len(references),
                views[i].name, result.n_planes, len(sources[row]), result.seconds,
            )
        return result

    with ThreadPoolExecutor(max_workers=max(threads, 1)) as pool:
        depth_maps = dict(zip(references, pool.map(sweep, range(len(references)))))
        parts = list(pool.map(
            lambda row: consistent_points(references[row], views, depth_maps, partners[row],
                                          params.fusion),
            range(len(references)),
        ))
    cloud = merge_on_voxels(parts, params.fusion)
    reports = []
    for i, src, part in zip(references, sources, parts):
        view, dm = views[i], depth_maps[i]
        x0, y0, x1, y1 = dm.roi_px
        reports.append(ViewReport(
            name=view.name, n_source_views=len(src), n_planes=dm.n_planes,
            megapixels=view.megapixels, roi_megapixels=(x1 - x0) * (y1 - y0) / 1e6,
            sweep_seconds=dm.seconds, n_depth_pixels=int((dm.depth > 0).sum()),
            n_consistent_points=len(part.xyz),
        ))
    return CpuResult(cloud, region, reports, len(views), sum(v.megapixels for v in views),
                     time.perf_counter() - start)
