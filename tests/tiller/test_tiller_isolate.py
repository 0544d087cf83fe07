"""Isolating the tiller from the scene: what is kept, and the clear errors when there is no single tiller."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.sparse import csr_matrix
from scipy.spatial import cKDTree

from cereal3d.errors import InputError
from cereal3d.tiller.landmarks import traits_from_landmarks
from cereal3d.tiller import measure_auto
from cereal3d.tiller.colours import wall_gains
from cereal3d.tiller.isolate import isolate_tiller
from cereal3d.tiller.skeleton import Skeleton
from cereal3d.tiller.support import bridges_tiller
from fixtures.tiller_clouds import SceneSpec, make_scene
from fixtures.tiller_hand_built import tiller_params


@pytest.fixture(scope="module")
def upright_scene():
    return make_scene(np.random.default_rng(5), SceneSpec(rigid_transform=False))


def test_wall_clamp_pole_and_strays_are_removed_and_the_tiller_kept(upright_scene):
    scene = upright_scene
    iso = isolate_tiller(scene.points_mm, scene.colors / 255.0, tiller_params(), "scene")
    _, nearest = cKDTree(scene.points_mm).query(iso.points_mm)
    kept = scene.organ[nearest]
    plant = ~np.isin(kept, ["wall", "support", "outlier"])
    assert plant.mean() > 0.99
    n_plant = np.isin(scene.organ, ["stem", "node", "sheath", "blade", "panicle"]).sum()
    assert plant.sum() > 0.15 * n_plant  # a 1 mm voxel grid keeps a fraction of the points, but all organs
    assert set(kept[plant]) == {"stem", "node", "sheath", "blade", "panicle"}
    assert np.linalg.norm(iso.base_mm - scene.landmarks["stem_base"]) < 10.0


def test_a_model_in_metres_is_a_clear_error_that_names_the_unit(upright_scene):
    """The same scene in metres spans about 1.5 units: the error says the model is smaller than a
    tiller in millimetres and how to convert it, instead of "only scattered points"."""
    scene = upright_scene
    with pytest.raises(InputError, match="millimetres") as error:
        isolate_tiller(scene.points_mm / 1000.0, scene.colors / 255.0, tiller_params(), "in metres")
    assert "metres" in error.value.remedy
    span = float(error.value.problem.split("spans only ")[1].split(" units")[0])
    assert 0.5 < span < 3.0


def test_a_dim_model_is_isolated_as_its_bright_self(upright_scene):
    """At 40 % of its exposure the scene's plant would look grey (the grey test compares absolute
    chroma); brightened back to colour_white_level first, it gives the same tiller and stem base."""
    scene = upright_scene
    bright = isolate_tiller(scene.points_mm, scene.colors / 255.0, tiller_params(), "scene")
    dim = isolate_tiller(scene.points_mm, 0.4 * scene.colors / 255.0, tiller_params(), "dim scene")
    assert len(dim.points_mm) == len(bright.points_mm)
    assert np.allclose(dim.base_mm, bright.base_mm)
    assert dim.flags == bright.flags


def test_the_gains_that_make_the_wall_average_grey_undo_a_colour_cast():
    """A wall of random marker colours under a cast (red x 0.9, blue x 1.15) and a grey bar: the
    gains undo the cast (to within 2 %), and applied they bring the bar back to grey."""
    rng = np.random.default_rng(3)
    cast = np.array([0.9, 1.0, 1.15])
    wall = rng.uniform(0.1, 0.85, (20000, 3))
    bar = np.full((100, 3), 0.5)
    colors = np.vstack([wall, bar]) * cast
    on_wall = np.arange(len(colors)) < len(wall)
    gains = wall_gains(colors, on_wall)
    assert gains / gains[1] == pytest.approx(1.0 / cast, rel=0.02)
    assert np.ptp(colors[~on_wall] * gains, axis=1).max() < 0.02
    assert wall_gains(colors, np.zeros(len(colors), bool)) is None


def test_two_tillers_in_one_scene_are_a_clear_error(upright_scene):
    scene = upright_scene
    plant = np.isin(scene.organ, ["stem", "node", "sheath", "blade", "panicle"])
    second = scene.points_mm[plant] + [350.0, 0.0, 0.0]
    points = np.concatenate([scene.points_mm, second])
    colors = np.concatenate([scene.colors, scene.colors[plant]]) / 255.0
    with pytest.raises(InputError, match="separate tiller-like structures") as error:
        isolate_tiller(points, colors, tiller_params(), "two tillers")
    gap = float(error.value.problem.split(" mm apart")[0].rsplit(" ", 1)[1])
    assert gap == pytest.approx(cKDTree(scene.points_mm[plant]).query(second)[0].min(), abs=20.0)
    assert "fragment_gap_mm" in error.value.remedy


def test_a_scene_without_a_tiller_is_a_clear_error(upright_scene):
    scene = upright_scene
    rig = np.isin(scene.organ, ["wall", "support", "outlier"])
    with pytest.raises(InputError, match="no tiller found"):
        isolate_tiller(scene.points_mm[rig], scene.colors[rig] / 255.0, tiller_params(), "empty rig")


def test_an_almost_empty_model_is_a_clear_error():
    with pytest.raises(InputError, match="only 5 points"):
        isolate_tiller(np.zeros((5, 3)), np.zeros((5, 3)), tiller_params(), "sample X")


def test_a_wall_reconstructed_only_in_patches_is_still_the_wall(upright_scene):
    """Multi-view stereo reconstructs a marker wall where its markers match: here densely, but in
    a random quarter of its 10 mm cells only, with a few stray points far out on the same plane
    (its edges, seen at grazing angles). It is still the wall, and what lies on it is not taken
    for tillers."""
    scene = upright_scene
    wall = scene.organ == "wall"
    lo, hi = scene.points_mm[wall].min(axis=0), scene.points_mm[wall].max(axis=0)
    rng = np.random.default_rng(8)
    shape = np.ceil((hi - lo)[:2] / 10.0).astype(int)
    matched = np.argwhere(rng.random(shape) < 0.25)  # the cells where the markers match
    cell = matched[rng.integers(0, len(matched), 60000)]
    patches = np.column_stack([lo[:2] + 10.0 * (cell + rng.random(cell.shape)), rng.normal(0, 0.3, len(cell))])
    far_out = np.column_stack([rng.uniform(lo[:2] - 1000.0, hi[:2] + 1000.0, (1200, 2)), rng.normal(0, 0.3, 1200)])
    patches = np.concatenate([patches, far_out])
    points = np.concatenate([scene.points_mm[~wall], patches])
    colors = np.concatenate([scene.colors[~wall], np.full((len(patches), 3), 200.0)]) / 255.0
    iso = isolate_tiller(points, colors, tiller_params(), "patchy wall")
    assert iso.wall is not None
    assert abs(abs(iso.wall.normal[2]) - 1.0) < 0.01  # the simulated wall is the plane z = 0
    _, nearest = cKDTree(scene.points_mm).query(iso.points_mm)
    assert np.isin(scene.organ[nearest], ["stem", "node", "sheath", "blade", "panicle"]).mean() > 0.99


def _greyed_peduncle(scene, length_mm: float) -> np.ndarray:
    """The scene's colours with `length_mm` of the stem below the panicle base turned wall-grey (a
    shaded stretch, or one that took the wall's colour in matching)."""
    base, node = scene.landmarks["panicle_base"], scene.landmarks["node_1"]
    direction = (node - base) / np.linalg.norm(node - base)
    t = (scene.points_mm - base) @ direction
    off = np.linalg.norm(scene.points_mm - base - t[:, None] * direction, axis=1)
    stretch = (t > 20.0) & (t < 20.0 + length_mm) & (off < 6.0)
    colors = scene.colors / 255.0
    colors[stretch] = [0.5, 0.5, 0.5]
    return colors


