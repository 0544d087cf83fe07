"""Bench: the scalable pairing (sequential + VLAD retrieval + depth frame) vs exhaustive matching.

Renders one synthetic capture of >= 150 phone images (cereal3d.simulate, modest resolution),
ingests it, extracts SIFT once, then matches and maps it twice from copies of that database — once
per pairing — and prints pairs, matching time, registered images and the camera-centre error
(vs the simulated truth) side by side. Timings are wall-clock on whatever else the machine runs.

    .venv/bin/python -m bench.pairing --n-images 150 --out results/bench/pairing
"""

from __future__ import annotations

import argparse
import sys
import copy
import dataclasses
import shutil
import time
from pathlib import Path


from cereal3d.ingest.capture import IngestParams, check_usable, stage_capture
from cereal3d.io import write_json
from cereal3d.sfm.run import SfmParams, extract_features, match_and_map
from cereal3d.simulate.capture import CaptureConfig, write_capture
from cereal3d.evaluation.sfm import camera_centre_error, model_camera_centres, read_true_cameras
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from fixtures.defaults import default_config  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def render_capture(out: Path, n_images: int, image_size: tuple[int, int], seed: int) -> Path:
    """A demo-like capture with `n_images` phone images of `image_size` (width, height)."""
    config = default_config()
    capture = copy.deepcopy(config["demo"]["capture"])
    capture["n_images"] = n_images
    capture["phone"]["image_size"] = list(image_size)
    traits = {
        k: v["mean"] for k, v in config["demo"]["population"]["traits"].items() if k != "null_trait"
    }
    if not (out / "truth" / "cameras.json").exists():
        write_capture(out, traits, "L001", out.name, CaptureConfig.from_config(capture), seed)
    return out


def bench(capture: Path, work: Path, sfm: SfmParams, threads: int) -> list[dict]:
    config = default_config()
    ingest = IngestParams.from_config(config["ingest"])
    staging = work / "images"
    manifest = stage_capture(
        capture.name, capture / "images", capture / "depth", staging, ingest
    )
    check_usable(manifest, ingest)
    features = work / "features.db"
    features.unlink(missing_ok=True)
    start = time.perf_counter()
    camera_ids = extract_features(features, staging, manifest, sfm, threads)
    extraction_s = time.perf_counter() - start
    truth = read_true_cameras(capture / "truth" / "cameras.json")
    rows = []
    for pairing in ("sequential_loop", "exhaustive"):
        params = dataclasses.replace(sfm, pairing=pairing)
        run_dir = work / pairing
        shutil.rmtree(run_dir, ignore_errors=True)
        run_dir.mkdir(parents=True)
        database = run_dir / "database.db"
        shutil.copy(features, database)
        result = match_and_map(
            capture.name,
            database,
            staging,
            manifest,
            run_dir,
            camera_ids,
            params,
            threads,
            {"extraction_s": extraction_s},
        )
        summary, model = result.summary, result.reconstruction
        error = camera_centre_error(model_camera_centres(model), truth)
        rows.append(
            {
                "pairing": pairing,
                "pairs": summary["image_pairs"],
                "verified_pairs": summary["verified_pairs"],
                "matching_s": round(summary["timings_s"]["matching_s"], 1),
                "mapping_s": round(summary["timings_s"]["mapping_s"], 1),
                "registered": summary["registered"],
                "total": summary["total"],
                "depth_frame_registered": summary["depth_frame_registered"],
                "camera_rms_percent_of_radius": round(100 * error.rms_fraction_of_radius, 4),
                "camera_max_percent_of_radius": round(100 * error.max_fraction_of_radius, 4),
                "mean_reprojection_error_px": summary["mean_reprojection_error_px"],
            }
        )
        print(rows[-1], flush=True)
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n-images", type=int, default=150)
    parser.add_argument("--image-size", default="480x640", help="phone image width x height")
    parser.add_argument(
        "--max-num-features", type=int, default=None, help="override sfm.max_num_features"
    )
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--seed", type=int, default=20261214)
    parser.add_argument("--out", type=Path, default=ROOT / "results" / "bench" / "pairing")
    args = parser.parse_args()
    config = default_config()
    # Mapping on all threads (not the one-thread deterministic mode): the bench compares pairings.
    sfm = dataclasses.replace(SfmParams.from_config(config["sfm"]), deterministic_mapping=False)
    if args.max_num_features:
        sfm = dataclasses.replace(sfm, max_num_features=args.max_num_features)
    width, height = map(int, args.image_size.split("x"))
    capture = render_capture(
        args.out / "capture" / "BENCH", args.n_images, (width, height), args.seed
    )
    rows = bench(capture, args.out / "work", sfm, args.threads)
    fewer = rows[1]["pairs"] / rows[0]["pairs"]
    faster = rows[1]["matching_s"] / rows[0]["matching_s"]
    write_json(
        args.out / "pairing.json",
        {
            "n_images": args.n_images,
            "image_size": [width, height],
            "sfm": dataclasses.asdict(sfm),
            "threads": args.threads,
            "rows": rows,
            "pairs_ratio": fewer,
            "matching_speedup": faster,
        },
    )
    header = list(rows[0])
    print("\t".join(header))
    for row in rows:
        print("\t".join(str(row[k]) for k in header))
    print(f"{fewer:.1f}x fewer pairs, {faster:.1f}x faster matching")


if __name__ == "__main__":
    main()
