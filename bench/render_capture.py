"""Bench: render a whole synthetic capture of 40 phone images at 1600x1200 against the 120 s target.

Times `cereal3d.simulate.capture.write_capture` end to end (scene, 40 phone photos with EXIF, the
RGB-D frame, truth files) with the config.yaml defaults except n_images and the phone image size,
and prints

    ratio = median seconds / 120 s      (aim <= 1.0; issue 3: 40 images at 1600x1200 in <= 2 min on 2 cores)

The machine is shared, so single runs are noisy: the median of --runs runs is reported, each run's
wall and CPU time is printed, and the CPU time of all threads (a busy machine inflates wall time,
not CPU time) is reported beside the ratio.

    .venv/bin/python bench/render_capture.py [--runs 3] [--images 40] [--size 1600 1200]
"""

from __future__ import annotations

import argparse
import sys
import dataclasses
import statistics
import tempfile
import time
from pathlib import Path


from cereal3d.simulate.capture import CaptureConfig, write_capture
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from fixtures.defaults import default_config  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
TARGET_S = 120.0
#: Mid-range trait values of the paper's panel (a typical tiller; geometry cost barely depends on it).
TRAITS = {
    "flag_leaf_length_cm": 29.0,
    "panicle_length_cm": 20.0,
    "first_internode_length_cm": 32.0,
    "stem_length_cm": 100.0,
    "flag_leaf_angle_deg": 30.0,
    "second_leaf_angle_deg": 40.0,
    "third_leaf_angle_deg": 48.0,
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--images", type=int, default=40)
    parser.add_argument(
        "--size", type=int, nargs=2, default=[1600, 1200], metavar=("WIDTH", "HEIGHT")
    )
    args = parser.parse_args()
    defaults = default_config()["demo"]["capture"]
    cfg = CaptureConfig.from_config(defaults)
    cfg = dataclasses.replace(
        cfg, n_images=args.images, phone=dataclasses.replace(cfg.phone, image_size=tuple(args.size))
    )
    times: list[float] = []
    cpu: list[float] = []
    for run in range(args.runs):
        with tempfile.TemporaryDirectory(prefix="bench_render_") as tmp:
            start, cpu_start = time.perf_counter(), time.process_time()
            write_capture(Path(tmp) / "B01", TRAITS, "L001", "B01", cfg, seed=run)
            times.append(time.perf_counter() - start)
            cpu.append(time.process_time() - cpu_start)
        print(f"run {run + 1}: {times[-1]:.1f} s wall, {cpu[-1]:.1f} s CPU (all threads)")
    median = statistics.median(times)
    width, height = args.size
    print(
        f"render_capture: {args.images} images at {width}x{height} + 1 RGB-D frame: median {median:.1f} s "
        f"over {args.runs} runs; target {TARGET_S:.0f} s; ratio {median / TARGET_S:.2f} "
        f"(median CPU {statistics.median(cpu):.1f} s: on a busy machine wall time overstates the cost)"
    )


if __name__ == "__main__":
    main()
