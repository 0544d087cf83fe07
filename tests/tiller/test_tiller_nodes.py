"""Sheath starts and nodes on hand-built stem profiles."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from cereal3d.tiller import TillerParams
from cereal3d.tiller.organs import stem_nodes_s
from cereal3d.tiller.profile import (
    chromaticity, colour_change_s, nodes_at_sheath_starts, radius_step, sheath_start_s,
)
from fixtures.tiller_hand_built import tiller_params


def test_the_sheath_starts_where_the_stem_widens_a_little_not_where_a_leaf_lies_against_it():
    """Radius along the stem: 2 mm, then from s = 100 mm the sheath (2.5 mm); at s = 150 mm a blade
    lying against the stem doubles the apparent radius, and the radii scatter by half a millimetre
    (a stereo stem). The sheath starts at 100; the sharpest local step is the blade's."""
    rng = np.random.default_rng(0)
    s = np.sort(rng.uniform(0.0, 250.0, 5000))
    radius = np.where(s < 100.0, 2.0, 2.5) + np.where((s > 150.0) & (s < 175.0), 2.5, 0.0)
    radius = radius + rng.normal(0.0, 0.5, len(s))
    params = tiller_params()
    assert sheath_start_s(s, radius, 20.0, 230.0, params)[0] == pytest.approx(100.0, abs=5.0)
    upside_down = radius_step(250.0 - s, radius, 20.0, 230.0, params)  # the sharpest local narrowing
    assert upside_down == pytest.approx(250.0 - 150.0, abs=5.0)  # is the blade's edge, not the sheath's start
    assert sheath_start_s(s, np.where(s < 100.0, 2.0, 2.1) + rng.normal(0.0, 0.5, len(s)), 20.0, 230.0,
                          params)[0] is None  # a 5 % widening is no sheath


def test_the_sheath_starts_where_the_stem_changes_colour_not_where_it_is_shaded():
    """A pale culm (0.60, 0.62, 0.40) below s = 100 mm, a green sheath (0.35, 0.55, 0.25) above,
    under shading that halves the brightness from s = 150 on: the node is at 100. The shading
    alone, or a sheath of the culm's colour, is no colour change."""
    rng = np.random.default_rng(2)
    s = np.sort(rng.uniform(0.0, 250.0, 4000))
    culm, sheath = np.array([0.60, 0.62, 0.40]), np.array([0.35, 0.55, 0.25])
    shade = np.where(s < 150.0, 1.0, 0.5)[:, None]
    colors = np.where((s < 100.0)[:, None], culm, sheath) * shade
    colors = np.clip(colors + rng.normal(0.0, 0.02, colors.shape), 0.0, 1.0)
    params = tiller_params()
    assert colour_change_s(s, chromaticity(colors), 0.0, 250.0, params) == pytest.approx(100.0, abs=3.0)
    shaded_culm = np.clip(culm * shade + rng.normal(0.0, 0.02, colors.shape), 0.0, 1.0)
    assert colour_change_s(s, chromaticity(shaded_culm), 0.0, 250.0, params) is None
    ramp = culm + np.outer(s / 250.0, sheath - culm)  # the culm greening gradually along its length
    ramp = np.clip(ramp + rng.normal(0.0, 0.02, colors.shape), 0.0, 1.0)
    assert colour_change_s(s, chromaticity(ramp), 0.0, 250.0, params) is None
    any_shift = replace(params, sheath_colour_sharpness=0.0)
    assert colour_change_s(s, chromaticity(ramp), 0.0, 250.0, any_shift) is not None


