"""Synthetic grain scans: layout, truth, concavity, scanner properties, touching pairs, seed."""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import numpy as np
import open3d as o3d
import pandas as pd
import pytest
import yaml
from scipy.spatial import ConvexHull, cKDTree

from cereal3d.grains.stage import GRID, StageLayout
from cereal3d.grains.traits import principal_frame, solid_traits, traits_from_mesh
from cereal3d.simulate.grain_batch import (
    SHEET_COLUMNS,
    GrainDemoConfig,
    write_grain_batch,
    write_grain_scan,
)
from cereal3d.simulate.grain_separability import stated_separability
from cereal3d.simulate.grain_shapes import VarietySpec, draw_grain, grain_mesh
from fixtures.defaults import default_config

CONFIG = default_config()
SEED = 7


def _small_config() -> dict[str, Any]:
    """The default demo.grains with one rice variety (half of its grains unfilled)."""
    cfg = copy.deepcopy(CONFIG)
    grains = cfg["demo"]["grains"]
    grains["varieties"] = {"R03": {**grains["varieties"]["R03"], "unfilled_fraction": 0.5}}
    grains["touching"]["variety"] = grains["panel"]["variety"] = "R03"
    return cfg


@pytest.fixture(scope="module")
def batch(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, pd.DataFrame]:
    """R03_1, R03_touching and sphere (about 20 s)."""
    out = tmp_path_factory.mktemp("grain_batch")
    return out, write_grain_batch(out, _small_config(), SEED)


def _stage_points(out: Path, scan: str) -> tuple[np.ndarray, np.ndarray]:
    """A scan's points moved back into stage coordinates with the truth transform, and labels."""
    cloud = (
        o3d.t.io.read_point_cloud(str(out / f"{scan}.ply")).point.positions.numpy().astype(float)
    )
    transform = np.array(
        yaml.safe_load((out / "truth" / f"{scan}.json").read_text())["stage_to_scanner"]
    )
    labels = np.load(out / "truth" / f"{scan}_points.npy")
    return (cloud - transform[:3, 3]) @ transform[:3, :3], labels


DEMO = GrainDemoConfig.from_config(
    CONFIG["demo"]["grains"], StageLayout.from_config(CONFIG["grains"]["layout"])
)
UNFILLED = DEMO.unfilled


def _variety(name: str) -> VarietySpec:
    return DEMO.varieties[name]


def test_sheet_lists_every_scan_with_its_label_and_manual_tables(batch) -> None:
    out, sheet = batch
    assert tuple(sheet.columns) == SHEET_COLUMNS
    assert list(sheet["scan"]) == ["R03_1", "R03_touching", "sphere"]
    assert list(sheet["layout"]) == ["grid", "grid", "single"]
    assert list(sheet["fixture_depth_mm"]) == [f"{DEMO.fixture.nominal_depth_mm:g}"] * 2 + [""]
    for row in sheet.itertuples():
        truth = pd.read_csv(out / "truth" / f"{row.scan}.tsv", sep="\t", keep_default_na=False)
        manual = pd.read_csv(row.manual, sep="\t")
        labels = pd.read_csv(row.labels, sep="\t", keep_default_na=False)
        assert list(manual["position"]) == list(truth["position"]) == list(labels["position"])
        assert list(labels["filled"]) == list(truth["filled"])
        error = (manual - truth[manual.columns]).drop(columns="position")
        assert error.abs().to_numpy().max() < 0.06  # micrometer readings: 0.01 mm sd, to 0.01 mm
        if len(manual) > 1:
            assert 0.005 < error.to_numpy().std() < 0.02
    assert set(pd.read_csv(out / "truth" / "R03_1.tsv", sep="\t")["filled"]) == {
        "filled",
        "unfilled",
    }


def test_plate_holds_25_grains_at_their_layout_positions(batch) -> None:
    out, _ = batch
    points, labels = _stage_points(out, "R03_1")
    layout = StageLayout.from_config(CONFIG["grains"]["layout"]).positions(GRID)
    assert 300_000 < len(points) < 1_000_000
    for cell in layout.itertuples():
        grain = points[labels == cell.position]
        assert len(grain) > 600, cell.position
        assert np.allclose(
            grain[:, :2].mean(axis=0), [cell.x_mm, cell.y_mm], atol=1.0
        ), cell.position
    assert set(np.unique(labels)) == set(range(-1, 26))
    # The cloud is not in stage coordinates as written: the plate's normal is turned away from z.
    raw = o3d.t.io.read_point_cloud(str(out / "R03_1.ply")).point.positions.numpy()
    plate = raw[labels == 0].astype(float)
    normal = np.linalg.svd(plate - plate.mean(axis=0), full_matrices=False)[2][2]
    assert abs(normal[2]) < 0.999


def test_each_grain_bottom_is_hidden_by_its_holder(batch) -> None:
    out, _ = batch
    points, labels = _stage_points(out, "R03_1")
    truth = pd.read_csv(out / "truth" / "R03_1.tsv", sep="\t")
    fixture = CONFIG["demo"]["grains"]["fixture"]
    low, high = fixture["hidden_depth_mm"]
    assert truth["hidden_depth_mm"].between(low, high).all()
    assert truth["hidden_depth_mm"].std() > 0.2 * (high - low)  # drawn per grain (uniform: 0.29)
    for grain in truth.itertuples():
        lowest = points[labels == grain.position, 2].min()
        # nothing below the holder's top is seen (noise 0.05 mm: 4 sd)
        assert lowest > fixture["holder_height_mm"] - 0.2, grain.position


