"""The panicle on hand-built clouds and profiles: its tip, its base, and what a missing one makes doubtful."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from cereal3d.tiller.landmarks import traits_from_landmarks
from cereal3d.tiller import measure_auto
from cereal3d.tiller.panicle import panicle_start_s, panicle_tip, tip_under_leaf
from cereal3d.tiller.profile import chromaticity, panicle_base_s
from fixtures.tiller_clouds import LeafSpec, SceneSpec, TillerSpec, make_scene
from fixtures.tiller_hand_built import tiller_params


def test_the_panicle_tip_is_its_far_end_not_a_branch_curving_past_the_apex_nor_a_stray_point():
    """A rachis of 200 mm with branches every 20 mm, shorter towards the apex; the top one curves
    on 12 mm past the apex, and one stray point lies 60 mm beyond. The tip found is within 2 % of
    the 200 mm; the farthest point would be 30 % out."""
    rng = np.random.default_rng(3)
    base = np.zeros(3)
    z = rng.uniform(0.0, 200.0, 3000)
    parts = [np.column_stack([rng.normal(0.0, 0.5, (len(z), 2)), z])]
    for k, z0 in enumerate(np.arange(20.0, 200.0, 20.0)):
        length = 80.0 * (1.0 - z0 / 250.0)
        t = rng.uniform(0.0, length, 300)
        azimuth = 2.4 * k
        out = np.array([np.cos(azimuth), np.sin(azimuth), 0.0])
        parts.append(z0 * np.array([0.0, 0.0, 1.0]) + np.outer(t * np.sin(np.radians(25.0)), out)
                     + np.outer(t * np.cos(np.radians(25.0)), [0.0, 0.0, 1.0]))
    curl = np.linspace(0.0, 1.0, 60)[:, None]
    parts.append(np.hstack([6.0 * curl, np.zeros_like(curl), 190.0 + 22.0 * curl]))  # the top branch, to z = 212
    parts.append(np.array([[0.0, 0.0, 260.0]]))
    panicle = np.vstack(parts)
    tip = panicle_tip(panicle, base, tiller_params())
    assert np.linalg.norm(tip - base) == pytest.approx(200.0, rel=0.02)
    assert tip[2] > 190.0  # towards the apex


def test_a_leaf_hanging_on_past_the_panicle_tip_makes_the_tip_uncertain():
    """The panicle runs from z = 0 to z = 200 mm, 40 mm across; a blade alongside it 15 mm from its
    line that goes on to z = 300 may hide the panicle's end, one 60 mm away or ending before the
    tip does not."""
    params = tiller_params()
    base, tip = np.zeros(3), np.array([0.0, 0.0, 200.0])
    rng = np.random.default_rng(1)
    r, phi = rng.uniform(0.0, 20.0, 2000), rng.uniform(0.0, 2 * np.pi, 2000)
    panicle = np.column_stack([r * np.cos(phi), r * np.sin(phi), rng.uniform(0.0, 200.0, 2000)])
    z = np.linspace(100.0, 300.0, 200)[:, None]
    alongside = np.hstack([np.full_like(z, 15.0), np.zeros_like(z), z])
    assert tip_under_leaf(alongside, panicle, base, tip, params)
    assert not tip_under_leaf(alongside + [45.0, 0.0, 0.0], panicle, base, tip, params)
    assert not tip_under_leaf(alongside[alongside[:, 2] < 195.0], panicle, base, tip, params)


def test_a_flag_leaf_lying_against_the_panicle_flags_the_traits_its_contact_makes_uncertain():
    """A flag leaf at 6 degrees, straight and flat, runs into the panicle's branches: the skeleton
    may hand a part of either to the other, so the flag leaf's traits and the panicle's tip carry
    leaf_touches_panicle; the lower leaves' angles do not (the clean bent tiller has no flag at all)."""
    base = TillerSpec()
    flag = LeafSpec(sheath_mm=200.0, blade_mm=290.0, width_mm=16.0, angle_deg=6.0, azimuth_deg=0.0,
                    droop_deg_per_100mm=0.0, twist_deg=0.0)
    scene = make_scene(np.random.default_rng(5), SceneSpec(tiller=replace(base, leaves=(flag, *base.leaves[1:]))))
    traits = measure_auto(scene.points_mm, scene.colors / 255.0, tiller_params(), "erect flag leaf").traits
    touched = {name for name, trait in traits.items() if "leaf_touches_panicle" in trait.flags}
    assert touched == {"flag_leaf_length_cm", "flag_leaf_angle_deg", "panicle_length_cm", "tiller_length_cm"}


