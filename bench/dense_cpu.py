"""Benchmark: CPU dense seconds per megapixel, with chosen reference views against every view
getting a depth map (`--baseline`), and against the issue's reference sweep (128 planes, 6 source
views, 0.8 MP: about 16 s per view on 2 cores = 20 s/MP).

    .venv/bin/python bench/dense_cpu.py                      # synthetic 4 mm rod, 0.8 MP views
    .venv/bin/python bench/dense_cpu.py --sample D01         # results/sfm/D01 + results/ingest/D01
    .venv/bin/python bench/dense_cpu.py --sample D01 --results DIR \\
        --truth resources/demo/captures/D01/truth --set references.enabled=true --baseline

The first run uses the config's defaults with --set applied (the reference-view choice is off by
default: pass references.enabled=true to measure it); --baseline adds a run with every view a
reference.

Two rates: per reference view (median sweep seconds per megapixel of a reference view's
downscaled image, so the time saved by sweeping only the tiller region counts) and per input
(the backend's wall and CPU seconds per megapixel of all input views, references and sources
alike: what a capture costs). CPU seconds (all threads of this process) are printed beside wall
seconds: the machine is shared, and a loaded machine inflates wall time, not CPU time. With
--truth (a simulated capture's truth folder) the cloud is scored against the tiller mesh; the
synthetic rod is always scored. --write saves the cloud (SfM units) for the later stages.
"""

from __future__ import annotations

import argparse
import dataclasses
import logging
import statistics
import sys
import tempfile
import time
from pathlib import Path

import pycolmap
import yaml

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from cereal3d.dense.cpu import CpuParams, CpuResult, run_cpu_mvs  # noqa: E402
from cereal3d.dense.ply import write_cloud_ply  # noqa: E402
from cereal3d.dense.views import View, load_views  # noqa: E402
from cereal3d.evaluation.dense import (  # noqa: E402
    DenseAccuracy, capture_dense_accuracy, dense_accuracy,
)
from fixtures.cylinder_scene import render_cylinder_scene  # noqa: E402
from fixtures.defaults import default_config  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
REFERENCE_S_PER_MP = 16.0 / 0.8


@dataclasses.dataclass(frozen=True)
class Run:
    label: str
    result: CpuResult
    cpu_seconds: float
    accuracy: DenseAccuracy | None


def run_backend(label: str, reconstruction: pycolmap.Reconstruction, views: list[View],
                params: CpuParams, threads: int, score) -> Run:
    cpu_start = time.process_time()
    result = run_cpu_mvs(reconstruction, views, params, threads, logging.getLogger("bench"))
    cpu = time.process_time() - cpu_start
    return Run(label, result, cpu, score(result.cloud.xyz) if score else None)


