"""Benchmark: CPU dense seconds per megapixel (median over reference views), against the issue's
reference sweep (128 planes, 6 source views, 0.8 MP: about 16 s per view on 2 cores = 20 s/MP).

    .venv/bin/python bench/dense_cpu.py                      # synthetic 4 mm rod, 0.8 MP views
    .venv/bin/python bench/dense_cpu.py --sample D01         # results/sfm/D01 + results/ingest/D01

Seconds per megapixel are per full (downscaled) image, so the time saved by sweeping only the
tiller region counts; the per-region rate is printed too. The synthetic run also reports the
accuracy measures of the issue (needs no SfM). The machine is shared: quote medians, expect noise.
"""

from __future__ import annotations

import argparse
import logging
import statistics
import sys
import tempfile
from pathlib import Path

import pycolmap

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from cereal3d.dense.cpu import CpuParams, run_cpu_mvs  # noqa: E402
from cereal3d.dense.views import load_views  # noqa: E402
from cereal3d.evaluation.dense import dense_accuracy  # noqa: E402
from fixtures.cylinder_scene import render_cylinder_scene  # noqa: E402
from fixtures.defaults import default_config  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
REFERENCE_S_PER_MP = 16.0 / 0.8


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sample", help="use results/sfm/SAMPLE and results/ingest/SAMPLE")
    parser.add_argument("--results", type=Path, default=ROOT / "results")
    parser.add_argument("--views", type=int, default=8, help="synthetic scene: number of views")
    parser.add_argument("--threads", type=int, default=2)
    args = parser.parse_args()
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    cfg = default_config()["dense"]["cpu"]
    params = CpuParams.from_config(cfg)
    with tempfile.TemporaryDirectory() as tmp:
        if args.sample:
            reconstruction = pycolmap.Reconstruction(str(args.results / "sfm" / args.sample / "sparse"))
            image_dir = args.results / "ingest" / args.sample / "images"
            scene = None
        else:
            scene = render_cylinder_scene(tmp, n_views=args.views, width=1024, height=768, fx=1024.0)
            reconstruction, image_dir = scene.reconstruction, scene.image_dir
        views = load_views(reconstruction, image_dir, params.max_image_size_px)
        result = run_cpu_mvs(reconstruction, views, params, args.threads, logging.getLogger("bench"))
    swept = [v for v in result.views if v.n_planes]
    rate = result.seconds_per_megapixel
    roi_rate = statistics.median(v.sweep_seconds / v.roi_megapixels for v in swept)
    print(f"views: {len(result.views)} at {statistics.median(v.megapixels for v in swept):.2f} MP; "
          f"median planes {statistics.median(v.n_planes for v in swept):.0f}, "
          f"median region {statistics.median(v.roi_megapixels for v in swept):.2f} MP")
    print(f"CPU dense: {rate:.2f} s/MP of image (median over views), {roi_rate:.2f} s/MP of region; "
          f"reference {REFERENCE_S_PER_MP:.1f} s/MP; ratio {rate / REFERENCE_S_PER_MP:.3f} "
          f"({REFERENCE_S_PER_MP / rate:.1f}x faster); total {result.seconds:.1f} s, "
          f"{len(result.cloud)} points, threads {args.threads}")
    if scene is not None:
        accuracy = dense_accuracy(result.cloud.xyz, scene.axis_mm, scene.rod_vertices, scene.rod_triangles)
        print(f"4 mm rod: {100 * accuracy.centreline_fraction_within:.1f} % of the axis within 2 mm "
              f"(target >= 95 %), median distance {accuracy.median_distance_mm:.2f} mm (target <= 1), "
              f"p90 {accuracy.p90_distance_mm:.2f} mm")
    return 0


if __name__ == "__main__":
    sys.exit(main())
