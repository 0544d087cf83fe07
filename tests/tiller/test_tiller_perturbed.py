"""Same cloud, slightly perturbed, same traits: every trait of two perturbed copies of a model
stays within the issue's tolerance (3 % for lengths, 5 degrees for angles) of the other copy's
and of the truth, or is flagged."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from cereal3d.tiller import measure_auto
from cereal3d.tiller.landmarks import traits_from_landmarks
from conftest import small_capture_config
from fixtures.tiller_clouds import CloudNoise, simulated_scene_cloud
from test_tiller_auto import ERECT_FLAG_LEAF
from fixtures.perturb import perturbed
from fixtures.tiller_hand_built import CONFIG_AUTO, tiller_params


def within(name: str, value: float, reference: float, truth: float) -> bool:
    return abs(value - reference) <= (5.0 if name.endswith("_deg") else 0.03 * truth)


@pytest.mark.parametrize("traits, seed, density", [("small capture", 2, 0.4), ("erect flag leaf", 2, 0.8)])
def test_every_trait_of_a_perturbed_model_stays_within_tolerance_or_is_flagged(traits, seed, density):
    """Two copies of a simulated model: one with 0.1 mm of jitter, one with 90 % of its points,
    both in shuffled order (each also shifts where the skeleton's slices fall). The small
    capture's tiller is an easy one: its five slicings' readings lie within 1.5 % or 1.9 degrees
    of each other. The erect flag leaf (the demo's D01 tiller) touching the panicle is a hard
    one: on this draw the first slicing's flag leaf is 22 % short on one copy and 14 % short on
    the other, its slicings' readings range from 22 % short to 33 % long, and it is flagged
    slicing_unstable; the first slicing's panicle is 4.3 % and 2.1 % long, the median of the
    slicings 1.6 % and 2.1 %."""
    settings = small_capture_config()
    cloud = simulated_scene_cloud(np.random.default_rng(seed),
                                  ERECT_FLAG_LEAF if traits == "erect flag leaf" else settings["traits"],
                                  settings["capture"], replace(CloudNoise(), density_per_mm2=density))
    truth = traits_from_landmarks(cloud.landmarks)
    params = tiller_params(clamp_grip_mm=12.0, slicing_check_phases_mm=tuple(CONFIG_AUTO["slicing_check"]["slicing_check_phases_mm"]))
    rng = np.random.default_rng(7)
    runs = [measure_auto(*perturbed(cloud.points_mm, cloud.colors / 255.0, rng, jitter, keep), params, traits)
            for jitter, keep in ((0.1, 1.0), (0.0, 0.9))]
    for name, expected in truth.items():
        a, b = (run.traits[name] for run in runs)
        for trait in (a, b):
            assert trait.flags or within(name, trait.value, expected, expected), (name, trait, expected)
        assert a.flags or b.flags or within(name, a.value, b.value, expected), (name, a, b)
        assert a.spread is not None and b.spread is not None
