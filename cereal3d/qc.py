"""Per-sample quality control across the stages, as one tidy table.

The table is assembled from whatever each stage wrote for a sample, so that a batch run with
`--keep-going` still records, for a sample that failed, how far it got and where its log is.
A stage that has a log but no output was started and did not finish (failed, or killed); a stage
with neither was simply not run (not targeted, or waiting on another sample), and says so rather
than being reported as a failure. `qc_html` renders the table for the Snakemake report.
"""

from __future__ import annotations

import html
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from cereal3d.io import read_json
from cereal3d.verify import check_ply

#: The per-sample summary files in pipeline order, relative to the results folder.
STAGE_FILES: dict[str, str] = {
    "ingest": "ingest/{sample}/manifest.json",
    "sfm": "sfm/{sample}/sfm.json",
    "dense": "dense/{sample}/dense.json",
    "scale": "scale/{sample}/scale.json",
    "model": "models/{sample}.ply",
    "tiller": "tiller/{sample}/traits.json",
}

COLUMNS: tuple[str, ...] = (
    "sample", "landrace", "status", "last_stage", "failed_stage", "not_run_stage", "log",
    "images_accepted", "images_rejected", "images_registered", "images_total",
    "depth_frame_registered", "mean_reprojection_error_px", "dense_backend", "dense_points",
    "mm_per_sfm_unit", "scale_ci_width_rel", "scale_flags", "wall_colour_cast", "traits_measured", "trait_flags",
    "notes",
)


def sample_qc(
    sample: str, landrace: str, results: Path, logs: Path, stages: Sequence[str] = tuple(STAGE_FILES)
) -> dict[str, Any]:
    """One row: the stages a sample completed of those it goes through (`stages`: an SfM-only
    sample ends at scale, a given model goes to tiller alone), where it stopped (failed, or not
    run), and the key figures each completed stage recorded."""
    row: dict[str, Any] = {"sample": sample, "landrace": landrace}
    done = {stage: data for stage, path in _stage_paths(sample, results).items()
            if (data := _read_output(path)) is not None}
    stages = [stage for stage in STAGE_FILES if stage in stages]
    reached = [stage for stage in stages if stage in done]
    row["last_stage"] = reached[-1] if reached else ""
    missing = [stage for stage in stages if stage not in done]
    log = logs / missing[0] / f"{sample}.log" if missing else None
    started = log is not None and log.is_file()
    row["status"] = "complete" if not missing else "failed" if started else "not run"
    row["failed_stage"] = missing[0] if started else ""
    row["not_run_stage"] = missing[0] if missing and not started else ""
    row["log"] = str(log) if started else ""
    row.update(_stage_figures(done))
    return row


def _stage_figures(done: dict[str, dict[str, Any]]) -> dict[str, Any]:
    """The key QC figures of each completed stage."""
    row: dict[str, Any] = {}
    if "ingest" in done:
        groups = done["ingest"]["groups"].values()
        row["images_accepted"] = sum(g["accepted"] for g in groups)
        row["images_rejected"] = sum(g["rejected"] for g in groups)
    if "sfm" in done:
        sfm = done["sfm"]
        row.update(images_registered=sfm["registered"], images_total=sfm["total"],
                   depth_frame_registered=sfm["depth_frame_registered"],
                   mean_reprojection_error_px=sfm["mean_reprojection_error_px"])
    if "dense" in done:
        row.update(dense_backend=done["dense"]["backend"], dense_points=done["dense"]["n_points"])
    if "scale" in done:
        scale = done["scale"]
        ci = scale.get("ci") or {}
        row.update(mm_per_sfm_unit=scale["mm_per_sfm_unit"],
                   scale_ci_width_rel=ci.get("width_rel"), scale_flags=";".join(scale["flags"]))
        if scale.get("note"):  # e.g. no depth frame: the model is left in SfM units
            row["notes"] = scale["note"]
    if "tiller" in done:
        traits = done["tiller"]["traits"]
        gains = done["tiller"].get("qc", {}).get("colour_gains")
        if gains:  # how far the wall is from grey: the photos' colour cast (white_balance)
            row["wall_colour_cast"] = round(max(abs(g - 1.0) for g in gains), 4)
        row["traits_measured"] = sum(t["value"] is not None for t in traits.values())
        row["trait_flags"] = ";".join(f"{name}:{flag}" for name, t in traits.items()
                                      for flag in t["flags"])
    return row