def test_touching_pairs_really_touch(batch) -> None:
    out, _ = batch
    points, labels = _stage_points(out, "R03_touching")
    truth = pd.read_csv(out / "truth" / "R03_touching.tsv", sep="\t").set_index("position")
    spacing = CONFIG["demo"]["grains"]["scanner"]["point_spacing_mm"]
    for moved, neighbour in CONFIG["demo"]["grains"]["touching"]["pairs"]:
        assert (
            truth.loc[moved, "touching"] == neighbour and truth.loc[neighbour, "touching"] == moved
        )
        gap = cKDTree(points[labels == neighbour]).query(points[labels == moved])[0].min()
        assert gap < spacing
        layout = (
            StageLayout.from_config(CONFIG["grains"]["layout"])
            .positions(GRID)
            .set_index("position")
        )
        moved_by = np.hypot(
            *(
                truth.loc[moved, ["x_mm", "y_mm"]].to_numpy()
                - layout.loc[moved, ["x_mm", "y_mm"]].to_numpy()
            )
        )
        assert moved_by > 10.0
    # On the ordinary plate no two grains come within 10 mm of each other.
    points, labels = _stage_points(out, "R03_1")
    grain = labels > 0
    tree = cKDTree(points[grain])
    pairs = tree.query_pairs(10.0, output_type="ndarray")
    own = labels[grain]
    assert (own[pairs[:, 0]] == own[pairs[:, 1]]).all()


def test_spacing_and_noise_as_configured(batch) -> None:
    out, _ = batch
    scanner = CONFIG["demo"]["grains"]["scanner"]
    sphere_cfg = CONFIG["demo"]["grains"]["sphere"]
    points, labels = _stage_points(out, "sphere")
    truth = pd.read_csv(out / "truth" / "sphere.tsv", sep="\t").iloc[0]
    radius = sphere_cfg["radius_mm"]
    centre_z = sphere_cfg["ring_height_mm"] + radius - truth["hidden_depth_mm"]
    residual = np.linalg.norm(points[labels == 1] - [0, 0, centre_z], axis=1) - radius
    # noise along the normal plus the views' registration error
    assert scanner["noise_mm"] <= residual.std() < 1.25 * scanner["noise_mm"]
    assert abs(np.median(residual)) < 0.01
    # On a clear patch of plate, one point per spacing squared.
    patch = points[
        (labels == 0) & (points[:, 0] > 12) & (points[:, 0] < 16) & (np.abs(points[:, 1]) < 4)
    ]
    density = len(patch) / (4 * 8)
    assert density == pytest.approx(1 / scanner["point_spacing_mm"] ** 2, rel=0.1)
    assert truth["hidden_depth_mm"] == pytest.approx(2.0)
    assert truth["V_mm3"] == pytest.approx(4 / 3 * np.pi * radius**3, rel=5e-4)
    assert truth["S_mm2"] == pytest.approx(4 * np.pi * radius**2, rel=5e-4)


def test_scan_is_deterministic_from_the_seed(batch, tmp_path: Path) -> None:
    out, _ = batch
    specs = GrainDemoConfig.from_config(
        _small_config()["demo"]["grains"], StageLayout.from_config(CONFIG["grains"]["layout"])
    ).scan_specs()
    write_grain_scan(tmp_path / "same", "sphere", specs["sphere"], SEED)
    write_grain_scan(tmp_path / "other", "sphere", specs["sphere"], SEED + 1)
    original = (out / "sphere.ply").read_bytes()
    assert (tmp_path / "same" / "sphere.ply").read_bytes() == original
    assert (tmp_path / "other" / "sphere.ply").read_bytes() != original


@pytest.mark.parametrize(
    "name, filled", [("R01", True), ("R06", True), ("R01", False), ("W01", True), ("M01", True)]
)
def test_true_traits_match_the_drawn_size_within_1_percent(name: str, filled: bool) -> None:
    shape = draw_grain(_variety(name), filled, UNFILLED, np.random.default_rng(3))
    traits = traits_from_mesh(*grain_mesh(shape))
    # by definition w >= h: a grain drawn thicker than wide is measured with the two swapped
    drawn = sorted((shape.length_mm, shape.width_mm, shape.thickness_mm), reverse=True)
    assert [traits["l_mm"], traits["w_mm"], traits["h_mm"]] == pytest.approx(drawn, rel=0.01)


def test_unfilled_and_wheat_grains_are_concave() -> None:
    rng = np.random.default_rng(5)

    def hull_excess(name: str, filled: bool) -> float:
        vertices, triangles = grain_mesh(draw_grain(_variety(name), filled, UNFILLED, rng))
        local = principal_frame(vertices, triangles).to_frame(vertices)
        return ConvexHull(local).volume / solid_traits(local, triangles)[3] - 1

    assert min(hull_excess("R01", False) for _ in range(10)) > 0.003
    assert min(hull_excess("R06", False) for _ in range(10)) > 0.003
    assert hull_excess("W01", True) > 0.03
    assert max(hull_excess("R01", True) for _ in range(5)) < 0.0005


def test_stated_separability_is_of_the_papers_order() -> None:
    accuracy = stated_separability(DEMO.varieties, UNFILLED, 80, seed=1)
    # paper: varieties 47 %, indica / japonica 99.8 %, filled / unfilled ~90 %
    assert 0.35 < accuracy["variety"] < 0.60
    assert accuracy["subspecies"] > 0.98
    assert 0.80 < accuracy["filled"] < 0.96
