"""Isolating the tiller from the scene: what is kept, and the clear errors when there is no single tiller."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import cKDTree

from cereal3d.errors import InputError
from cereal3d.tiller.isolate import isolate_tiller
from cereal3d.simulate.tiller_clouds import SceneSpec, make_scene
from test_tiller_geometry import tiller_params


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


def test_two_tillers_in_one_scene_are_a_clear_error(upright_scene):
    scene = upright_scene
    plant = np.isin(scene.organ, ["stem", "node", "sheath", "blade", "panicle"])
    second = scene.points_mm[plant] + [350.0, 0.0, 0.0]
    points = np.concatenate([scene.points_mm, second])
    colors = np.concatenate([scene.colors, scene.colors[plant]]) / 255.0
    with pytest.raises(InputError, match="separate tiller-like structures"):
        isolate_tiller(points, colors, tiller_params(), "two tillers")


def test_a_scene_without_a_tiller_is_a_clear_error(upright_scene):
    scene = upright_scene
    rig = np.isin(scene.organ, ["wall", "support", "outlier"])
    with pytest.raises(InputError, match="no tiller found"):
        isolate_tiller(scene.points_mm[rig], scene.colors[rig] / 255.0, tiller_params(), "empty rig")


def test_an_almost_empty_model_is_a_clear_error():
    with pytest.raises(InputError, match="only 5 points"):
        isolate_tiller(np.zeros((5, 3)), np.zeros((5, 3)), tiller_params(), "sample X")
