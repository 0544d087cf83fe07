"""QC table: how far each sample got, and the figures each stage recorded."""

from pathlib import Path

from cereal3d.io import write_json
from cereal3d.qc import qc_html, qc_table
from cereal3d.scale.outputs import unscaled_summary


def _write_stages(results: Path, sample: str, stages: set[str]) -> None:
    if "ingest" in stages:
        write_json(results / f"ingest/{sample}/manifest.json", {"groups": {
            "phone": {"accepted": 38, "rejected": 2}, "depth": {"accepted": 1, "rejected": 0}}})
    if "sfm" in stages:
        write_json(results / f"sfm/{sample}/sfm.json", {
            "registered": 39, "total": 39, "depth_frame_registered": True,
            "mean_reprojection_error_px": 0.6})


def _write_log(logs: Path, stage: str, sample: str) -> None:
    (logs / stage).mkdir(parents=True, exist_ok=True)
    (logs / stage / f"{sample}.log").write_text("ERROR cereal3d.x: it went wrong\n")


def test_qc_records_the_stage_a_failed_sample_stopped_in(tmp_path: Path) -> None:
    results, logs = tmp_path / "results", tmp_path / "logs"
    _write_stages(results, "A", {"ingest", "sfm"})
    _write_stages(results, "B", {"ingest"})
    _write_log(logs, "dense", "A")
    _write_log(logs, "sfm", "B")
    table = qc_table([("A", "L001"), ("B", "L002")], results, logs).set_index("sample")
    assert table.loc["A", "failed_stage"] == "dense" and table.loc["A", "status"] == "failed"
    assert table.loc["B", "failed_stage"] == "sfm"
    assert table.loc["B", "log"].endswith("logs/sfm/B.log")
    assert table.loc["A", "images_accepted"] == 39
    assert table.loc["A", "images_registered"] == 39
    assert table.loc["A", "last_stage"] == "sfm"


def test_qc_lists_every_trait_flag_with_its_trait(tmp_path: Path) -> None:
    results = tmp_path / "results"
    _write_stages(results, "A", {"ingest", "sfm"})
    write_json(results / "dense/A/dense.json", {"backend": "cpu", "n_points": 1000})
    write_json(results / "scale/A/scale.json", {"mm_per_sfm_unit": 2.5, "ci": {"width_rel": 0.004},
                                                 "flags": []})
    write_json(results / "tiller/A/traits.json", {"traits": {
        "panicle_length_cm": {"value": 21.0, "flags": []},
        "flag_leaf_angle_deg": {"value": None, "flags": ["organ_not_found"]}},
        "qc": {"colour_gains": [1.05, 0.99, 0.92]}})
    row = qc_table([("A", "L001")], results, tmp_path / "logs").iloc[0]
    assert row["failed_stage"] == ""
    assert row["traits_measured"] == 1
    assert row["trait_flags"] == "flag_leaf_angle_deg:organ_not_found"
    assert row["mm_per_sfm_unit"] == 2.5
    assert row["wall_colour_cast"] == 0.08


def test_qc_treats_an_empty_or_truncated_summary_as_not_done(tmp_path: Path) -> None:
    results = tmp_path / "results"
    _write_stages(results, "A", {"ingest"})
    (results / "sfm/A").mkdir(parents=True)
    (results / "sfm/A/sfm.json").write_text('{"registered": 3')  # a job killed mid-write
    _write_log(tmp_path / "logs", "sfm", "A")
    row = qc_table([("A", "L001")], results, tmp_path / "logs").iloc[0]
    assert row["last_stage"] == "ingest"
    assert row["failed_stage"] == "sfm"


def test_an_sfm_only_sample_is_complete_at_scale_with_its_note(tmp_path: Path) -> None:
    results = tmp_path / "results"
    _write_stages(results, "S", {"ingest", "sfm"})
    write_json(results / "dense/S/dense.json", {"backend": "cpu", "n_points": 1000})
    write_json(results / "scale/S/scale.json", unscaled_summary("S"))
    stages = {"S": ("ingest", "sfm", "dense", "scale")}
    row = qc_table([("S", "L001")], results, tmp_path / "logs", stages).iloc[0]
    assert (row["last_stage"], row["failed_stage"]) == ("scale", "")
    assert row["notes"] == "no depth frame: model left in SfM units"
    assert row["scale_flags"] == "no_depth_frame"


def test_a_sample_not_targeted_is_not_run_not_failed(tmp_path: Path) -> None:
    results, logs = tmp_path / "results", tmp_path / "logs"
    _write_stages(results, "A", {"ingest"})  # e.g. `snakemake results/ingest/A/manifest.json`
    row = qc_table([("A", "L001")], results, logs).iloc[0]
    assert row["status"] == "not run"
    assert row["failed_stage"] == "" and row["not_run_stage"] == "sfm" and row["log"] == ""


def test_a_model_cut_short_counts_as_not_done(tmp_path: Path) -> None:
    results, logs = tmp_path / "results", tmp_path / "logs"
    _write_stages(results, "A", {"ingest", "sfm"})
    write_json(results / "dense/A/dense.json", {"backend": "cpu", "n_points": 1000})
    write_json(results / "scale/A/scale.json", {"mm_per_sfm_unit": 2.5, "ci": {"width_rel": 0.004},
                                                 "flags": []})
    (results / "models").mkdir()
    (results / "models/A.ply").write_bytes(b"ply\nformat binary_little_endian 1.0\n"
                                           b"element vertex 10\nproperty float x\nend_header\n")
    _write_log(logs, "model", "A")
    row = qc_table([("A", "L001")], results, logs).iloc[0]
    assert row["last_stage"] == "scale" and row["failed_stage"] == "model"


def test_qc_page_shows_failed_and_not_run_samples_with_their_cells_escaped(tmp_path: Path) -> None:
    results, logs = tmp_path / "results", tmp_path / "logs"
    _write_stages(results, "A", {"ingest", "sfm"})
    _write_stages(results, "B<1>", {"ingest"})
    _write_log(logs, "sfm", "B<1>")
    page = qc_html(qc_table([("A", "L001"), ("B<1>", "L&2")], results, logs))
    assert page.count("<tr class=") == 2 and "<p>2 samples: 1 failed, 1 not run</p>" in page
    assert '<tr class="not-run"><td>A</td><td>L001</td><td>not run</td><td>sfm</td>' in page
    assert ('<tr class="failed"><td>B&lt;1&gt;</td><td>L&amp;2</td><td>failed</td><td>ingest</td>'
            in page)
    assert "<td>nan</td>" not in page and "<td>None</td>" not in page
