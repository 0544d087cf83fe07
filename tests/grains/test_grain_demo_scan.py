"""The grain stage end to end on simulated scans (cereal3d.simulate): the touching-pairs plate
and the reference sphere, against their truth."""

import pytest

from cereal3d.grains.measure import measure_scan
from cereal3d.grains.stage import StageLayout
from cereal3d.simulate.grain_batch import GrainDemoConfig, scan_rng
from cereal3d.simulate.grain_scans import simulate_grain_scan
from fixtures.grain_scenes import default_params
from fixtures.defaults import default_config

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def demo():

    cfg = default_config()
    stage = StageLayout.from_config(cfg["grains"]["layout"])
    return stage, GrainDemoConfig.from_config(cfg["demo"]["grains"], stage).scan_specs(), cfg["demo"]["seed"]


def _measure(demo, scan):
    stage, specs, seed = demo
    simulated = simulate_grain_scan(specs[scan], scan_rng(seed, scan))
    layout = stage.positions(specs[scan].layout_name)
    depth = specs[scan].fixture.nominal_depth_mm if specs[scan].variety else None  # as the demo sheet
    result = measure_scan(simulated.points_mm.astype(float), layout, default_params(), scan, fixture_depth_mm=depth)
    return result.traits.merge(simulated.truth, on="position", suffixes=("", "_true"))


@pytest.fixture(scope="module")
def touching(demo):
    return _measure(demo, "R03_touching")


def test_every_grain_of_the_touching_plate_found_and_matched(touching):
    assert len(touching) == 25 and touching["l_mm"].notna().all()
    pairs = touching[touching["touching"] > 0]  # truth: the partner of each touching grain
    assert len(pairs) == 4 and pairs["flags"].str.contains("split_from_touching").all()
    # each position holds its own grain (the displaced one is the grain that was moved)
    assert (pairs["flags"].str.contains("displaced") == pairs["position"].isin([8, 17])).all()
    error = (touching["l_mm"] / touching["l_mm_true"] - 1).abs()
    assert error[touching["touching"] == 0].max() < 0.08
    assert error[touching["touching"] > 0].max() < 0.10  # the split shaves a little off the contact


def test_reference_sphere_area_and_volume_within_half_a_percent(demo):
    sphere = _measure(demo, "sphere").iloc[0]
    assert abs(sphere["S_mm2"] / sphere["S_mm2_true"] - 1) < 0.005
    assert abs(sphere["V_mm3"] / sphere["V_mm3_true"] - 1) < 0.005


def _mape(touching, trait: str) -> float:
    return float((touching[trait] / touching[f"{trait}_true"] - 1).abs().mean() * 100)


def test_surface_area_and_volume_within_one_percent_on_the_touching_plate(touching):
    assert _mape(touching, "S_mm2") <= 1.0
    assert _mape(touching, "V_mm3") <= 1.0


@pytest.mark.xfail(strict=True, reason="not reached yet: on this plate l/w/h MAPE 0.97/1.87/2.02 % "
                                        "(targets 0.5/0.5/1.0 %), all three biased long/wide: the "
                                        "scanner's noise left in the surface raises its largest "
                                        "vertices, along the blunt rice grains' long flat sides "
                                        "(~0.02 mm each) and over the flat tip cap (~0.045 mm)")
def test_length_width_thickness_targets_on_the_touching_plate(touching):
    assert _mape(touching, "l_mm") <= 0.5 and _mape(touching, "w_mm") <= 0.5 and _mape(touching, "h_mm") <= 1.0
