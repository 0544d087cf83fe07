"""Benchmark: seconds per tiller for the automatic traits (isolate, skeleton, organs, traits) against
the issue's 30 s per tiller on 2 cores, and the accuracy against the truth on the same clouds.

    .venv/bin/python bench/tiller_traits.py [--tillers 6] [--seed 1] [--models results/models] [--truth-root DIR]

Clouds: MVS-like samplings of simulator scenes (tiller, wall, floor, T-frame; thickened, holed,
noisy, stray points, random rigid frame) with trait values drawn around the small test capture's;
plus, with --models, every actual-size model results/models/{sample}.ply whose demo truth exists
(the full photo chain; `<truth-root>/{sample}/truth/truth.json`, truth-root defaulting to the
config's validation.truth_root). Prints a row per tiller, then medians and the accuracy metrics. The
machine is shared: timings are noisy, the median is what to quote.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import open3d as o3d
import pandas as pd

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from cereal3d.io import read_json  # noqa: E402
from cereal3d.tiller.landmarks import TRAITS, traits_from_landmarks  # noqa: E402
from cereal3d.tiller import TillerParams, measure_auto  # noqa: E402
from fixtures.tiller_clouds import simulated_scene_cloud  # noqa: E402
from cereal3d.evaluation.tiller import agreement_table  # noqa: E402
from fixtures.defaults import default_config  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
TARGET_S = 30.0


def draw_traits(base: dict[str, float], rng: np.random.Generator) -> dict[str, float]:
    """Trait values around the small capture's: lengths x U(0.85, 1.15), angles +- 10 degrees."""
    out = {k: (v + rng.uniform(-10, 10)) if k.endswith("_deg") else v * rng.uniform(0.85, 1.15) for k, v in base.items()}
    out["first_internode_length_cm"] = min(out["first_internode_length_cm"], 0.45 * out["stem_length_cm"])
    return out


def clouds(n: int, seed: int, models: Path | None, truth_root: Path):
    from conftest import small_capture_config

    settings = small_capture_config()
    rng = np.random.default_rng(seed)
    for i in range(n):
        scene = simulated_scene_cloud(rng, draw_traits(settings["traits"], rng), settings["capture"])
        yield f"sim{i + 1:02d}", scene.points_mm, scene.colors / 255.0, traits_from_landmarks(scene.landmarks)
    if models is not None:
        yield from models_with_truth(models, truth_root)


def models_with_truth(models: Path, truth_root: Path):
    """(sample, points, colours, truth traits) for every model `models`/{sample}.ply whose truth
    `truth_root`/{sample}/truth/truth.json exists."""
    for ply in sorted(models.glob("*.ply")):
        truth = truth_root / ply.stem / "truth" / "truth.json"
        if truth.exists():
            cloud = o3d.io.read_point_cloud(str(ply))
            colors = np.asarray(cloud.colors) if cloud.has_colors() else np.zeros((len(cloud.points), 3))
            yield ply.stem, np.asarray(cloud.points), colors, read_json(truth)["traits"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tillers", type=int, default=6)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--models", type=Path, default=None)
    parser.add_argument("--truth-root", type=Path, default=None)
    args = parser.parse_args()
    cfg = default_config()
    params = TillerParams.from_config(cfg["tiller"]["auto"])
    truth_root = args.truth_root or ROOT / cfg["validation"]["truth_root"]
    rows, seconds, slicing_seconds, spreads = [], [], [], {trait: [] for trait in TRAITS}
    for name, points, colors, truth in clouds(args.tillers, args.seed, args.models, truth_root):
        start = time.perf_counter()
        result = measure_auto(points, colors, params, name)
        seconds.append(time.perf_counter() - start)
        slicing_seconds.append(result.qc["slicings_seconds"])
        for trait, t in result.traits.items():
            if t.spread is not None:
                spreads[trait].append(t.spread if trait.endswith("_deg") else 100 * t.spread / t.value)
        flagged = sum(bool(t.flags) for t in result.traits.values())
        print(f"{name}: {len(points)} points, {seconds[-1]:.1f} s, {flagged} flagged traits", flush=True)
        for trait in TRAITS:
            rows.append({"sample": name, "trait": trait, "unit": result.traits[trait].unit, "reference": "truth",
                         "measured": result.traits[trait].value, "expected": truth.get(trait),
                         "flagged": bool(result.traits[trait].flags)})
    metrics = agreement_table(pd.DataFrame(rows))
    median = statistics.median(seconds)
    print(f"\nmedian {median:.1f} s per tiller (max {max(seconds):.1f} s) = {median / TARGET_S:.2f} x the "
          f"{TARGET_S:.0f} s target; {len(seconds)} tillers; of it the skeletons and organs of the "
          f"{1 + len(params.slicing_check_phases_mm)} slicings median {statistics.median(slicing_seconds):.1f} s")
    print(metrics[["trait", "subset", "n", "rrmse_pct", "mape_pct", "mae", "r2"]].round(3).to_string(index=False))
    print("spread of the readings over the slicings, median and largest (% of the value for lengths, degrees "
          f"for angles; flagged where most lie past {100 * params.slicing_tolerance_rel:g} % / "
          f"{params.slicing_tolerance_deg:g} deg of their median):")
    print("  " + ", ".join(f"{trait} {statistics.median(v):.2f} / {max(v):.2f}" for trait, v in spreads.items() if v))


if __name__ == "__main__":
    main()