def test_a_grey_stretch_of_the_stem_is_not_taken_for_the_support(upright_scene):
    """A clamp holds the tiller at its end; a grey stretch with the panicle and half the stem
    beyond it is part of the tiller, and the panicle stays (without the rule it is cut off)."""
    scene = upright_scene
    colors = _greyed_peduncle(scene, 70.0)
    tip = scene.landmarks["panicle_tip"]
    iso = isolate_tiller(scene.points_mm, colors, tiller_params(), "grey stretch")
    assert cKDTree(iso.points_mm).query(tip)[0] < 15.0
    assert np.linalg.norm(iso.base_mm - scene.landmarks["stem_base"]) < 10.0
    cut = isolate_tiller(scene.points_mm, colors, tiller_params(grey_stretch_fraction=1e9), "rule off")
    assert cKDTree(cut.points_mm).query(tip)[0] > 50.0


def _blob(rng: np.random.Generator, centre: np.ndarray, n: int = 600) -> np.ndarray:
    return centre + rng.normal(0.0, 3.0, (n, 3))


def test_only_a_broken_tiller_is_flagged_fragmented(upright_scene):
    """tiller_fragmented marks a tiller whose pieces had to be joined over a hole wider than
    bridge_mm; two blobs of the rig joined elsewhere in the scene do not cast doubt on it."""
    scene = upright_scene
    rng = np.random.default_rng(3)
    to_the_side = scene.points_mm[scene.organ == "stem"].mean(axis=0) + [300.0, 0.0, 0.0]
    blobs = np.concatenate([_blob(rng, to_the_side), _blob(rng, to_the_side + [0.0, 30.0, 0.0])])
    points = np.concatenate([scene.points_mm, blobs])
    colors = np.concatenate([scene.colors, np.full((len(blobs), 3), 90.0)]) / 255.0
    whole = isolate_tiller(points, colors, tiller_params(), "blobs aside")
    assert "tiller_fragmented" not in whole.flags

    base, node = scene.landmarks["stem_base"], scene.landmarks["node_1"]
    direction = (node - base) / np.linalg.norm(node - base)
    t = (scene.points_mm - base) @ direction
    hole = (t > 300.0) & (t < 320.0)  # a 20 mm hole across the stem (and whatever is there)
    broken = isolate_tiller(scene.points_mm[~hole], scene.colors[~hole] / 255.0, tiller_params(), "broken")
    assert "tiller_fragmented" in broken.flags
    assert cKDTree(broken.points_mm).query(scene.landmarks["panicle_tip"])[0] < 15.0


