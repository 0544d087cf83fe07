"""The tiller stage's report figures: broadside views, the trait columns they plot, and snapshots
that show the organs in their legend colours."""

from __future__ import annotations

import numpy as np
import pandas as pd
from PIL import Image

from cereal3d.tiller.export import organ_colours
from cereal3d.tiller.figures import broadside_frame, project, snapshot_figure, trait_columns
from cereal3d.tiller.organs import ORGANS


def _rod(rng: np.random.Generator, direction: np.ndarray, length: float, n: int = 4000) -> np.ndarray:
    direction = direction / np.linalg.norm(direction)
    along = rng.uniform(0, length, n)[:, None] * direction
    return along + rng.normal(0, 2.0, (n, 3)) * [1.0, 1.0, 0.2] + [10.0, -40.0, 300.0]


def test_broadside_view_puts_the_long_axis_upright_whatever_the_frame():
    rng = np.random.default_rng(3)
    points = _rod(rng, np.array([0.3, -0.8, 0.5]), 600.0)
    view = project(points, broadside_frame(points))
    height = np.ptp(view[:, 1])
    assert abs(height - 600.0) < 15.0
    assert np.ptp(view[:, 0]) < 0.1 * height
    assert np.ptp(view[:, 2]) <= np.ptp(view[:, 0])  # seen along the thinnest direction


def test_trait_columns_are_the_traits_with_a_value_not_their_flags():
    table = pd.DataFrame({
        "sample": ["A", "B"], "landrace": ["L1", "L2"],
        "stem_length_cm": [100.0, 98.0], "flag_leaf_angle_deg": [20.0, None],
        "panicle_length_cm": [None, None], "stem_length_cm_flags": ["", "x"],
    })
    assert trait_columns(table) == ["stem_length_cm", "flag_leaf_angle_deg"]


def test_snapshot_shows_the_organs_in_their_legend_colours(tmp_path):
    rng = np.random.default_rng(5)
    stem = _rod(rng, np.array([0.0, 0.0, 1.0]), 800.0, n=20000)
    codes = np.full(len(stem), ORGANS["stem"][0], np.uint8)
    model_rgb = np.tile([40, 120, 40], (len(stem), 1))
    skeleton = stem[::40]
    path = tmp_path / "snapshot.png"
    snapshot_figure(path, "S1", (stem, model_rgb), (stem, organ_colours(codes)),
                    (skeleton, organ_colours(codes[::40])))
    image = np.asarray(Image.open(path).convert("RGB")).astype(int)
    left, right = np.array_split(image, 2, axis=1)
    stem_colour = np.array(ORGANS["stem"][1])

    def close_to(part: np.ndarray, colour: np.ndarray) -> int:
        return int((np.abs(part - colour).sum(axis=2) < 40).sum())

    assert close_to(right, stem_colour) > 200
    assert close_to(left, stem_colour) < 50  # the legend is on the right panel only
    assert close_to(left, np.array([40, 120, 40])) > 200