def test_the_node_is_the_sheath_start_not_the_widening_where_the_blade_leaves_at_the_collar():
    """Collar at s = 250 mm; the sheath starts at 100 (radius 2 -> 2.5 mm, the stem's colour
    unchanged), and over the last 12 mm below the collar the blade's base widens the stem by half
    again, a sharper step: the node is at 100."""
    rng = np.random.default_rng(4)
    s = np.sort(rng.uniform(0.0, 250.0, 5000))
    radius = np.where(s < 100.0, 2.0, 2.5) * np.where(s > 238.0, 1.5, 1.0) + rng.normal(0.0, 0.05, len(s))
    chroma = chromaticity(np.clip(np.array([0.36, 0.5, 0.2]) + rng.normal(0.0, 0.02, (len(s), 3)), 0.0, 1.0))
    sheaths, flags = nodes_at_sheath_starts([], [], [250.0], 250.0, 3, s, radius, chroma, tiller_params())
    assert sheaths.nodes == [pytest.approx(100.0, abs=2.0)] and flags == {"nodes": (), "node_1": ()}


def test_a_sheath_nearly_as_long_as_the_longest_allowed_still_starts_at_its_node():
    """Collar at s = 400 mm and the sheath from s = 115 (285 mm, against max_sheath_mm 300): the
    stem below the node, its lower stretch, lies mostly beyond the longest sheath's reach. The
    search must still see enough of it to put the node at 115, not at the later, noisier
    widening at s = 250 (radius 2.5 -> 2.8 mm)."""
    rng = np.random.default_rng(5)
    s = np.sort(rng.uniform(0.0, 400.0, 8000))
    radius = np.where(s < 115.0, 2.0, 2.5) + np.where(s > 250.0, 0.3, 0.0) + rng.normal(0.0, 0.3, len(s))
    chroma = chromaticity(np.clip(np.array([0.36, 0.5, 0.2]) + rng.normal(0.0, 0.02, (len(s), 3)), 0.0, 1.0))
    params = replace(tiller_params(), max_sheath_mm=300.0)
    sheaths, _ = nodes_at_sheath_starts([], [], [400.0], 400.0, 3, s, radius, chroma, params)
    assert sheaths.nodes == [pytest.approx(115.0, abs=5.0)]


