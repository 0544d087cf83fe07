"""The demo batch of grain scans: its settings (demo.grains in config/demo.yaml) and the files it writes.

Per scan, under the batch folder: `{scan}.ply` (the merged cloud, binary PLY, mm), what a lab
records by hand, `labels/{scan}.tsv` (position, filled) and `manual/{scan}.tsv` (position, l_mm,
w_mm, h_mm as a micrometer reads them), and the truth that only simulation, evaluation, bench and
tests read: `truth/{scan}.tsv` (one row per grain: position, label, pose and the 25 true traits),
`truth/{scan}.json` (the stage-to-scanner transform) and `truth/{scan}_points.npy` (each point's
grain position, 0 for the stage and holders, -1 for outliers). `grain_scans.tsv` is the batch's
sheet in the format of config/grain_scans.tsv.

Truth columns besides the label and the 25 traits: `hidden_depth_mm` (how deep the grain's lowest
point lies below its holder's top), `tilt_deg` (from vertical), `turn_deg` (about its own axis),
`x_mm`, `y_mm` (where it stands on the stage: its position, or off it for a grain moved to touch
a neighbour), `touching` (the position it touches, 0 for none), `crease_depth`, `dent_depth` (its
shape's features as fractions of the half thickness, 0 for none). The traits are measured with
`cereal3d.grains.traits.traits_from_mesh` on the whole true mesh, hidden bottom included.

The landrace panel's plates (`panel_L001`, ...: cereal3d/simulate/grain_panel.py) are written the
same way by `write_panel_scan`, from the population's truth; they are rows of the sheet with their
landrace, and not part of `write_grain_batch`.
"""

from __future__ import annotations

import zlib
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import open3d as o3d
import pandas as pd

from cereal3d.grains.stage import StageLayout
from cereal3d.grains.traits import TRAIT_COLUMNS
from cereal3d.io import atomic_path, write_json, write_tsv
from cereal3d.simulate.grain_panel import GrainPanelConfig, landrace_variety, panel_scan_spec
from cereal3d.simulate.grain_scans import GrainScanSpec, ScannerConfig, simulate_grain_scan
from cereal3d.simulate.grain_shapes import UnfilledSpec, VarietySpec
from cereal3d.simulate.grain_stage import FixtureConfig, SphereConfig, TouchingConfig

#: Columns of the batch's sheet (config/grain_scans.tsv).
SHEET_COLUMNS = (
    "scan",
    "ply",
    "species",
    "variety",
    "subspecies",
    "layout",
    "fixture_depth_mm",
    "labels",
    "manual",
    "landrace",
)

#: Columns of a scan's truth table before the 25 traits.
TRUTH_COLUMNS = (
    "scan",
    "position",
    "row",
    "column",
    "species",
    "variety",
    "subspecies",
    "filled",
    "hidden_depth_mm",
    "tilt_deg",
    "turn_deg",
    "x_mm",
    "y_mm",
    "touching",
    "crease_depth",
    "dent_depth",
)

#: Standard deviation of a micrometer reading (the manual tables).
MICROMETER_SD_MM = 0.01


@dataclass(frozen=True)
class GrainDemoConfig:
    """The demo.grains section of the config (see config/README.md) with the stage layout."""

    plates_per_variety: int
    varieties: Mapping[str, VarietySpec]
    unfilled: UnfilledSpec
    scanner: ScannerConfig
    fixture: FixtureConfig
    touching: TouchingConfig | None
    sphere: SphereConfig | None
    layout: StageLayout
    panel: GrainPanelConfig | None

    @classmethod
    def from_config(cls, cfg: Mapping[str, Any], layout: StageLayout) -> GrainDemoConfig:
        touching = cfg["touching"]
        varieties = {
            name: VarietySpec.from_config(v, cfg["size_correlation"])
            for name, v in cfg["varieties"].items()
        }
        outside = [
            p for pair in touching["pairs"] for p in pair if not 1 <= p <= layout.n_positions
        ]
        if touching["enabled"] and outside:
            raise ValueError(
                f"config demo.grains.touching.pairs: positions {outside} are not on the stage "
                f"(1 .. {layout.n_positions})"
            )
        if touching["enabled"] and touching["variety"] not in varieties:
            raise ValueError(
                f"config demo.grains.touching.variety {touching['variety']!r} is not one of "
                f"demo.grains.varieties ({', '.join(varieties)})"
            )
        return cls(
            plates_per_variety=int(cfg["plates_per_variety"]),
            varieties=varieties,
            unfilled=UnfilledSpec.from_config(cfg["unfilled"]),
            scanner=ScannerConfig(**cfg["scanner"]),
            fixture=FixtureConfig(
                **{k: tuple(v) if isinstance(v, list) else v for k, v in cfg["fixture"].items()}
            ),
            touching=(
                TouchingConfig(
                    str(touching["variety"]),
                    tuple(tuple(p) for p in touching["pairs"]),
                    float(touching["gap_mm"]),
                )
                if touching["enabled"]
                else None
            ),
            sphere=(
                SphereConfig(**{k: v for k, v in cfg["sphere"].items() if k != "enabled"})
                if cfg["sphere"]["enabled"]
                else None
            ),
            layout=layout,
            panel=(GrainPanelConfig.from_config(cfg["panel"], varieties)
                   if cfg["panel"]["enabled"] else None),
        )

    def scan_specs(self) -> dict[str, GrainScanSpec]:
        """Every scan of the batch by name: `{variety}_{k}` plates, `{variety}_touching`, `sphere`."""
        specs = {}
        common = dict(
            layout=self.layout, scanner=self.scanner, fixture=self.fixture, unfilled=self.unfilled
        )
        for name, variety in self.varieties.items():
            for k in range(1, self.plates_per_variety + 1):
                specs[f"{name}_{k}"] = GrainScanSpec(name, variety, **common)
        if self.touching is not None:
            specs[f"{self.touching.variety}_touching"] = GrainScanSpec(
                self.touching.variety,
                self.varieties[self.touching.variety],
                **common,
                touching=self.touching,
            )
        if self.sphere is not None:
            specs["sphere"] = GrainScanSpec(
                f"sphere_r{self.sphere.radius_mm:g}mm", None, **common, sphere=self.sphere
            )
        return specs


    def panel_spec(self, landrace: str, truth: pd.Series,
                   traits: Mapping[str, Mapping[str, Any]]) -> GrainScanSpec:
        """A landrace's panel plate from its row of population/truth/traits.tsv (`truth`) and the
        population's trait models (demo.population.traits)."""
        variety = landrace_variety(self.varieties[self.panel.variety], truth, traits,
                                   self.panel.unfilled_fraction)
        template = GrainScanSpec(landrace, variety, layout=self.layout, scanner=self.scanner,
                                 fixture=self.fixture, unfilled=self.unfilled)
        return panel_scan_spec(template, self.panel)


