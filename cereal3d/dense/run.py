"""One entry point for the dense stage: pick the backend, reconstruct, write fused.ply, summarise."""

from __future__ import annotations

import logging
import tempfile
import time
from dataclasses import asdict
from pathlib import Path
from typing import Any

import pycolmap

from cereal3d.dense.colmap_backend import choose_backend, detect_cuda, run_colmap_mvs
from cereal3d.dense.cpu import CpuParams, run_cpu_mvs
from cereal3d.dense.ply import ply_vertex_count, write_cloud_ply
from cereal3d.dense.views import load_views
from cereal3d.errors import InputError
from cereal3d.verify import check_ply


def reconstruct_dense(
    sample: str, sparse_dir: str | Path, image_dir: str | Path, fused_ply: str | Path,
    cfg: dict[str, Any], threads: int, log: logging.Logger,
) -> dict[str, Any]:
    """Dense cloud of `sample` into `fused_ply` (SfM units); returns the dense.json summary."""
    start = time.perf_counter()
    sparse_dir, image_dir, fused_ply = Path(sparse_dir), Path(image_dir), Path(fused_ply)
    reconstruction = pycolmap.Reconstruction(str(sparse_dir))
    if reconstruction.num_reg_images() < 2 or reconstruction.num_points3D() == 0:
        raise InputError(
            f"sample {sample}: {sparse_dir}",
            f"the SfM model has {reconstruction.num_reg_images()} registered images and "
            f"{reconstruction.num_points3D()} points, too few for dense stereo",
            "check results/sfm/{sample}/sfm.json and the capture",
        )
    cuda = detect_cuda()
    backend = choose_backend(cfg["backend"], cuda)
    log.info("sample %s: dense backend %s (%s)", sample, backend, cuda.describe())
    summary: dict[str, Any] = {"sample": sample, "backend": backend, "cuda": asdict(cuda)}
    if backend == "colmap":
        with tempfile.TemporaryDirectory(dir=fused_ply.parent, prefix=".mvs_") as workspace:
            partial = Path(workspace) / "fused.ply"
            run_colmap_mvs(sparse_dir, image_dir, Path(workspace) / "mvs", partial, cfg["colmap"], cuda)
            check_ply()(partial)  # COLMAP's own writer: complete before it takes its name
            fused_ply.parent.mkdir(parents=True, exist_ok=True)
            partial.replace(fused_ply)
        summary["n_points"] = ply_vertex_count(fused_ply)
    else:
        params = CpuParams.from_config(cfg["cpu"])
        views = load_views(reconstruction, image_dir, params.max_image_size_px)
        result = run_cpu_mvs(reconstruction, views, params, threads, log)
        if len(result.cloud) == 0:
            raise InputError(
                f"sample {sample}", "the CPU dense backend found no consistent points",
                "check the SfM model and the dense.cpu settings (min_ncc, min_consistent_views)",
            )
        write_cloud_ply(fused_ply, result.cloud)
        summary.update({
            "n_points": len(result.cloud),
            "region": {"wall_found": result.region.wall_found,
                       "n_foreground_sparse_points": result.region.n_foreground_points},
            "n_views": result.n_views,
            "n_reference_views": len(result.views),
            "seconds_per_megapixel": result.seconds_per_megapixel,
            "seconds_per_input_megapixel": result.seconds_per_input_megapixel,
            "views": [asdict(v) for v in result.views],
        })
    summary["seconds"] = time.perf_counter() - start
    log.info("sample %s: %d dense points in %.1f s", sample, summary["n_points"], summary["seconds"])
    return summary