def _node_graph_of(n: int, edges: list[tuple[int, int]]) -> csr_matrix:
    rows, cols = np.array(edges).T
    return csr_matrix((np.ones(2 * len(edges)), (np.r_[rows, cols], np.r_[cols, rows])), shape=(n, n))


def _chain(first: int, last: int) -> list[tuple[int, int]]:
    return [(i, i + 1) for i in range(first, last)]


def _node_skeleton(positions: np.ndarray) -> Skeleton:
    n = len(positions)
    return Skeleton(positions, np.full(n, -1), np.zeros(n, int), np.zeros(n), np.ones(n, int),
                    np.ones((n, 3)), np.arange(n), np.zeros(n))


def test_a_grey_stretch_of_the_stem_bridges_the_tiller_but_a_clamp_with_its_arm_does_not():
    """Stem nodes every 4 mm down from z = 0. A shaded stretch (nodes 10-19) touches the stem at
    both its ends, 44 mm apart: it is part of the tiller. A clamp whose jaws grip the stem's top
    36 mm and whose arm reaches 300 mm sideways to the frame touches the stem as far apart, but
    is the support."""
    params = tiller_params()
    stem = np.stack([np.zeros(30), np.zeros(30), -4.0 * np.arange(30)], axis=1)
    skel = _node_skeleton(stem)
    side = np.r_[0:10, 20:30]
    assert bridges_tiller(skel, _node_graph_of(30, _chain(0, 29)), np.arange(10, 20), side, 1e9, params)

    jaws = np.array([[5.0, 0.0, 0.0], [5.0, 0.0, -36.0]])  # nodes 30 and 31
    arm = np.stack([-10.0 * np.arange(1, 31), np.zeros(30), np.full(30, 5.0)], axis=1)  # 32-61
    graph = _node_graph_of(62, _chain(0, 29) + [(0, 30), (9, 31), (30, 31), (30, 32)] + _chain(32, 61))
    skel = _node_skeleton(np.concatenate([stem, jaws, arm]))
    assert not bridges_tiller(skel, graph, np.arange(30, 62), np.arange(30), 1e9, params)
    assert bridges_tiller(skel, graph, np.arange(30, 32), np.arange(30), 1e9, params)  # the jaws alone