def scan_rng(seed: int, scan: str) -> np.random.Generator:
    """One generator per scan, from the demo seed and the scan's name (not its place in the batch)."""
    return np.random.default_rng([seed, zlib.crc32(scan.encode())])


def write_grain_scan(
    out_dir: str | Path, scan: str, spec: GrainScanSpec, seed: int
) -> dict[str, str]:
    """Simulate one scan and write its files (see the module doc); returns its sheet row."""
    out = Path(out_dir)
    result = simulate_grain_scan(spec, scan_rng(seed, scan))
    cloud = o3d.t.geometry.PointCloud(o3d.core.Tensor(result.points_mm))
    with atomic_path(out / f"{scan}.ply") as tmp:
        if not o3d.t.io.write_point_cloud(str(tmp), cloud, write_ascii=False):
            raise OSError(f"could not write {out / f'{scan}.ply'}")
    truth = result.truth.assign(scan=scan)[list(TRUTH_COLUMNS) + list(TRAIT_COLUMNS)]
    write_tsv(out / "truth" / f"{scan}.tsv", truth)
    write_json(
        out / "truth" / f"{scan}.json",
        {
            "scan": scan,
            "units": "mm",
            "layout": spec.layout_name,
            "stage_to_scanner": result.stage_to_scanner.tolist(),
            "n_points": len(result.points_mm),
        },
    )
    with atomic_path(out / "truth" / f"{scan}_points.npy") as tmp:
        with open(tmp, "wb") as handle:
            np.save(handle, result.point_labels)
    write_tsv(out / "labels" / f"{scan}.tsv", truth[["position", "filled"]])
    rng = np.random.default_rng([seed, zlib.crc32(scan.encode()), 1])
    manual = truth[["position", "l_mm", "w_mm", "h_mm"]].copy()
    for column in ("l_mm", "w_mm", "h_mm"):
        manual[column] = (manual[column] + rng.normal(0, MICROMETER_SD_MM, len(manual))).round(2)
    write_tsv(out / "manual" / f"{scan}.tsv", manual)
    return sheet_row(out, scan, spec)


def write_panel_scan(out_dir: str | Path, scan: str, landrace: str, spec: GrainScanSpec,
                     seed: int) -> dict[str, str]:
    """Simulate and write one landrace's panel plate (`GrainDemoConfig.panel_spec`); its sheet row."""
    return {**write_grain_scan(out_dir, scan, spec, seed), "landrace": landrace}


def sheet_row(out_dir: str | Path, scan: str, spec: GrainScanSpec) -> dict[str, str]:
    """The sheet row (SHEET_COLUMNS) of a scan written under `out_dir` by `write_grain_scan`."""
    out = Path(out_dir)
    variety = spec.variety
    return {
        "scan": scan,
        "ply": str(out / f"{scan}.ply"),
        "species": variety.species if variety else "reference",
        "variety": spec.variety_name,
        "subspecies": variety.subspecies if variety else "",
        "layout": spec.layout_name,
        "fixture_depth_mm": f"{spec.fixture.nominal_depth_mm:g}" if variety else "",
        "labels": str(out / "labels" / f"{scan}.tsv"),
        "manual": str(out / "manual" / f"{scan}.tsv"),
        "landrace": "",
    }


def write_grain_batch(out_dir: str | Path, cfg: Mapping[str, Any], seed: int) -> pd.DataFrame:
    """Write the whole demo batch from a config (its `demo.grains` and `grains.layout` sections)
    and its sheet `{out_dir}/grain_scans.tsv`; returns the sheet."""
    specs = _demo_config(cfg).scan_specs()
    rows = [write_grain_scan(out_dir, scan, spec, seed) for scan, spec in specs.items()]
    sheet = pd.DataFrame(rows, columns=list(SHEET_COLUMNS))
    write_tsv(Path(out_dir) / "grain_scans.tsv", sheet)
    return sheet


def _demo_config(cfg: Mapping[str, Any]) -> GrainDemoConfig:
    layout = StageLayout.from_config(cfg["grains"]["layout"])
    return GrainDemoConfig.from_config(cfg["demo"]["grains"], layout)
