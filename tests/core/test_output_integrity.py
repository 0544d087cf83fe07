"""Outputs are read back before they take their name: a write cut short fails, and leaves nothing."""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import open3d as o3d
import pandas as pd
import pycolmap
import pytest

from cereal3d.errors import OutputWriteError
from cereal3d.io import atomic_path, write_json, write_tsv
from cereal3d.verify import check_colmap_model, check_json, check_ply, check_png

REPO = Path(__file__).resolve().parents[2]


def run_under_file_size_limit(code: str, limit_bytes: int) -> subprocess.CompletedProcess[str]:
    """Run `code` in a fresh Python whose files cannot grow past `limit_bytes` (as on a full disk:
    writes fail with EFBIG instead of the process being killed by SIGXFSZ)."""
    prelude = textwrap.dedent(f"""
        import resource, signal
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, ({limit_bytes}, {limit_bytes}))
    """)
    return subprocess.run([sys.executable, "-c", prelude + textwrap.dedent(code)], cwd=REPO,
                          capture_output=True, text=True, timeout=120)


def write_cloud(path: Path, n: int) -> None:
    points = np.random.default_rng(0).random((n, 3)).astype(np.float32)
    o3d.t.io.write_point_cloud(str(path), o3d.t.geometry.PointCloud(o3d.core.Tensor(points)))


def test_a_model_ply_cut_short_by_a_full_disk_fails_the_job_and_is_not_kept(tmp_path: Path) -> None:
    write_cloud(tmp_path / "fused.ply", 20_000)  # 240 kB
    target = tmp_path / "models" / "A.ply"
    done = run_under_file_size_limit(f"""
        from cereal3d.scale.model import scale_point_cloud
        scale_point_cloud({str(tmp_path / 'fused.ply')!r}, {str(target)!r}, 2.0)
    """, 100_000)
    assert done.returncode != 0  # Open3D alone returns success here
    assert "OutputWriteError" in done.stderr and str(target) in done.stderr
    assert "cut short" in done.stderr
    assert not target.parent.exists() or not any(target.parent.iterdir())


def test_a_colmap_model_cut_short_by_a_full_disk_fails_and_is_not_kept(tmp_path: Path) -> None:
    source = tmp_path / "sparse"
    source.mkdir()
    model = pycolmap.Reconstruction()
    for xyz in np.random.default_rng(1).random((20_000, 3)):
        model.add_point3D(xyz, pycolmap.Track(), np.zeros(3, np.uint8))
    model.write_binary(str(source))
    target = tmp_path / "models" / "A_sparse"
    done = run_under_file_size_limit(f"""
        from cereal3d.scale.model import scale_sparse_model
        scale_sparse_model({str(source)!r}, {str(target)!r}, 2.0)
    """, 200_000)
    assert done.returncode != 0  # pycolmap's write_binary alone returns normally
    assert "cut short" in done.stderr and str(target) in done.stderr
    assert not target.exists() and list(target.parent.iterdir()) == []


def test_check_colmap_model_compares_the_counts_read_back(tmp_path: Path) -> None:
    model = pycolmap.Reconstruction()
    model.add_point3D(np.zeros(3), pycolmap.Track(), np.zeros(3, np.uint8))
    model.write_binary(str(tmp_path))
    check_colmap_model(0, 1)(tmp_path)
    with pytest.raises(OutputWriteError, match="holds 1 records in points3D.bin where 2 were written"):
        check_colmap_model(0, 2)(tmp_path)


def test_check_ply_refuses_a_cut_body_a_cut_header_and_a_wrong_count(tmp_path: Path) -> None:
    path = tmp_path / "c.ply"
    write_cloud(path, 1000)
    check_ply(1000)(path)
    with pytest.raises(OutputWriteError, match="holds 1000 vertices where 999"):
        check_ply(999)(path)
    data = path.read_bytes()
    path.write_bytes(data[:-7])
    with pytest.raises(OutputWriteError, match="cut short"):
        check_ply()(path)
    path.write_bytes(data[:40])
    with pytest.raises(OutputWriteError, match="no complete PLY header"):
        check_ply()(path)


def test_a_write_that_does_not_read_back_leaves_the_previous_output_untouched(tmp_path: Path) -> None:
    target = tmp_path / "summary.json"
    write_json(target, {"n": 1})
    with pytest.raises(OutputWriteError, match=f"output {target} does not read back as JSON"):
        with atomic_path(target, check_json) as tmp:
            tmp.write_text('{"n": 2')  # a writer that stopped early without an error
    assert target.read_text().strip().endswith("}") and '"n": 1' in target.read_text()
    assert [p.name for p in tmp_path.iterdir()] == ["summary.json"]


def test_tsv_json_and_png_written_past_a_file_size_limit_fail(tmp_path: Path) -> None:
    done = run_under_file_size_limit(f"""
        import pandas as pd
        from cereal3d.io import write_tsv
        write_tsv({str(tmp_path / 't.tsv')!r}, pd.DataFrame({{"x_mm": range(100000)}}))
    """, 50_000)
    assert done.returncode != 0 and not (tmp_path / "t.tsv").exists()
    png = tmp_path / "k.png"
    png.write_bytes(b"\x89PNG\r\n\x1a\n" + b"\x00" * 30)
    with pytest.raises(OutputWriteError, match="does not decode as PNG"):
        check_png(png)


def test_write_tsv_reads_back_every_row(tmp_path: Path) -> None:
    table = pd.DataFrame({"sample": ["A", "NA", ""], "length_mm": [1.0, None, 3.0]})
    write_tsv(tmp_path / "t.tsv", table)
    assert len(pd.read_csv(tmp_path / "t.tsv", sep="\t")) == 3