def test_the_panicle_starts_at_the_first_close_pair_of_branches():
    params = tiller_params()  # min_panicle_branches 2 within collar_fit_mm 30
    assert panicle_start_s([400.0, 700.0, 1000.0, 1020.0, 1040.0], params) == 1000.0
    assert panicle_start_s([400.0, 700.0], params) == np.inf


def _peduncle(rng: np.random.Generator, panicle_from_mm: float, rachis_ratio: float, panicle_rgb: np.ndarray
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Arc lengths, radii and chromaticities of points on a peduncle (radius 1.7 mm, green) that
    becomes the panicle (radius x `rachis_ratio`, colour `panicle_rgb`) at `panicle_from_mm`."""
    s = np.sort(rng.uniform(0.0, 200.0, 4000))
    radius = np.where(s < panicle_from_mm, 1.7, 1.7 * rachis_ratio) + rng.normal(0.0, 0.05, len(s))
    rgb = np.where((s < panicle_from_mm)[:, None], np.array([0.36, 0.5, 0.2]), panicle_rgb)
    return s, radius, chromaticity(np.clip(rgb + rng.normal(0.0, 0.02, rgb.shape), 0.0, 1.0))


def test_the_panicle_base_is_where_the_colour_changes_even_when_its_first_branch_is_not_seen():
    """The panicle starts at s = 100 mm, where the peduncle turns the panicle's colour; its lowest
    branches lie against the flag leaf, so the first branching seen is at 160. The base is at 100,
    where the colour changes; without a colour change it is where the peduncle narrows to the
    rachis within collar_fit_mm before the first branching; with neither, the first branching,
    flagged."""
    params = tiller_params()
    rng = np.random.default_rng(5)
    pale = np.array([0.5, 0.55, 0.25])
    s, radius, chroma = _peduncle(rng, 100.0, 1.0, pale)
    assert panicle_base_s(s, radius, chroma, 10.0, 160.0, params) == (pytest.approx(100.0, abs=3.0), ())
    s, radius, chroma = _peduncle(rng, 140.0, 0.6, np.array([0.36, 0.5, 0.2]))
    assert panicle_base_s(s, radius, chroma, 10.0, 160.0, params) == (pytest.approx(140.0, abs=2.0), ())
    s, radius, chroma = _peduncle(rng, 300.0, 1.0, pale)
    assert panicle_base_s(s, radius, chroma, 10.0, 160.0, params) == (160.0, ("panicle_base_ambiguous",))


def test_a_colour_change_far_from_the_peduncles_narrowing_flags_the_panicle_base():
    """The peduncle narrows to the rachis at s = 140 mm. Where its colour changes there too, the
    base is at 140, unflagged; where the colour changes at 100 instead (as on a thinned cloud),
    the colour change is used but the two cues, 40 mm apart (more than panicle_base_cues_mm),
    flag the base."""
    params = tiller_params()
    pale = np.array([0.5, 0.55, 0.25])
    s, radius, chroma_140 = _peduncle(np.random.default_rng(7), 140.0, 0.6, pale)
    s_again, _, chroma_100 = _peduncle(np.random.default_rng(7), 100.0, 1.0, pale)
    assert np.array_equal(s, s_again)
    assert panicle_base_s(s, radius, chroma_140, 10.0, 160.0, params) == (pytest.approx(140.0, abs=2.0), ())
    assert panicle_base_s(s, radius, chroma_100, 10.0, 160.0, params) == (pytest.approx(100.0, abs=3.0),
                                                                          ("panicle_base_ambiguous",))


def test_without_leaves_the_panicle_base_is_past_halfway_not_a_pair_of_spurs_near_the_base():
    """A tiller stripped of its leaves, with two 70 mm spurs 150 mm below the clamp: the first
    branching beyond the last leaf would be the spurs; the panicle starts past halfway."""
    scene = make_scene(np.random.default_rng(3), SceneSpec(tiller=TillerSpec(leaves=()), rigid_transform=False))
    base, panicle_base = scene.landmarks["stem_base"], scene.landmarks["panicle_base"]
    down = (panicle_base - base) / np.linalg.norm(panicle_base - base)
    side = np.cross(down, [0.0, 0.0, 1.0]) / np.linalg.norm(np.cross(down, [0.0, 0.0, 1.0]))
    rng = np.random.default_rng(0)
    spurs = np.vstack([base + (150.0 + 12.0 * k) * down
                       + np.outer(rng.uniform(0.0, 70.0, 400), np.cos(np.radians(a)) * down + np.sin(np.radians(a)) * side)
                       + rng.normal(0.0, 0.6, (400, 3)) for k, a in enumerate((35.0, -35.0))])
    points = np.vstack([scene.points_mm, spurs])
    colors = np.vstack([scene.colors, np.tile(scene.colors[:1], (len(spurs), 1))])
    result = measure_auto(points, colors / 255.0, tiller_params(), "leafless tiller with spurs")
    truth = traits_from_landmarks(scene.landmarks)
    for name in ("panicle_length_cm", "stem_length_cm", "first_internode_length_cm"):
        assert result.traits[name].value == pytest.approx(truth[name], rel=0.05), name


def test_two_branches_where_the_panicle_is_missing_make_the_panicle_and_the_leaf_numbering_doubtful(upright_scene):
    """The panicle cut off and two 60 mm stubs left on the peduncle, 40 and 50 mm above its end
    (blades hanging past it, in a real cloud): they pass for a panicle's first branching, but a panicle has many
    branches, so its traits are flagged panicle_few_branches and the leaves, numbered from it,
    leaf_numbering_uncertain. The whole tiller's ten branches raise neither (see
    test_a_clean_hand_built_tiller_has_no_flags)."""
    scene = upright_scene
    keep = scene.organ != "panicle"
    base, panicle_base = scene.landmarks["stem_base"], scene.landmarks["panicle_base"]
    down = (panicle_base - base) / np.linalg.norm(panicle_base - base)
    side = np.cross(down, [0.0, 0.0, 1.0]) / np.linalg.norm(np.cross(down, [0.0, 0.0, 1.0]))
    rng = np.random.default_rng(0)
    stubs = np.vstack([panicle_base - (40.0 + 10.0 * k) * down
                       + np.outer(rng.uniform(0.0, 60.0, 300), np.cos(np.radians(a)) * down + np.sin(np.radians(a)) * side)
                       + rng.normal(0.0, 0.6, (300, 3)) for k, a in enumerate((30.0, -30.0))])
    points = np.vstack([scene.points_mm[keep], stubs])
    colors = np.vstack([scene.colors[keep], np.tile(scene.colors[keep][:1], (len(stubs), 1))])
    result = measure_auto(points, colors / 255.0, tiller_params(), "panicle cut off, two stubs")
    for name in ("panicle_length_cm", "stem_length_cm", "tiller_length_cm", "first_internode_length_cm"):
        assert "panicle_few_branches" in result.traits[name].flags, name
    for name in ("flag_leaf_length_cm", "flag_leaf_angle_deg", "second_leaf_angle_deg", "third_leaf_angle_deg"):
        assert "leaf_numbering_uncertain" in result.traits[name].flags, name


def test_a_panicle_told_by_its_width_alone_makes_the_leaf_numbering_doubtful(upright_scene):
    """The panicle replaced by a 24 mm wide, 120 mm long tube of points at the peduncle's end (no
    branching): the axis is wide enough there to be taken for a panicle (panicle_base_ambiguous),
    but it might be anything bulky, so the leaves numbered from it are leaf_numbering_uncertain."""
    scene = upright_scene
    keep = scene.organ != "panicle"
    base, panicle_base = scene.landmarks["stem_base"], scene.landmarks["panicle_base"]
    down = (panicle_base - base) / np.linalg.norm(panicle_base - base)
    e1 = np.cross(down, [0.0, 0.0, 1.0]) / np.linalg.norm(np.cross(down, [0.0, 0.0, 1.0]))
    e2 = np.cross(down, e1)
    rng = np.random.default_rng(0)
    along, around = rng.uniform(0.0, 120.0, 6000), rng.uniform(0.0, 2 * np.pi, 6000)
    tube = (panicle_base + np.outer(along, down) + 12.0 * (np.outer(np.cos(around), e1) + np.outer(np.sin(around), e2))
            + rng.normal(0.0, 0.5, (6000, 3)))
    points = np.vstack([scene.points_mm[keep], tube])
    colors = np.vstack([scene.colors[keep], np.tile(scene.colors[keep][:1], (len(tube), 1))])
    result = measure_auto(points, colors / 255.0, tiller_params(), "bulky end, no branches")
    assert "panicle_base_ambiguous" in result.traits["panicle_length_cm"].flags
    for name in ("flag_leaf_length_cm", "flag_leaf_angle_deg", "second_leaf_angle_deg", "third_leaf_angle_deg"):
        assert "leaf_numbering_uncertain" in result.traits[name].flags, name
