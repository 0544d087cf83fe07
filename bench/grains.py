"""Benchmark: CPU seconds per grain of the whole grain stage (read -> traits) and its accuracy
against the simulated truth, side by side with the grain paper and the issue's target.

    .venv/bin/python bench/grains.py                          # simulates R01_1, W01_1, M01_1, sphere
    .venv/bin/python bench/grains.py --scans R03_touching     # any demo.grains scan names
    .venv/bin/python bench/grains.py --batch resources/demo/grains   # scans already simulated

CPU time is process time of read_scan + check_units + measure_scan per scan, divided by its grains
(medians over scans; the machine is shared, expect noise), with the fixture depth the demo sheet
gives (the holes' nominal depth; none for the sphere). Accuracy: MAPE per trait against each
scan's truth table, the reference sphere's S and V error against 4 pi r^2 and 4/3 pi r^3.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from cereal3d.evaluation.grains import metrics, paired, sphere_errors  # noqa: E402
from cereal3d.grains.measure import measure_scan  # noqa: E402
from cereal3d.grains.params import GrainParams  # noqa: E402
from cereal3d.grains.read import check_units, layout_extent_mm, read_scan  # noqa: E402
from cereal3d.grains.stage import StageLayout  # noqa: E402
from cereal3d.simulate.grain_batch import GrainDemoConfig, write_grain_scan  # noqa: E402
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from fixtures.defaults import default_config  # noqa: E402

PAPER = {"s_per_grain_total": 9.6, "s_per_grain_processing": 4.8,
         "l_mm": 2.07, "w_mm": 0.97, "h_mm": 1.13, "sphere_S": 2.83, "sphere_V": 1.75}
TARGET = {"s_per_grain_processing": 0.5, "l_mm": 0.5, "w_mm": 0.5, "h_mm": 1.0, "S_mm2": 1.0, "V_mm3": 1.0,
          "sphere_S": 0.5, "sphere_V": 0.5}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scans", nargs="+", default=["R01_1", "W01_1", "M01_1", "sphere"])
    parser.add_argument("--batch", type=Path, help="folder holding {scan}.ply and truth/{scan}.tsv")
    args = parser.parse_args()
    cfg = default_config()
    stage = StageLayout.from_config(cfg["grains"]["layout"])
    params = GrainParams.from_config(cfg["grains"]["measure"])
    specs = GrainDemoConfig.from_config(cfg["demo"]["grains"], stage).scan_specs()
    with tempfile.TemporaryDirectory() as tmp:
        batch = args.batch or Path(tmp)
        tables, references, per_grain = [], {}, []
        for scan in args.scans:
            if not args.batch:
                write_grain_scan(batch, scan, specs[scan], cfg["demo"]["seed"])
            layout = stage.positions(specs[scan].layout_name)
            start = time.process_time()
            points = read_scan(batch / f"{scan}.ply", f"scan {scan}", params.min_scan_points)
            check_units(points, layout_extent_mm(layout[["x_mm", "y_mm"]].to_numpy(), stage.pitch_mm), scan)
            depth = specs[scan].fixture.nominal_depth_mm if specs[scan].variety else None  # as the sheet
            result = measure_scan(points, layout, params, scan, fixture_depth_mm=depth)
            seconds = time.process_time() - start
            per_grain.append(seconds / len(layout))
            truth = pd.read_csv(batch / "truth" / f"{scan}.tsv", sep="\t")
            species = truth[["position", "species"]]
            tables.append(result.traits.merge(species, on="position"))
            references[scan] = truth.drop(columns=["species"])
            found = int(result.traits["l_mm"].notna().sum())
            print(f"{scan}: {len(points)} points, {found}/{len(layout)} grains measured, "
                  f"{seconds:.1f} s CPU ({seconds / len(layout):.2f} s per grain)")
    table = pd.concat(tables, ignore_index=True)
    result = metrics(paired(table, references))
    sphere = sphere_errors(table, cfg["grains"]["sphere_radius_mm"])
    print(f"\nCPU s per grain (median over scans): {statistics.median(per_grain):.2f}   "
          f"paper {PAPER['s_per_grain_processing']} processing ({PAPER['s_per_grain_total']} with scanning)   "
          f"target {TARGET['s_per_grain_processing']}   ratio to target {statistics.median(per_grain) / TARGET['s_per_grain_processing']:.2f}")
    print("\ntrait     species   MAPE %   paper %   target %")
    for row in result.itertuples(index=False):
        if row.trait in ("l_mm", "w_mm", "h_mm", "S_mm2", "V_mm3"):
            print(f"{row.trait:9s} {row.species:8s} {row.mape_pct:7.2f}   {PAPER.get(row.trait, float('nan')):7.2f}"
                  f"   {TARGET[row.trait]:7.2f}")
    for scan in sphere["scans"]:
        print(f"\nsphere {scan['scan']}: S error {scan['S_error_pct']:+.2f} % (paper {PAPER['sphere_S']}, target "
              f"{TARGET['sphere_S']}), V error {scan['V_error_pct']:+.2f} % (paper {PAPER['sphere_V']}, target "
              f"{TARGET['sphere_V']})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