def _stem_below_the_flag_collar(rng: np.random.Generator, n: int = 6000) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Points of the stem's last 250 mm below the flag collar (at s = 250), the sheath from s = 120:
    arc lengths, distances from the axis scattered as on a stereo stem (1.5 mm, three times the
    sheath's widening), and colours (culm, then sheath) with shading."""
    s = np.sort(rng.uniform(0.0, 250.0, n))
    radius = np.where(s < 120.0, 2.0, 2.5) + rng.normal(0.0, 1.5, n)
    culm, sheath = np.array([0.36, 0.5, 0.2]), np.array([0.42, 0.56, 0.24])
    colors = np.where((s < 120.0)[:, None], culm, sheath) * rng.uniform(0.8, 1.2, (n, 1))
    return s, np.abs(radius), np.clip(colors + rng.normal(0.0, 0.02, colors.shape), 0.0, 1.0)


def _band(s: np.ndarray, at: float, params: TillerParams) -> np.ndarray:
    return np.abs(s - at) <= params.node_band_mm / 2


def test_node_1_is_a_dark_swelling_where_the_colours_mislead():
    """As on demo captures D01 and D02: the sheath's widening lost in the scatter, and a stretch
    of the culm (40-80 mm) half the colour of the wall behind it, which the colour test takes
    for the sheath's start. The node itself is a band both darker and wider than the stem either
    side (at s = 120): node 1 is there. A band only darker (a shadow) does not count as one."""
    rng = np.random.default_rng(6)
    params = tiller_params()
    s, radius, colors = _stem_below_the_flag_collar(rng)
    stained = (s > 40.0) & (s < 80.0)
    colors[stained] = 0.5 * colors[stained] + 0.5 * np.array([0.45, 0.45, 0.45])
    dark = colors * np.where(_band(s, 120.0, params), 0.7, 1.0)[:, None]
    assert colour_change_s(s, chromaticity(dark), 0.0, 250.0 - params.collar_fit_mm, params) == pytest.approx(
        80.0, abs=5.0)  # the premise: the colours mislead
    swollen = radius * np.where(_band(s, 120.0, params), 1.5, 1.0)
    sheaths, _ = stem_nodes_s(s, swollen, dark, [250.0], 250.0, params)
    assert sheaths.nodes[0] == pytest.approx(120.0, abs=params.node_band_mm)
    sheaths, _ = stem_nodes_s(s, radius, dark, [250.0], 250.0, params)
    assert abs(sheaths.nodes[0] - 120.0) > 20.0  # the shadow alone: the colours' (wrong) place or the widening's


def test_a_stem_too_noisy_to_say_where_its_sheath_starts_flags_the_first_internode():
    """The same stem, its radii scattered by 1.5 mm (three times the sheath's widening) and with a
    second widening of the same size 80 mm above the first: two places fit about as well, so
    node 1 is flagged sheath_start_ambiguous; with the scatter of a clean cloud it is not."""
    rng = np.random.default_rng(4)
    s = np.sort(rng.uniform(0.0, 250.0, 3000))
    chroma = chromaticity(np.clip(np.array([0.36, 0.5, 0.2]) + rng.normal(0.0, 0.02, (len(s), 3)), 0.0, 1.0))
    params = tiller_params()
    for scatter, doubtful in ((0.05, False), (1.5, True)):
        radius = 2.0 + 0.25 * (s >= 60.0) + 0.25 * (s >= 140.0) + rng.normal(0.0, scatter, len(s))
        _, flags = nodes_at_sheath_starts([], [], [250.0], 250.0, 3, s, radius, chroma, params)
        assert ("sheath_start_ambiguous" in flags["node_1"]) == doubtful and flags["nodes"] == ()


def test_a_sheath_whose_blade_is_lost_counts_as_a_leaf_so_the_leaves_below_keep_their_numbers():
    """Collars found at s = 600 (the flag leaf, its sheath from node 1 at 450) and at 60; between
    them, leaf 2's sheath (160 to 300 mm, radius 2 -> 2.5 mm) without its blade. It is taken for a
    leaf: its collar at 300 joins the collars, flagged as bladeless, and its node is found at 160,
    so the leaf at 60 is leaf 3. With the radii scattered by 2 mm (four times the widening) it fits
    less well: the numbering from leaf 2 on is put in doubt instead. The same stem without that
    sheath has two leaves, as found, at either scatter."""
    rng = np.random.default_rng(6)
    s = np.sort(rng.uniform(0.0, 700.0, 14000))
    chroma = chromaticity(np.clip(np.array([0.36, 0.5, 0.2]) + rng.normal(0.0, 0.02, (len(s), 3)), 0.0, 1.0))
    flag_sheath = (s >= 450.0) & (s < 600.0)
    cases = [(True, 0.1, [600.0, 300.0, 60.0], [1], []), (False, 0.1, [600.0, 60.0], [], []),
             (True, 2.0, [600.0, 60.0], [], [1]), (False, 2.0, [600.0, 60.0], [], [])]
    for bladeless_sheath, scatter, collars, lost, doubtful in cases:
        wide = flag_sheath | (bladeless_sheath & (s >= 160.0) & (s < 300.0))
        radius = np.where(wide, 2.5, 2.0) + rng.normal(0.0, scatter, len(s))
        sheaths, _ = nodes_at_sheath_starts([], [], [600.0, 60.0], 700.0, 3, s, radius, chroma, tiller_params())
        assert sheaths.collars == pytest.approx(collars, abs=4.0) and sheaths.bladeless == lost
        assert sheaths.doubtful == doubtful
        assert sheaths.nodes[0] == pytest.approx(450.0, abs=3.0 if scatter < 1.0 else 12.0)
        if lost:
            assert sheaths.nodes[1] == pytest.approx(160.0, abs=3.0)