def qc_table(
    samples: Iterable[tuple[str, str]],
    results: str | Path,
    logs: str | Path,
    stages: Mapping[str, Sequence[str]] | None = None,
) -> pd.DataFrame:
    """The QC table for (sample, landrace) pairs, one row each, in the order given; `stages` maps
    a sample to the stages it goes through (every stage where it is not given)."""
    stages = stages or {}
    rows = [
        sample_qc(sample, landrace, Path(results), Path(logs), stages.get(sample, tuple(STAGE_FILES)))
        for sample, landrace in samples
    ]
    return pd.DataFrame(rows, columns=list(COLUMNS))


def stage_files(
    sample: str, results: str | Path, stages: Sequence[str] = tuple(STAGE_FILES)
) -> list[Path]:
    """The summary files `sample_qc` reads for a sample going through `stages`, in stage order."""
    paths = _stage_paths(sample, Path(results))
    return [paths[stage] for stage in STAGE_FILES if stage in stages]


def qc_html(table: pd.DataFrame) -> str:
    """The QC table as a standalone HTML page: a line counting the samples by status, then one row
    per sample (failed rows in red, not-run rows in grey) with every column, cells escaped."""
    counts = table["status"].value_counts()
    summary = ", ".join(f"{counts[status]} {status}" for status in ("complete", "failed", "not run")
                        if status in counts)
    header = "".join(f"<th>{html.escape(str(column))}</th>" for column in table.columns)
    rows = []
    for record in table.itertuples(index=False):
        cells = "".join(f"<td>{_cell(value)}</td>" for value in record)
        status = html.escape(str(record.status)).replace(" ", "-")
        rows.append(f'<tr class="{status}">{cells}</tr>')
    return (
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>cereal3d QC</title><style>"
        "body{font-family:sans-serif;font-size:13px}table{border-collapse:collapse}"
        "th,td{border:1px solid #ccc;padding:2px 6px;text-align:left;vertical-align:top}"
        "th{background:#eee}tr.failed{background:#fdd}tr.not-run{color:#777}</style></head><body>\n"
        f"<p>{len(table)} sample{'' if len(table) == 1 else 's'}: "
        f"{html.escape(summary or 'none')}</p>\n"
        f"<table>\n<thead><tr>{header}</tr></thead>\n<tbody>\n" + "\n".join(rows)
        + "\n</tbody>\n</table>\n</body></html>\n"
    )


def _cell(value: Any) -> str:
    """A table cell as escaped text; missing values are empty."""
    missing = value is None or (isinstance(value, float) and pd.isna(value))
    return "" if missing else html.escape(str(value))


def _read_output(path: Path) -> dict[str, Any] | None:
    """A stage's summary (JSON), or {} for a complete PLY model; None where it is not done."""
    if path.suffix == ".ply":
        try:
            check_ply()(path)
        except (OSError, ValueError):  # missing, or cut short (OutputWriteError is an OSError)
            return None
        return {}
    return _read_summary(path)


def _read_summary(path: Path) -> dict[str, Any] | None:
    """A stage's JSON summary, or None where it is missing or unreadable (the QC table is written
    after failed runs too, so it must never fail on a half-finished stage)."""
    try:
        data = read_json(path)
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None


def _stage_paths(sample: str, results: Path) -> dict[str, Path]:
    return {stage: results / pattern.format(sample=sample) for stage, pattern in STAGE_FILES.items()}
