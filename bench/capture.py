"""Benchmark: the whole tiller chain (ingest, SfM, dense, scale, model, traits) on rendered captures
of N photos at the demo's image size, side by side: per stage wall seconds, CPU seconds and peak
memory, and the accuracy figures against the capture's truth.

    .venv/bin/python bench/capture.py                       # 48 photos, then 300 (issue targets)
    .venv/bin/python bench/capture.py --images 48 300       # the same
    .venv/bin/python bench/capture.py --images 24 --keep /tmp/bench_capture   # a quick check
    .venv/bin/python bench/capture.py --captures resources/demo/captures/D01 --images 300 --keep DIR
                                                            # a rendered capture (here the demo's
                                                            # D01, 48 photos) beside a new one

Each capture is rendered first with `cereal3d.simulate.capture.write_capture` (the demo.capture
schema defaults except n_images; rendering is not counted), then taken through the library entry
points the rules' scripts call, with the schema's default config. The targets (issue: a 300-photo
capture on 2 cores) are <= 20 min wall and <= 8 GB peak memory from photos to traits, every image
registered, dense median <= 1 mm and >= 95 % of the stem surface within 2 mm, scale within 0.3 %,
trait errors no worse than with 48 photos.

CPU seconds are those of all threads of this process; peak memory is the largest resident set
sampled every 0.1 s during the stage (the process's, so it includes what earlier stages left
loaded). The machine may be shared: CPU seconds are the steadier figure, wall seconds the target's.
"""

from __future__ import annotations

import argparse
import dataclasses
import logging
import sys
import tempfile
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np
import open3d as o3d

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]

from cereal3d.dense.run import reconstruct_dense  # noqa: E402
from cereal3d.evaluation.dense import capture_dense_accuracy  # noqa: E402
from cereal3d.evaluation.scale import scale_error  # noqa: E402
from cereal3d.evaluation.sfm import camera_centre_error, model_camera_centres, read_true_cameras  # noqa: E402
from cereal3d.ingest.capture import IngestParams, check_usable, stage_capture  # noqa: E402
from cereal3d.io import read_json  # noqa: E402
from cereal3d.scale.model import scale_point_cloud  # noqa: E402
from cereal3d.scale.outputs import measure_scale, scale_summary  # noqa: E402
from cereal3d.sfm.run import SfmParams, run_sfm  # noqa: E402
from cereal3d.simulate.capture import CaptureConfig, write_capture  # noqa: E402
from cereal3d.tiller import TillerParams, measure_sample  # noqa: E402
from cereal3d.tiller.landmarks import traits_from_landmarks  # noqa: E402
from fixtures.defaults import default_config  # noqa: E402

from bench.render_capture import TRAITS  # noqa: E402

TARGET_WALL_S = 20 * 60.0
TARGET_PEAK_GB = 8.0
STAGES = ("ingest", "sfm", "dense", "scale", "model", "traits")


