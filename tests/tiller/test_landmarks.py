"""The trait definitions on landmarks and the CloudCompare picked-points formats."""

from __future__ import annotations

import numpy as np
import pytest

from cereal3d.errors import InputError
from cereal3d.tiller.landmarks import read_picked_points, traits_from_landmarks, write_picked_points


def _bent_tiller() -> dict[str, np.ndarray]:
    """A stem bent at two nodes (segments 300, 400 and 200 mm), a flag leaf at 30 degrees."""
    base = np.zeros(3)
    node_2 = base + [0, 0, 300.0]
    bend = np.radians(10.0)
    node_1 = node_2 + 400.0 * np.array([np.sin(bend), 0, np.cos(bend)])
    panicle_base = node_1 + 200.0 * np.array([0, 0, 1.0])
    collar = node_1 + 150.0 * np.array([0, 0, 1.0])
    angle = np.radians(30.0)
    blade_dir = np.array([np.sin(angle), 0, np.cos(angle)])
    return {
        "stem_base": base, "node_2": node_2, "node_1": node_1, "panicle_base": panicle_base,
        "panicle_tip": panicle_base + [0, 0, 220.0],
        "flag_leaf_collar": collar, "flag_leaf_blade": collar + 25 * blade_dir,
        "flag_leaf_stem": collar + [0, 0, 25.0], "flag_leaf_tip": collar + 310 * blade_dir,
    }


def test_stem_length_sums_the_segments_of_a_bent_stem():
    traits = traits_from_landmarks(_bent_tiller())
    assert traits["stem_length_cm"] == pytest.approx(90.0)
    assert traits["tiller_length_cm"] == pytest.approx(112.0)
    assert traits["first_internode_length_cm"] == pytest.approx(20.0)


def test_leaf_angle_and_length_from_three_points_at_the_collar():
    traits = traits_from_landmarks(_bent_tiller())
    assert traits["flag_leaf_angle_deg"] == pytest.approx(30.0)
    assert traits["flag_leaf_length_cm"] == pytest.approx(31.0)
    assert "second_leaf_angle_deg" not in traits


def test_pp_file_round_trips(tmp_path):
    marks = _bent_tiller()
    write_picked_points(tmp_path / "picks.pp", marks)
    back = read_picked_points(tmp_path / "picks.pp")
    assert set(back) == set(marks)
    for name in marks:
        np.testing.assert_allclose(back[name], marks[name], atol=1e-6)


def test_ascii_export_with_header_and_semicolons_is_read(tmp_path):
    path = tmp_path / "picks.txt"
    path.write_text("# CloudCompare ASCII export\nname;x;y;z\nstem_base;1;2;3\npanicle_base 4 5 6\n")
    marks = read_picked_points(path)
    np.testing.assert_allclose(marks["panicle_base"], [4, 5, 6])


@pytest.mark.parametrize("text, problem", [
    ("stem_bottom,0,0,0\n", "unknown landmark name"),
    ("stem_base,0,0,0\nstem_base,1,1,1\n", "picked twice"),
    ("stem_base,0,0\n", "expected 'name,x,y,z'"),
])
def test_bad_picks_are_a_clear_error(tmp_path, text, problem):
    path = tmp_path / "picks.csv"
    path.write_text(text)
    with pytest.raises(InputError, match=problem):
        read_picked_points(path)


@pytest.mark.parametrize("text", [
    "root:x:0:0:secret-token:/root:/bin/bash\n",  # a path pointing at some other file
    "API_KEY=s3cr3t-value-123 more words here\n",
    "<config><point name='s3cr3t-value-123' x='a'/></config>",
])
def test_an_error_about_another_file_does_not_echo_its_content(tmp_path, text):
    path = tmp_path / "not_picks.txt"
    path.write_text(text)
    with pytest.raises(InputError) as caught:
        read_picked_points(path)
    assert str(path) in str(caught.value)
    assert "secret" not in str(caught.value) and "s3cr3t" not in str(caught.value)


def test_a_binary_file_as_landmarks_is_named_not_a_text_file(tmp_path):
    path = tmp_path / "model.ply"
    path.write_bytes(b"ply\nformat binary\n\xff\xfe\x00\x81" * 10)
    with pytest.raises(InputError, match="is not a text file"):
        read_picked_points(path)
