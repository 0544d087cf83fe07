"""The labelled cloud: a binary PLY whose `grain` vertex property (a CloudCompare scalar field)
reads back as written, also through Open3D's reader."""

import numpy as np
import open3d as o3d

from cereal3d.grains.outputs import read_labelled_ply, write_labelled_ply


def test_labelled_ply_round_trip(tmp_path):
    rng = np.random.default_rng(0)
    points = rng.uniform(-50, 50, (500, 3))
    labels = rng.integers(0, 26, 500)
    write_labelled_ply(tmp_path / "labelled.ply", points, labels)
    back_points, back_labels = read_labelled_ply(tmp_path / "labelled.ply")
    np.testing.assert_array_equal(back_labels, labels)
    np.testing.assert_allclose(back_points, points, atol=1e-4)
    cloud = o3d.t.io.read_point_cloud(str(tmp_path / "labelled.ply"))
    np.testing.assert_array_equal(cloud.point["grain"].numpy().ravel(), labels)