def test_a_stem_end_as_thick_as_the_clamp_taken_with_it_flags_the_stem_length():
    """The top 150 mm of the stem made as thick as the clamp (its points five times over, 4 mm
    apart: a noisy cloud's stem beside its clamp) goes with the clamp, and the stem base found is
    150 mm down the stem: the coloured run that goes on from the base into the dropped support
    flags stem_base_in_support (on the stem and tiller lengths, which come out short). Without
    the thickening there is no such flag."""
    scene = make_scene(np.random.default_rng(1), SceneSpec(rigid_transform=False))
    base = scene.landmarks["stem_base"]
    top = (scene.organ == "stem") & (np.linalg.norm(scene.points_mm - base, axis=1) < 150.0)
    thick = np.repeat(scene.points_mm[top], 5, axis=0) + np.random.default_rng(0).normal(0.0, 4.0, (5 * top.sum(), 3))
    points = np.vstack([scene.points_mm, thick])
    colors = np.vstack([scene.colors, np.repeat(scene.colors[top], 5, axis=0)]) / 255.0
    iso = isolate_tiller(points, colors, tiller_params(), "thick stem end")
    assert "stem_base_in_support" in iso.flags
    assert np.linalg.norm(iso.base_mm - base) > 100.0
    clean = isolate_tiller(scene.points_mm, scene.colors / 255.0, tiller_params(), "scene")
    assert "stem_base_in_support" not in clean.flags


def _scene_with_grey_stem(seed: int):
    """An upright scene whose stem is grey from 60 to 140 mm below its base (a noisy cloud's stem
    can turn grey and thick in pieces); also its own colours, the stem base and the stem's direction."""
    scene = make_scene(np.random.default_rng(seed), SceneSpec(rigid_transform=False))
    base = scene.landmarks["stem_base"]
    down = scene.landmarks["panicle_base"] - base
    down /= np.linalg.norm(down)
    along = (scene.points_mm - base) @ down
    grey = (scene.organ == "stem") & (along > 60.0) & (along < 140.0)
    colors = scene.colors / 255.0
    return scene, np.where(grey[:, None], 0.43, colors), colors, base, down


@pytest.mark.parametrize("seed", [1, 2])
def test_a_grey_stretch_of_stem_taken_for_the_clamp_flags_the_stem_length(seed):
    """The grey stretch of _scene_with_grey_stem is the grey part nearest the stem's end, so it is
    taken for the clamp and the stem base is found 140 mm down the stem. The 60 mm of thin stem
    cut off beyond it, in line with the stem, flags stem_beyond_clamp; the same scene in its own
    colours has no such flag."""
    scene, grey_colors, colors, base, down = _scene_with_grey_stem(seed)
    iso = isolate_tiller(scene.points_mm, grey_colors, tiller_params(), "grey stretch")
    assert (iso.base_mm - base) @ down > 100.0
    assert "stem_beyond_clamp" in iso.flags
    clean = isolate_tiller(scene.points_mm, colors, tiller_params(), "scene")
    assert (clean.base_mm - base) @ down < 10.0
    assert "stem_beyond_clamp" not in clean.flags


def test_a_stem_cut_off_beyond_the_clamp_flags_only_the_lengths_from_the_stem_base():
    """Through measure_auto, on the scene of the test above: the stem and the tiller come out about
    14 cm short, and those two lengths, and no other trait, carry stem_beyond_clamp."""
    scene, grey_colors, _, _, _ = _scene_with_grey_stem(1)
    result = measure_auto(scene.points_mm, grey_colors, tiller_params(), "grey stretch")
    truth = traits_from_landmarks(scene.landmarks)
    flagged = {name for name, trait in result.traits.items() if "stem_beyond_clamp" in trait.flags}
    assert flagged == {"stem_length_cm", "tiller_length_cm"}
    for name in flagged:
        assert truth[name] - result.traits[name].value == pytest.approx(14.0, abs=1.5)


@pytest.mark.parametrize("seed", [1, 2, 4])
def test_the_stem_is_kept_up_to_the_clamp(seed):
    """Where the stem enters the clamp, the level sets that hold both are wide and go with the
    clamp: its plant-coloured points on the stem's line are given back, so the tiller reaches the
    clamp within 1 mm of where the stem's own points end (4.6 to 8.4 mm short before, on these draws)."""
    scene = make_scene(np.random.default_rng(seed), SceneSpec())
    marks = scene.landmarks
    down = marks["panicle_base"] - marks["stem_base"]
    down /= np.linalg.norm(down)
    iso = isolate_tiller(scene.points_mm, scene.colors / 255.0, tiller_params(), "scene")
    stem_end = np.min((scene.points_mm[scene.organ == "stem"] - marks["stem_base"]) @ down)
    assert np.min((iso.points_mm - marks["stem_base"]) @ down) <= stem_end + 1.0
    assert "stem_base_in_support" not in iso.flags
