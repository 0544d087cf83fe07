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
    result = measure_scan(simulated.points_mm.astype(float), layout, default_params(), scan)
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


@pytest.mark.xfail(strict=True, reason="not reached yet: over the demo plates (bench/grains.py) L/W/T "
                                        "MAPE 5.4/1.5/1.7 %, S 4.2 %, V 4.4 % (the hidden tip is placed "
                                        "by a symmetric profile; rice widths ~2 % wide)")
def test_issue_targets_on_the_touching_plate(touching):
    mape = {t: float((touching[t] / touching[f"{t}_true"] - 1).abs().mean() * 100)
            for t in ("l_mm", "w_mm", "h_mm", "S_mm2", "V_mm3")}
    assert mape["l_mm"] <= 0.5 and mape["w_mm"] <= 0.5 and mape["h_mm"] <= 1.0
    assert mape["S_mm2"] <= 1.0 and mape["V_mm3"] <= 1.0
