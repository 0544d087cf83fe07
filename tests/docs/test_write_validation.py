"""tools/write_validation.py on a tiny results/ and benchmarks/ tree written here: the numbers land in
their rows beside their bars, benchmarks are grouped by rule, and a missing input is reported."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "tools" / "write_validation.py"

TILLER_METRICS = (
    "trait\treference\tunit\tn\tr2\trmse\trrmse_pct\tmape_pct\tmae\tbias\tsubset\n"
    "tiller_length_cm\ttruth\tcm\t3\t0.991\t0.77\t0.58\t0.5\t0.6\t0.3\tall\n"
    "stem_length_cm\ttruth\tcm\t3\t0.98\t0.9\t3.75\t0.7\t0.8\t0.4\tall\n"
    "flag_leaf_angle_deg\ttruth\tdeg\t3\t0.9\t3.1\t\t\t2.48\t1.2\tall\n"
)
BENCH_HEADER = "s\th:m:s\tmax_rss\tmax_vms\tmax_uss\tmax_pss\tio_in\tio_out\tmean_load\tcpu_time\n"


def bench_row(seconds: float, rss: float) -> str:
    return BENCH_HEADER + f"{seconds}\t0:00:01\t{rss}\t1\t1\t1\t0\t0\t50\t1\n"


def write_run(tmp: Path) -> tuple[Path, Path]:
    results, benchmarks = tmp / "results", tmp / "benchmarks"
    (results / "validation" / "sfm").mkdir(parents=True)
    (results / "validation" / "tiller_metrics.tsv").write_text(TILLER_METRICS)
    (results / "validation" / "sfm" / "D01.json").write_text(
        json.dumps(
            {
                "sample": "D01",
                "n_cameras": 49,
                "rms_residual_mm": 0.4,
                "max_residual_mm": 1.1,
                "capture_radius_mm": 812.5,
                "rms_fraction_of_radius": 0.00061,
                "max_fraction_of_radius": 0.0019,
                "scale_truth_per_sfm_unit": 120.0,
            }
        )
    )
    for sample, seconds, rss in (("D01", 20.0, 900), ("D02", 40.0, 1100), ("D03", 24.0, 1000)):
        (benchmarks / "tiller").mkdir(parents=True, exist_ok=True)
        (benchmarks / "tiller" / f"{sample}.tsv").write_text(bench_row(seconds, rss))
    (benchmarks / "tiller" / "table.tsv").write_text(bench_row(1.5, 120))
    return results, benchmarks


def run_script(tmp: Path, results: Path, benchmarks: Path, *more: str) -> str:
    out = tmp / "validation.md"
    subprocess.run(
        [
            sys.executable,
            str(SCRIPT),
            "--results",
            str(results),
            "--benchmarks",
            str(benchmarks),
            "--out",
            str(out),
            *more,
        ],
        check=True,
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    return out.read_text()


def row_of(page: str, first_cell: str, *also: str) -> list[str]:
    """The cells of the one table row that starts with `first_cell` and holds every cell of `also`."""
    rows = [
        [c.strip() for c in line.strip("|").split("|")]
        for line in page.splitlines()
        if line.startswith("| ")
    ]
    matching = [r for r in rows if r[0] == first_cell and all(a in r for a in also)]
    assert len(matching) == 1, f"{first_cell} {also}: {matching}"
    return matching[0]


@pytest.fixture(scope="module")
def page(tmp_path_factory: pytest.TempPathFactory) -> str:
    tmp = tmp_path_factory.mktemp("run")
    return run_script(tmp, *write_run(tmp))


def test_tiller_figures_sit_in_their_rows_beside_the_bar(page: str) -> None:
    tiller = row_of(page, "tiller_length_cm")
    assert tiller[tiller.index("rRMSE %") + 1] == "0.58"
    assert "≤ 2.4 % (paper)" in tiller and "yes" in tiller
    stem = row_of(page, "stem_length_cm")
    assert stem[stem.index("rRMSE %") + 1] == "3.75" and "**no**" in stem
    angle = row_of(page, "flag_leaf_angle_deg")
    assert angle[angle.index("MAE deg") + 1] == "2.48" and "≤ 5° (target)" in angle


def test_camera_error_as_percent_of_radius(page: str) -> None:
    assert row_of(page, "D01", "812.5")[3:7] == ["0.061", "≤ 0.1 (target)", "yes", "0.190"]


def test_benchmarks_grouped_by_rule_with_medians(page: str) -> None:
    tiller = row_of(page, "tiller")
    assert tiller[1:6] == ["3", "24.0", "40.0", "1000", "1100"]
    assert row_of(page, "tiller_table")[1:3] == ["1", "1.5"]
    assert "4 jobs, 85.5 s of wall time added up." in page


def test_missing_inputs_are_reported_not_fatal(page: str) -> None:
    assert "## Scale from the depth frame" in page
    assert "_Skipped: `" in page and "validation/scale` was not found in this run._" in page
    assert "grain_metrics.tsv` was not found in this run._" in page
    assert "cv_metrics.tsv` in this run._" in page


def test_a_table_without_its_columns_is_refused(tmp_path: Path) -> None:
    results, benchmarks = write_run(tmp_path)
    (results / "validation" / "tiller_metrics.tsv").write_text("trait\tn\ntiller_length_cm\t3\n")
    with pytest.raises(subprocess.CalledProcessError) as error:
        run_script(tmp_path, results, benchmarks)
    assert "tiller_metrics.tsv: lacks the columns reference" in error.value.stderr


def write_tiller_table(results: Path, first_internode_cm: float, flags: str) -> None:
    (results / "tables").mkdir(parents=True, exist_ok=True)
    (results / "tables" / "tiller_traits.tsv").write_text(
        "sample\tlandrace\tfirst_internode_length_cm\tflag_leaf_angle_deg\t"
        "first_internode_length_cm_flags\tflag_leaf_angle_deg_flags\n"
        f"D01\tL001\t{first_internode_cm}\t30.0\t{flags}\t\n"
        "D02\tL002\t25.0\t41.5\t\t\n"
    )


def test_a_rerun_shows_how_far_each_trait_moved_and_which_flags_changed(tmp_path: Path) -> None:
    results, benchmarks = write_run(tmp_path)
    rerun = tmp_path / "rerun" / "results"
    write_tiller_table(results, 34.0, "")
    write_tiller_table(rerun, 38.25, "slicing_unstable;node_1_uncertain")
    page = run_script(tmp_path, results, benchmarks, "--rerun", str(rerun))
    assert row_of(page, "D01", "first_internode_length_cm")[2:] == [
        "34.00", "38.25", "12.50", "node_1_uncertain; slicing_unstable"]
    assert row_of(page, "D02", "flag_leaf_angle_deg")[2:] == ["41.50", "41.50", "0.00", ""]
    assert "first_internode_length_cm 12.50 %, flag_leaf_angle_deg 0.00°" in page
