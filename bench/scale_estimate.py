"""Benchmark: time to measure one sample's scale (read the SfM model and depth frames, collect
the depth pairs, CV bandwidth, KDE peak, bootstrap CI), against the issue's 2 s per sample.

    .venv/bin/python bench/scale_estimate.py [--results results] [--runs 5] [SAMPLE ...]

Reads {results}/sfm/{sample}/sparse and {results}/ingest/{sample}/manifest.json (run the
workflow up to the sfm rule first); with no SAMPLE, every sample of config/samples.tsv that has
them. Prints the median of the runs (the machine is shared: single runs are noisy).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import pandas as pd
import pycolmap

from cereal3d.io import read_json
from cereal3d.scale.outputs import measure_scale
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from fixtures.defaults import default_config  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
TARGET_S = 2.0


def time_sample(results: Path, sample: str, cfg: dict, runs: int) -> tuple[float, int]:
    """Median seconds over `runs` of the scale rule's work, and the points used."""
    manifest = read_json(results / "ingest" / sample / "manifest.json")
    seconds, n_used = [], 0
    for _ in range(runs):
        start = time.perf_counter()
        reconstruction = pycolmap.Reconstruction(str(results / "sfm" / sample / "sparse"))
        result = measure_scale(reconstruction, manifest["depth_frames"], cfg, sample)
        seconds.append(time.perf_counter() - start)
        n_used = result.scale.pooled.n_used
    return statistics.median(seconds), n_used


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("samples", nargs="*")
    parser.add_argument("--results", type=Path, default=ROOT / "results")
    parser.add_argument("--runs", type=int, default=5)
    args = parser.parse_args()
    config = default_config()
    samples = args.samples or [
        s
        for s in pd.read_csv(ROOT / config["samples"], sep="\t", dtype=str)["sample"]
        if (args.results / "sfm" / s / "sparse").is_dir()
    ]
    if not samples:
        print(f"no SfM models under {args.results}/sfm/: run the workflow up to the sfm rule first")
        return 1
    for sample in samples:
        median_s, n_used = time_sample(args.results, sample, config["scale"], args.runs)
        print(
            f"scale_estimate sample {sample}: {median_s:.2f} s (median of {args.runs} runs, "
            f"{n_used} points) = {median_s / TARGET_S:.2f} x the {TARGET_S:.0f} s target"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
