"""Reading scans: the three formats give the same points; empty, non-finite, sparse and wrongly
scaled clouds are refused with a message naming the scan and the remedy."""

import numpy as np
import open3d as o3d
import pytest

from cereal3d.errors import InputError
from cereal3d.grains.read import check_units, read_scan

POINTS = np.random.default_rng(0).uniform(-60, 60, (2000, 3))


def test_ply_pcd_and_text_give_the_same_points(tmp_path):
    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(POINTS))
    for name in ("scan.ply", "scan.pcd"):
        o3d.io.write_point_cloud(str(tmp_path / name), cloud)
        np.testing.assert_allclose(read_scan(tmp_path / name, "scan S", 100), POINTS, atol=1e-4)
    lines = ["# exported by the scanner", "X,Y,Z,R,G,B"] + [f"{x:.6f},{y:.6f},{z:.6f},255,0,0" for x, y, z in POINTS]
    (tmp_path / "scan.asc").write_text("\n".join(lines) + "\n")
    np.testing.assert_allclose(read_scan(tmp_path / "scan.asc", "scan S", 100), POINTS, atol=1e-5)
    (tmp_path / "scan.xyz").write_text("\n".join(f"{x} {y}\t{z}" for x, y, z in POINTS))
    np.testing.assert_allclose(read_scan(tmp_path / "scan.xyz", "scan S", 100), POINTS)


def test_empty_file_is_refused_naming_the_scan(tmp_path):
    (tmp_path / "empty.ply").write_bytes(b"")
    with pytest.raises(InputError, match="scan S.*no points"):
        read_scan(tmp_path / "empty.ply", "scan S", 100)
    (tmp_path / "header.xyz").write_text("x y z\n")
    with pytest.raises(InputError, match="no points"):
        read_scan(tmp_path / "header.xyz", "scan S", 100)


def test_nan_points_and_too_few_points_are_refused(tmp_path):
    bad = POINTS.copy()
    bad[5, 1] = np.nan
    (tmp_path / "nan.xyz").write_text("\n".join(" ".join(map(str, p)) for p in bad))
    with pytest.raises(InputError, match="1 of 2000 points have NaN"):
        read_scan(tmp_path / "nan.xyz", "scan S", 100)
    with pytest.raises(InputError, match="only 2000 points"):
        read_scan(_write(tmp_path / "ok.xyz", POINTS), "scan S", 5000)


def test_metres_and_centimetres_are_refused_with_their_factor():
    check_units(POINTS, 140.0, "scan S")  # 120 mm across: accepted
    with pytest.raises(InputError, match="metres.*multiply its coordinates by 1000"):
        check_units(POINTS / 1000, 140.0, "scan S")
    with pytest.raises(InputError, match="centimetres.*by 10"):
        check_units(POINTS / 10, 140.0, "scan S")


def _write(path, points):
    path.write_text("\n".join(" ".join(map(str, p)) for p in points))
    return path