def describe(run: Run) -> None:
    result = run.result
    swept = [v for v in result.views if v.n_planes]
    roi_rate = statistics.median(v.sweep_seconds / v.roi_megapixels for v in swept)
    print(f"[{run.label}] reference views {len(result.views)} of {result.n_views} at "
          f"{statistics.median(v.megapixels for v in swept):.2f} MP; median planes "
          f"{statistics.median(v.n_planes for v in swept):.0f}, median region "
          f"{statistics.median(v.roi_megapixels for v in swept):.2f} MP")
    print(f"[{run.label}] per reference view: {result.seconds_per_megapixel:.2f} s/MP of image, "
          f"{roi_rate:.2f} s/MP of region (wall, median); per input: "
          f"{result.seconds_per_input_megapixel:.2f} s/MP wall, "
          f"{run.cpu_seconds / result.input_megapixels:.2f} s/MP CPU ({result.input_megapixels:.1f} MP); "
          f"total {result.seconds:.1f} s wall, {run.cpu_seconds:.1f} s CPU, {len(result.cloud)} points")
    if run.accuracy is not None:
        a = run.accuracy
        print(f"[{run.label}] accuracy: {100 * a.surface_fraction_within:.1f} % of the stem surface "
              f"within 2 mm (target >= 95 %), {100 * a.centreline_fraction_within:.1f} % of the axis, "
              f"median distance {a.median_distance_mm:.3f} mm (target <= 1), p90 "
              f"{a.p90_distance_mm:.2f} mm, {a.n_points_near} points near the tiller")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sample", help="use results/sfm/SAMPLE and results/ingest/SAMPLE")
    parser.add_argument("--results", type=Path, default=ROOT / "results")
    parser.add_argument("--truth", type=Path, help="with --sample: its simulated truth folder")
    parser.add_argument("--write", type=Path, help="save the cloud to this PLY (SfM units)")
    parser.add_argument("--baseline", action="store_true",
                        help="also run with every view a reference (dense.cpu.references.enabled false)")
    parser.add_argument("--set", nargs="*", default=[], metavar="KEY=VALUE",
                        help="override dense.cpu keys, e.g. references.views_per_direction=3")
    parser.add_argument("--views", type=int, default=8, help="synthetic scene: number of views")
    parser.add_argument("--threads", type=int, default=2)
    args = parser.parse_args()
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    cfg = default_config()["dense"]["cpu"]
    for item in args.set:
        key, value = item.split("=", 1)
        *path, last = key.split(".")
        section = cfg
        for name in path:
            section = section[name]
        if last not in section:
            raise SystemExit(f"no key dense.cpu.{key}")
        section[last] = yaml.safe_load(value)
    params = CpuParams.from_config(cfg)
    with tempfile.TemporaryDirectory() as tmp:
        if args.sample:
            reconstruction = pycolmap.Reconstruction(str(args.results / "sfm" / args.sample / "sparse"))
            image_dir = args.results / "ingest" / args.sample / "images"
            score = ((lambda xyz: capture_dense_accuracy(xyz, reconstruction, args.truth))
                     if args.truth else None)
        else:
            scene = render_cylinder_scene(tmp, n_views=args.views, width=1024, height=768, fx=1024.0)
            reconstruction, image_dir = scene.reconstruction, scene.image_dir
            score = lambda xyz: dense_accuracy(  # noqa: E731
                xyz, scene.axis_mm, scene.rod_vertices, scene.rod_triangles)
        views = load_views(reconstruction, image_dir, params.max_image_size_px)
        label = "references" if params.references.enabled else "every view"
        runs = [run_backend(label, reconstruction, views, params, args.threads, score)]
        describe(runs[0])
        if args.write:
            write_cloud_ply(args.write, runs[0].result.cloud)
        if args.baseline:
            every = dataclasses.replace(params, references=dataclasses.replace(params.references, enabled=False))
            runs.append(run_backend("every view", reconstruction, views, every, args.threads, score))
            describe(runs[1])
    new = runs[0]
    print(f"CPU dense, per reference view: {new.result.seconds_per_megapixel:.2f} s/MP; issue's "
          f"reference sweep {REFERENCE_S_PER_MP:.1f} s/MP; ratio "
          f"{new.result.seconds_per_megapixel / REFERENCE_S_PER_MP:.3f}; threads {args.threads}")
    if args.baseline:
        old = runs[1]
        print(f"CPU dense against every view a reference: per input MP wall "
              f"{new.result.seconds_per_input_megapixel:.2f} vs {old.result.seconds_per_input_megapixel:.2f} s "
              f"(ratio {new.result.seconds / old.result.seconds:.2f}), CPU {new.cpu_seconds:.0f} vs "
              f"{old.cpu_seconds:.0f} s (ratio {new.cpu_seconds / old.cpu_seconds:.2f}); per reference "
              f"view {new.result.seconds_per_megapixel:.2f} vs {old.result.seconds_per_megapixel:.2f} s/MP")
    return 0


if __name__ == "__main__":
    sys.exit(main())
