"""Benchmark: all six models x three tasks x both presets, cross-validated on 2,000 grains, against
the issue's 2 minutes on 2 cores; and the accuracy each reaches beside what the overlap allows.

    .venv/bin/python -m bench classify [--scans 80] [--runs 1] [--threads 2] [--full]

Grains: the test fixture's table (tests/fixtures/grain_table.py; 80 scans of 25 grains, ten rice
varieties, filled and unfilled), whose Bayes-optimal accuracy per task is known. The timed work is
the cross-validation of the config's classify section (10 folds grouped by scan, nested grid search
for the tuned preset) without its controls and importances; --full times the whole grain_classify
job per task (controls, permutation importance, final fits) as well. The median of --runs is what
to quote, from a quiet machine (the load average is printed). Besides the wall time, the CPU
seconds of this process and its joblib workers are printed: half of them is what 2 free cores
would take (the folds are many small independent jobs, each on one thread). Others' load inflates
both, the wall time far more (load 12 on 2 cores: wall x12, CPU x1.7).
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import statistics
import sys
import time
from pathlib import Path

import psutil

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from cereal3d.classify.cv import cross_validate, fold_table  # noqa: E402
from cereal3d.classify.metrics import summarise  # noqa: E402
from cereal3d.classify.run import ClassifySettings, classify_task  # noqa: E402
from cereal3d.classify.tasks import task_data  # noqa: E402
from fixtures.grain_table import (TRAITS, GrainTableDesign, bayes_accuracy,  # noqa: E402
                                  classify_config, make_grain_table)

TARGET_S = 120.0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scans", type=int, default=80)
    parser.add_argument("--runs", type=int, default=1)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--full", action="store_true")
    args = parser.parse_args()
    grains = make_grain_table(GrainTableDesign(n_scans=args.scans, seed=1))
    settings = ClassifySettings.from_config(classify_config(), TRAITS, args.threads)
    cv_only = dataclasses.replace(settings.cv, controls=(), permutation_repeats=0)
    data = {task: task_data(grains.table, spec, TRAITS, settings.cv.folds, True, 3, "fixture")
            for task, spec in settings.tasks.items()}
    print(f"{len(grains.table)} grains on {args.scans} scans; {len(settings.models.models)} models "
          f"x {len(data)} tasks x {len(settings.models.presets)} presets, {settings.cv.folds} "
          f"folds, {args.threads} threads; load average {os.getloadavg()[0]:.1f}", flush=True)
    seconds, cpu_seconds, metrics = [], [], None
    for run in range(args.runs):
        start, cpu_start = time.perf_counter(), cpu_time()
        results = {task: cross_validate(d, settings.models, cv_only) for task, d in data.items()}
        seconds.append(time.perf_counter() - start)
        cpu_seconds.append(cpu_time() - cpu_start)
        print(f"run {run + 1}: {seconds[-1]:.1f} s wall, {cpu_seconds[-1]:.1f} CPU s", flush=True)
        metrics = {task: summarise(fold_table(r)) for task, r in results.items()}
    median, on_two = statistics.median(seconds), statistics.median(cpu_seconds) / 2
    print(f"\ncross-validation, all models x tasks x presets (medians of {args.runs}):\n"
          f"  wall on {args.threads} threads: {median:.1f} s vs target {TARGET_S:.0f} s = "
          f"{median / TARGET_S:.2f} x the target\n"
          f"  CPU / 2 (2 free cores): {on_two:.1f} s vs target {TARGET_S:.0f} s = "
          f"{on_two / TARGET_S:.2f} x the target")
    for task, table in metrics.items():
        print(f"\n{task}: Bayes-optimal accuracy of the fixture's overlap "
              f"{100 * bayes_accuracy(grains, task):.1f} %")
        print(table.drop(columns=["folds", "n_folds", "n_folds_with_auc"]).to_string(index=False))
    if args.full:
        for task in data:
            start = time.perf_counter()
            report = classify_task(grains.table, task, settings, "fixture")
            print(f"\nwhole grain_classify job, task {task}: {time.perf_counter() - start:.1f} s")
            print(report.metrics.query("folds != 'grouped'")[["model", "folds", "accuracy_pct",
                                                               "f1", "auc"]].to_string(index=False))
    return 0


def cpu_time() -> float:
    """CPU seconds (user + system) of this process and its live children (joblib's workers,
    which stay up between runs)."""
    me = psutil.Process()
    processes = [me, *me.children(recursive=True)]
    total = 0.0
    for process in processes:
        try:
            times = process.cpu_times()
        except psutil.NoSuchProcess:
            continue
        total += times.user + times.system
    return total


if __name__ == "__main__":
    sys.exit(main())
