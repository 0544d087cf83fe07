"""Benchmark: how far the tiller traits move under slight perturbations of a model, beside their
error against the truth.

    .venv/bin/python bench/tiller_perturbed.py [--models results/models] [--truth-root DIR] [--seed 1]

Every actual-size model results/models/{sample}.ply whose demo truth exists
(`<truth-root>/{sample}/truth/truth.json`; truth-root defaults to the config's
validation.truth_root) is measured as it is and in three perturbed copies: 0.1 mm of Gaussian
jitter on every coordinate, its points in a shuffled order, and 90 % of its points kept at random.
Prints per model and trait the value of each copy and its error against the truth, then per trait
the movement (the largest distance of a perturbed copy's value from the unperturbed one's: % of
the truth for lengths, degrees for angles) beside the tolerance (3 % / 5 degrees), and the error
against the truth over all copies (rRMSE for lengths, MAE for angles), all values and unflagged.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import pandas as pd

sys.path[:0] = [str(Path(__file__).resolve().parents[1]), str(Path(__file__).resolve().parents[1] / "tests")]

from bench.tiller_traits import models_with_truth  # noqa: E402
from cereal3d.evaluation.tiller import agreement_table  # noqa: E402
from cereal3d.tiller import TillerParams, measure_auto  # noqa: E402
from cereal3d.tiller.landmarks import TRAITS  # noqa: E402
from fixtures.defaults import default_config  # noqa: E402
from fixtures.perturb import perturbed  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
#: The perturbed copies: name, jitter (mm), share of the points kept, shuffled.
COPIES = (("as is", 0.0, 1.0, False), ("jitter 0.1 mm", 0.1, 1.0, False), ("shuffled", 0.0, 1.0, True),
          ("90 % kept", 0.0, 0.9, False))
TOLERANCE = {"cm": 3.0, "deg": 5.0}  # % of the truth for lengths, degrees for angles


def error(value: float | None, truth: float, unit: str) -> float:
    """Signed error: % of the truth for a length, degrees for an angle; NaN without a value."""
    if value is None:
        return float("nan")
    return value - truth if unit == "deg" else 100.0 * (value - truth) / truth


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--models", type=Path, default=ROOT / "results" / "models")
    parser.add_argument("--truth-root", type=Path, default=None)
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    cfg = default_config()
    params = TillerParams.from_config(cfg["tiller"]["auto"])
    truth_root = args.truth_root or ROOT / cfg["validation"]["truth_root"]
    rows = []
    for sample, points, colors, truth in models_with_truth(args.models, truth_root):
        for copy, jitter, keep, shuffle in COPIES:
            rng = np.random.default_rng(args.seed)
            result = measure_auto(*perturbed(points, colors, rng, jitter, keep, shuffle), params, sample)
            for trait in TRAITS:
                t = result.traits[trait]
                rows.append({"sample": sample, "copy": copy, "trait": trait, "unit": t.unit, "reference": "truth",
                             "measured": t.value, "expected": truth[trait], "flagged": bool(t.flags),
                             "error": error(t.value, truth[trait], t.unit), "flags": ";".join(t.flags)})
            print(f"{sample} {copy}: " + ", ".join(f"{r['trait']} {r['error']:+.2f}" for r in rows[-len(TRAITS):]),
                  flush=True)
    table = pd.DataFrame(rows)
    if table.empty:
        raise SystemExit(f"no model in {args.models} with its truth under {truth_root}")
    as_is = table[table["copy"] == COPIES[0][0]].set_index(["sample", "trait"])["error"]
    table["movement"] = (table["error"] - as_is.reindex(pd.MultiIndex.from_frame(table[["sample", "trait"]])).to_numpy()
                         ).abs()
    moved = table[table["copy"] != COPIES[0][0]]
    print("\nerror against the truth per model and copy (% for lengths, degrees for angles; * flagged):")
    shown = table.assign(cell=[f"{e:+.2f}{'*' if f else ''}" for e, f in zip(table["error"], table["flagged"])])
    print(shown.pivot_table(index=["sample", "copy"], columns="trait", values="cell", aggfunc="first", sort=False)
          [list(TRAITS)].to_string())
    summary = moved.groupby("trait", sort=False).agg(unit=("unit", "first"), median_movement=("movement", "median"),
                                                      max_movement=("movement", "max"))
    summary["tolerance"] = summary["unit"].map(TOLERANCE)
    summary["moved_unflagged_beyond_tolerance"] = [
        int(((g["movement"] > TOLERANCE[g["unit"].iloc[0]]) & ~g["flagged"]).sum()) for _, g in moved.groupby(
            "trait", sort=False)]
    print("\nmovement of a perturbed copy from the unperturbed value (% of the truth / degrees) against the "
          "tolerance:")
    print(summary.round(3).to_string())
    metrics = agreement_table(table)
    print("\nerror against the truth over every copy:")
    print(metrics[["trait", "subset", "n", "rrmse_pct", "mae"]].round(3).to_string(index=False))


if __name__ == "__main__":
    main()