def resident_gb() -> float:
    """This process's resident set size now, GB (Linux /proc)."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024**2
    return float("nan")


@dataclasses.dataclass
class StageCost:
    wall_s: float = 0.0
    cpu_s: float = 0.0
    peak_gb: float = 0.0


@contextmanager
def measured(cost: StageCost, period_s: float = 0.1) -> Iterator[None]:
    """Time the block (wall, process CPU) and sample its peak resident memory."""
    done = threading.Event()
    peak = [resident_gb()]

    def sample() -> None:
        while not done.wait(period_s):
            peak[0] = max(peak[0], resident_gb())

    sampler = threading.Thread(target=sample, daemon=True)
    sampler.start()
    wall, cpu = time.perf_counter(), time.process_time()
    try:
        yield
    finally:
        cost.wall_s, cost.cpu_s = time.perf_counter() - wall, time.process_time() - cpu
        done.set()
        sampler.join()
        cost.peak_gb = max(peak[0], resident_gb())


@dataclasses.dataclass
class ChainRun:
    n_images: int
    costs: dict[str, StageCost]
    figures: dict[str, Any]


def run_chain(capture: Path, work: Path, cfg: dict[str, Any], threads: int,
              log: logging.Logger) -> ChainRun:
    """Photos of `capture` to traits, as the workflow's rules do it, each stage measured; then
    the accuracy figures against `capture`/truth (not counted)."""
    sample = capture.name
    costs = {stage: StageCost() for stage in STAGES}
    ingest = IngestParams.from_config(cfg["ingest"])
    staging, sparse, fused, model = work / "images", work / "sparse", work / "fused.ply", work / "model.ply"
    with measured(costs["ingest"]):
        manifest = stage_capture(sample, capture / "images", capture / "depth", staging, ingest)
        check_usable(manifest, ingest)
    with measured(costs["sfm"]):
        sfm = run_sfm(sample, staging, manifest, work / "sfm_work", SfmParams.from_config(cfg["sfm"]), threads)
        sparse.mkdir()
        sfm.reconstruction.write(str(sparse))
    with measured(costs["dense"]):
        dense = reconstruct_dense(sample, sparse, staging, fused, cfg["dense"], threads, log)
    with measured(costs["scale"]):
        scale = scale_summary(measure_scale(sfm.reconstruction, manifest["depth_frames"], cfg["scale"], sample))
    with measured(costs["model"]):
        scale_point_cloud(fused, model, scale["mm_per_sfm_unit"])
    with measured(costs["traits"]):
        cloud = o3d.io.read_point_cloud(str(model))
        result = measure_sample(np.asarray(cloud.points), np.asarray(cloud.colors), None, set(),
                                TillerParams.from_config(cfg["tiller"]["auto"]), f"sample {sample}")
    truth = capture / "truth"
    reconstruction = sfm.reconstruction
    cameras = camera_centre_error(model_camera_centres(reconstruction), read_true_cameras(truth / "cameras.json"))
    accuracy = capture_dense_accuracy(np.asarray(o3d.io.read_point_cloud(str(fused)).points),
                                      reconstruction, truth)
    landmarks = read_json(truth / "landmarks.json")
    true_traits = traits_from_landmarks({k: np.asarray(v) for k, v in landmarks.items()})
    figures: dict[str, Any] = {
        "registered images": f"{sfm.summary['registered']}/{sfm.summary['total']}",
        "camera residual rms mm": cameras.rms_residual_mm,
        "reference views": f"{dense.get('n_reference_views', '-')}/{dense.get('n_views', '-')}",
        "dense points": dense["n_points"],
        "dense s/MP per reference view": dense.get("seconds_per_megapixel", float("nan")),
        "dense s/MP of all input": dense.get("seconds_per_input_megapixel", float("nan")),
        "dense median mm": accuracy.median_distance_mm,
        "stem surface within 2 mm %": 100 * accuracy.surface_fraction_within,
        "scale error %": 100 * scale_error(scale, reconstruction, truth / "cameras.json").error_rel,
    }
    for name, trait in result.traits.items():
        if name in true_traits:
            figures[f"{name} error"] = (None if trait.value is None
                                        else trait.value - true_traits[name])
    figures["sfm timings s"] = sfm.summary.get("timings_s")
    return ChainRun(len(list((capture / "images").iterdir())), costs, figures)


def cell(value: Any) -> str:
    if value is None:
        return "NA"
    if isinstance(value, float):
        return f"{value:.3g}" if abs(value) < 1000 else f"{value:.0f}"
    if isinstance(value, dict):
        return ", ".join(f"{k} {cell(v)}" for k, v in value.items())
    return str(value)


def print_table(runs: list[ChainRun]) -> None:
    """Stages and figures, one column per capture; the largest capture against the targets and
    the others (wall ratios)."""
    header = ["", *(f"{r.n_images} photos" for r in runs)]
    rows: list[list[str]] = []
    for stage in STAGES:
        rows.append([f"{stage} wall s / CPU s / peak GB",
                     *(f"{r.costs[stage].wall_s:.1f} / {r.costs[stage].cpu_s:.1f} / "
                       f"{r.costs[stage].peak_gb:.2f}" for r in runs)])
    totals = [(sum(c.wall_s for c in r.costs.values()), sum(c.cpu_s for c in r.costs.values()),
               max(c.peak_gb for c in r.costs.values())) for r in runs]
    rows.append(["photos to traits wall s / CPU s / peak GB",
                 *(f"{w:.0f} / {c:.0f} / {m:.2f}" for w, c, m in totals)])
    for key in runs[0].figures:
        rows.append([key, *(cell(r.figures.get(key)) for r in runs)])
    widths = [max(len(row[i]) for row in [header, *rows]) for i in range(len(header))]
    for row in [header, *rows]:
        print("  ".join(text.ljust(width) for text, width in zip(row, widths)))
    largest = max(range(len(runs)), key=lambda i: runs[i].n_images)
    wall, _, peak = totals[largest]
    print(f"capture: {runs[largest].n_images} photos to traits in {wall:.0f} s wall (target "
          f"{TARGET_WALL_S:.0f} s, ratio {wall / TARGET_WALL_S:.2f}), peak {peak:.2f} GB "
          f"(target {TARGET_PEAK_GB:.0f} GB, ratio {peak / TARGET_PEAK_GB:.2f})"
          + "".join(f"; {r.n_images} photos {t[0]:.0f} s wall (ratio {wall / t[0]:.2f}), {t[1]:.0f} s CPU"
                    for i, (r, t) in enumerate(zip(runs, totals)) if i != largest))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--images", type=int, nargs="*", default=[48, 300],
                        help="photo counts, one capture each, run in this order (the largest is held to "
                             "the targets and compared with the others)")
    parser.add_argument("--captures", type=Path, nargs="*", default=[],
                        help="already rendered captures (images/, depth/, truth/), run before --images")
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--keep", type=Path, help="render and work here (kept) instead of a temporary folder")
    parser.add_argument("--render-only", action="store_true",
                        help="with --keep: render the captures there and stop (a later run reuses them)")
    args = parser.parse_args()
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(message)s")
    log = logging.getLogger("bench.capture")
    cfg = default_config()
    capture_cfg = CaptureConfig.from_config(cfg["demo"]["capture"])
    if args.render_only and not args.keep:
        raise SystemExit("--render-only needs --keep")
    runs = []
    with tempfile.TemporaryDirectory(prefix="bench_capture_") as tmp:
        root = args.keep or Path(tmp)
        captures = [(path, root / f"{path.name}_work", None) for path in args.captures]
        captures += [(root / f"N{n:03d}" / "B01", root / f"N{n:03d}" / "work", n) for n in args.images]
        for capture, work, n in captures:
            if n is not None and not (capture / "truth" / "landmarks.json").exists():
                log.info("rendering %d photos (not counted)", n)
                write_capture(capture, TRAITS, "L001", "B01", dataclasses.replace(capture_cfg, n_images=n),
                              args.seed)
            if args.render_only:
                continue
            if work.exists():
                raise SystemExit(f"{work} exists: remove it, or --keep another folder")
            work.mkdir(parents=True)
            log.info("chain on %s", capture)
            runs.append(run_chain(capture, work, cfg, args.threads, log))
            print_table(runs)  # as it goes: a long run still reports what it finished
    return 0


if __name__ == "__main__":
    sys.exit(main())
