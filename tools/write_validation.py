"""Write docs/validation.md from a finished run's results/validation/ and benchmarks/.

Usage (from the repository root, after `make run`): `make validation`, or
`.venv/bin/python tools/write_validation.py [--results results] [--benchmarks benchmarks]
[--rules rules] [--out docs/validation.md] [--rerun OTHER/results]`; with `--rerun`, a section
says how far every tiller trait and scale moved between the two runs of the same batch.

Every figure stands beside the bar it is held to: the paper's own figure where the paper gives
one, otherwise the project's target. Each section reads one kind of file; a file the run did not
write (a stage not run, a batch without truth) is skipped with a line saying so, while a file that
is there but lacks its columns stops the script, since a page built from it would be wrong.
The machine named is the one that writes the page, so write it where the run ran.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import re
import subprocess
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import pandas as pd

from cereal3d.errors import InputError
from cereal3d.io import atomic_path

ROOT = Path(__file__).resolve().parents[1]
RowOf = Callable[[dict[str, Any]], list[Any]]

#: Tiller-trait bars: (figure, threshold, source). The paper reports tiller length only (2.40 %
#: rRMSE against manual measurement); the other bars are the project's targets.
TILLER_BARS: dict[str, tuple[str, float, str]] = {
    "tiller_length_cm": ("rrmse_pct", 2.40, "paper"),
    "stem_length_cm": ("rrmse_pct", 3.0, "target"),
    "panicle_length_cm": ("rrmse_pct", 3.0, "target"),
    "flag_leaf_length_cm": ("rrmse_pct", 3.0, "target"),
    "first_internode_length_cm": ("rrmse_pct", 3.0, "target"),
    "flag_leaf_angle_deg": ("mae", 5.0, "target"),
    "second_leaf_angle_deg": ("mae", 5.0, "target"),
    "third_leaf_angle_deg": ("mae", 5.0, "target"),
}
SFM_BAR_PCT = 0.1  # camera-centre RMS residual, % of the capture radius (target)
SCALE_BAR_PCT = 0.3  # |scale error|, % (target)
#: Grain bars from the grain paper (MAPE % against micrometer readings; sphere r = 10 mm).
GRAIN_PAPER_MAPE_PCT = {"l_mm": 2.07, "w_mm": 0.97, "h_mm": 1.13}
SPHERE_PAPER_PCT = "surface area 2.83 %, volume 1.75 %"
#: Classification figures of the grain paper (filled vs unfilled, accuracy %).
CLASSIFY_PAPER = (
    "paper, filled vs unfilled accuracy: CART 85.4 %, RF 88.6 %, SVM 89.7 %, NB 88.1 %, "
    "MLP 88.1 %, XGBoost 90.2 %; indica vs japonica ≥ 99.8 %; ten varieties ≤ 47 %"
)
#: Keys that rules validate_sfm and validate_scale write (cereal3d/evaluation/sfm.py, scale.py).
SFM_KEYS = [
    "sample",
    "n_cameras",
    "rms_fraction_of_radius",
    "max_fraction_of_radius",
    "capture_radius_mm",
]
SCALE_KEYS = [
    "sample",
    "estimated_mm_per_sfm_unit",
    "true_mm_per_sfm_unit",
    "error_rel",
    "ci_covers_truth",
]
#: Speed bars per rule (seconds per job).
RULE_BARS: dict[str, str] = {"tiller": "≤ 30 s per tiller (target)"}


@dataclass(frozen=True)
class Sources:
    """Where the run's files are, and the rules whose benchmark paths name the rule."""

    results: Path
    benchmarks: Path
    rules: Path


def markdown_table(header: list[str], rows: list[list[Any]]) -> list[str]:
    """A GitHub-flavoured Markdown table; floats as given (format them before)."""
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join("" if v is None else str(v) for v in row) + " |" for row in rows]
    return lines + [""]


def skipped(path: Path) -> list[str]:
    return [f"_Skipped: `{path}` was not found in this run._", ""]


def fmt(value: Any, digits: int = 2) -> str:
    """A number with `digits` decimals, or an empty cell for a missing one."""
    if value is None or (isinstance(value, float) and pd.isna(value)):
        return ""
    return f"{float(value):.{digits}f}"


def read_table(path: Path, columns: list[str]) -> pd.DataFrame:
    """A TSV that must hold `columns`; InputError naming the file otherwise."""
    table = pd.read_csv(path, sep="\t")
    missing = [c for c in columns if c not in table.columns]
    if missing:
        raise InputError(
            str(path),
            f"lacks the columns {', '.join(missing)}",
            "rerun the rule that writes it with this version of cereal3d",
        )
    return table


def read_jsons(folder: Path, keys: list[str]) -> list[dict[str, Any]]:
    """Every *.json in `folder` (none when it is missing), sorted by name, each required to hold
    `keys`."""
    records = []
    for path in sorted(folder.glob("*.json")) if folder.exists() else []:
        record = json.loads(path.read_text())
        missing = [k for k in keys if k not in record]
        if missing:
            raise InputError(
                str(path),
                f"lacks the keys {', '.join(missing)}",
                "rerun the rule that writes it with this version of cereal3d",
            )
        records.append(record)
    return records


def meets(value: float, bar: float) -> str:
    return "" if pd.isna(value) else ("yes" if abs(value) <= bar else "**no**")


def tiller_section(results: Path) -> list[str]:
    path = results / "validation" / "tiller_metrics.tsv"
    lines = ["## Tiller traits", ""]
    if not path.exists():
        return lines + skipped(path)
    table = read_table(
        path, ["trait", "reference", "subset", "unit", "n", "r2", "rrmse_pct", "mae", "bias"]
    )
    lines += [
        f"From `{path}`: lengths in cm (rRMSE = RMSE / mean of the reference), angles in degrees "
        "(MAE). `unflagged` leaves out the values that carry a QC flag, as the GWAS does.",
        "",
    ]
    rows = []
    for row in table.itertuples():
        figure, bar, source = TILLER_BARS.get(
            row.trait, ("rrmse_pct" if row.unit != "deg" else "mae", None, "")
        )
        value = getattr(row, figure)
        label, bar_unit = ("rRMSE %", " %") if figure == "rrmse_pct" else (f"MAE {row.unit}", "°")
        bar_text = "" if bar is None else f"≤ {bar:g}{bar_unit} ({source})"
        rows.append(
            [
                row.trait,
                row.reference,
                row.subset,
                row.n,
                label,
                fmt(value),
                bar_text,
                "" if bar is None else meets(value, bar),
                fmt(row.r2, 3),
                fmt(row.bias),
            ]
        )
    return lines + markdown_table(
        ["trait", "reference", "subset", "n", "figure", "value", "bar", "meets", "R²", "bias"], rows
    )


def json_section(
    title: str, folder: Path, keys: list[str], intro: str, header: list[str], row: RowOf
) -> list[str]:
    """A section with one table row per sample JSON in `folder`, or a line saying it is missing."""
    lines = [f"## {title}", ""]
    records = read_jsons(folder, keys)
    if not records:
        return lines + skipped(folder)
    return (
        lines + [f"From `{folder}/`: {intro}", ""] + markdown_table(header, list(map(row, records)))
    )


def sfm_row(r: dict[str, Any]) -> list[Any]:
    rms_pct = 100 * r["rms_fraction_of_radius"]
    return [
        r["sample"],
        r["n_cameras"],
        fmt(r["capture_radius_mm"], 1),
        fmt(rms_pct, 3),
        f"≤ {SFM_BAR_PCT:g} (target)",
        meets(rms_pct, SFM_BAR_PCT),
        fmt(100 * r["max_fraction_of_radius"], 3),
    ]


def scale_row(r: dict[str, Any]) -> list[Any]:
    error_pct = 100 * r["error_rel"]
    return [
        r["sample"],
        f"{r['estimated_mm_per_sfm_unit']:.6g}",
        f"{r['true_mm_per_sfm_unit']:.6g}",
        f"{error_pct:+.3f}",
        f"≤ {SCALE_BAR_PCT:g} (target)",
        meets(error_pct, SCALE_BAR_PCT),
        "yes" if r["ci_covers_truth"] else "no",
    ]


def sfm_section(results: Path) -> list[str]:
    return json_section(
        "Structure from motion: camera centres",
        results / "validation" / "sfm",
        SFM_KEYS,
        "camera centres against the truth after the best similarity, as a share of the capture "
        "radius.",
        ["sample", "cameras", "capture radius mm", "RMS %", "bar %", "meets", "max %"],
        sfm_row,
    )


def scale_section(results: Path) -> list[str]:
    return json_section(
        "Scale from the depth frame",
        results / "validation" / "scale",
        SCALE_KEYS,
        "the scale against the scale of the similarity from the SfM camera centres to the true "
        "ones.",
        [
            "sample",
            "mm per SfM unit",
            "true",
            "error %",
            "bar |error| %",
            "meets",
            "CI covers truth",
        ],
        scale_row,
    )


def generic_rows(table: pd.DataFrame) -> list[list[str]]:
    return [
        [fmt(v, 3) if isinstance(v, float) else v for v in row]
        for row in table.itertuples(index=False)
    ]


def grain_section(results: Path) -> list[str]:
    """The grain stage's tables, shown as written (their columns belong to the grain stage), with
    the paper's bars beside the traits it reports."""
    path = results / "validation" / "grain_metrics.tsv"
    lines = ["## Grain traits", ""]
    if path.exists():
        table = pd.read_csv(path, sep="\t")
        if "trait" in table.columns:
            table["paper MAPE %"] = [GRAIN_PAPER_MAPE_PCT.get(t, "") for t in table["trait"]]
        lines += [f"From `{path}`:", ""] + markdown_table(list(table.columns), generic_rows(table))
    else:
        lines += skipped(path)
    spheres = sorted((results / "validation").glob("**/*sphere*.json"))
    if not spheres:
        return lines + [
            f"_Skipped: no sphere JSON under `{results / 'validation'}` in this run._",
            "",
        ]
    for sphere in spheres:
        record = json.loads(sphere.read_text())
        rows = [
            [key, fmt(value, 3) if isinstance(value, float) else value]
            for key, value in record.items()
        ]
        lines += [f"Reference sphere, from `{sphere}` (paper: {SPHERE_PAPER_PCT}):", ""]
        lines += markdown_table(["key", "value"], rows)
    return lines


def classify_section(results: Path) -> list[str]:
    folder = results / "grains" / "classify"
    lines = ["## Grain classification", ""]
    tables = sorted(folder.glob("*/cv_metrics.tsv"))
    if not tables:
        return lines + [f"_Skipped: no `{folder}/<task>/cv_metrics.tsv` in this run._", ""]
    lines += [f"Bars: {CLASSIFY_PAPER}.", ""]
    for path in tables:
        table = pd.read_csv(path, sep="\t")
        lines += [f"### {path.parent.name}", "", f"From `{path}`:", ""]
        lines += markdown_table(list(table.columns), generic_rows(table))
    return lines


# -------------------------------------------- two fresh runs (same code, same inputs)
# Processing is meant to be repeatable, but not every library is bit for bit so under threads; a
# user rerunning a batch must know how far a trait can move, and a trait that jumps (to another
# node, another leaf) must show here. Movement: |run 2 - run 1|, in % of run 1 for lengths and in
# degrees for angles; a flag set in one run only is listed.

#: The tiller table a rerun is compared on (relative to a results folder).
TILLER_TABLE = Path("tables") / "tiller_traits.tsv"


def trait_columns(table: pd.DataFrame) -> list[str]:
    """The trait value columns of a tiller table (each with its `_flags` column)."""
    return [c for c in table.columns if f"{c}_flags" in table.columns]


def movement(trait: str, a: float, b: float) -> float:
    """|b - a|: in % of `a` for a length, in degrees for an angle; NaN where either is missing."""
    if pd.isna(a) or pd.isna(b):
        return float("nan")
    return abs(b - a) if trait.endswith("_deg") else 100 * abs(b - a) / abs(a)


def flag_set(cell: Any) -> frozenset[str]:
    return frozenset() if pd.isna(cell) or cell == "" else frozenset(str(cell).split(";"))


def tiller_rows(first: pd.DataFrame, second: pd.DataFrame) -> list[list[str]]:
    """One row per (capture, trait) in both tables: the two values, the movement, flag changes."""
    second = second.set_index("sample")
    rows = []
    for record in first.itertuples(index=False):
        sample = record.sample
        if sample not in second.index:
            continue
        for trait in trait_columns(first):
            a, b = getattr(record, trait), second.at[sample, trait]
            flags_a = flag_set(getattr(record, f"{trait}_flags"))
            flags_b = flag_set(second.at[sample, f"{trait}_flags"])
            changed = sorted(flags_a ^ flags_b)
            rows.append([sample, trait, fmt(a), fmt(b), fmt(movement(trait, a, b)),
                         "; ".join(changed)])
    return rows


def scale_rows(first: Path, second: Path) -> list[list[str]]:
    """Per capture: mm per SfM unit in both runs and their difference in %."""
    rows = []
    for path in sorted((first / "scale").glob("*/scale.json")):
        other = second / "scale" / path.parent.name / "scale.json"
        if not other.exists():
            continue
        a = json.loads(path.read_text())["mm_per_sfm_unit"]
        b = json.loads(other.read_text())["mm_per_sfm_unit"]
        moved = "" if a is None or b is None else fmt(100 * abs(b - a) / a, 3)
        rows.append([path.parent.name, fmt(a, 5), fmt(b, 5), moved])
    return rows


def rerun_section(first: Path, second: Path) -> list[str]:
    """The section comparing results folder `first` with `second` (a rerun of the same batch)."""
    lines = ["## Two fresh runs", ""]
    a_path, b_path = first / TILLER_TABLE, second / TILLER_TABLE
    if not (a_path.exists() and b_path.exists()):
        return lines + [f"_Skipped: `{a_path}` or `{b_path}` was not found._", ""]
    rows = tiller_rows(pd.read_csv(a_path, sep="\t"), pd.read_csv(b_path, sep="\t"))
    moved = pd.DataFrame(rows, columns=["sample", "trait", "a", "b", "moved", "flags"])
    moved["value"] = pd.to_numeric(moved["moved"], errors="coerce")
    worst = moved.groupby("trait", sort=False)["value"].max()
    lines += [
        f"`{first}` against `{second}`: the same code on the same inputs (same seeds). Lengths "
        "move in % of the first run's value, angles in degrees; `flags` lists a flag set in one "
        "run only.",
        "",
        "Largest movement per trait over the captures: "
        + ", ".join(f"{t} {fmt(v)}{'°' if t.endswith('_deg') else ' %'}" for t, v in worst.items())
        + ".",
        "",
    ]
    lines += markdown_table(["capture", "trait", "run 1", "run 2", "moved", "flags"], rows)
    scales = scale_rows(first, second)
    if scales:
        lines += markdown_table(["capture", "mm per SfM unit, run 1", "run 2", "moved %"], scales)
    return lines


def benchmark_patterns(rules: Path) -> list[tuple[str, re.Pattern[str], int]]:
    """(rule, path regex, number of wildcards) for every `benchmark:` of rules/*.smk."""
    patterns = []
    for smk in sorted(rules.glob("*.smk")):
        rule, expect_path = None, False
        for line in smk.read_text().splitlines():
            stripped = line.strip()
            if match := re.match(r"rule (\w+):", stripped):
                rule = match.group(1)
            elif stripped == "benchmark:":
                expect_path = True
            elif expect_path:
                expect_path = False
                path = stripped.strip('",')
                parts = re.split(r"\{[^}]+\}", path)
                regex = "[^/]+".join(re.escape(part) for part in parts)
                patterns.append((rule, re.compile(regex + "$"), len(parts) - 1))
    return patterns


def rule_of(relative: str, patterns: list[tuple[str, re.Pattern[str], int]]) -> str | None:
    """The rule whose benchmark pattern matches; a literal path wins over one with wildcards."""
    matching = sorted(
        (n_wildcards, rule) for rule, regex, n_wildcards in patterns if regex.match(relative)
    )
    return matching[0][1] if matching else None


def benchmark_section(sources: Sources) -> list[str]:
    lines = ["## Time and memory per rule", ""]
    files = sorted(sources.benchmarks.glob("**/*.tsv")) if sources.benchmarks.exists() else []
    if not files:
        return lines + skipped(sources.benchmarks)
    patterns = benchmark_patterns(sources.rules)
    jobs = []
    for path in files:
        relative = f"benchmarks/{path.relative_to(sources.benchmarks).as_posix()}"
        table = read_table(path, ["s", "max_rss"])
        rule = rule_of(relative, patterns) or f"({relative})"
        for row in table.itertuples():
            jobs.append(
                {
                    "rule": rule,
                    "s": pd.to_numeric(row.s, errors="coerce"),
                    "max_rss": pd.to_numeric(row.max_rss, errors="coerce"),
                }
            )
    frame = pd.DataFrame(jobs)
    lines += [
        f"From `{sources.benchmarks}/` (Snakemake's per-job benchmarks): wall seconds `s` and peak "
        "resident memory `max_rss` (MB), medians over a rule's jobs. The sum is every job's wall "
        "time added up, not the run's wall time (jobs run side by side).",
        "",
    ]
    rows = []
    for rule, group in frame.groupby("rule", sort=True):
        rows.append(
            [
                rule,
                len(group),
                fmt(group["s"].median(), 1),
                fmt(group["s"].max(), 1),
                fmt(group["max_rss"].median(), 0),
                fmt(group["max_rss"].max(), 0),
                RULE_BARS.get(rule, ""),
            ]
        )
    return (
        lines
        + markdown_table(
            ["rule", "jobs", "median s", "max s", "median max_rss MB", "max max_rss MB", "bar"],
            rows,
        )
        + [f"{len(frame)} jobs, {fmt(frame['s'].sum(), 1)} s of wall time added up.", ""]
    )


def run_date(sources: Sources) -> str:
    """The newest modification time of the run's files (UTC), or 'unknown' without any."""
    times = [
        p.stat().st_mtime
        for folder in (sources.results / "validation", sources.benchmarks)
        if folder.exists()
        for p in folder.glob("**/*")
        if p.is_file()
    ]
    if not times:
        return "unknown (no files)"
    return datetime.datetime.fromtimestamp(max(times), datetime.timezone.utc).strftime(
        "%Y-%m-%d %H:%M UTC"
    )


def memory_gib() -> float:
    return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 2**30


def git_commit(repo: Path) -> str:
    """The checked-out commit, marked when the working tree has uncommitted changes."""
    try:
        commit = subprocess.run(
            ["git", "-C", str(repo), "rev-parse", "--short", "HEAD"],
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "-C", str(repo), "status", "--porcelain", "--untracked-files=no"],
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown (not a git checkout)"
    return f"{commit} (with uncommitted changes)" if dirty else commit


def validation_page(sources: Sources, repo: Path, rerun: Path | None = None) -> str:
    lines = [
        "# Validation: accuracy and speed of one run",
        "",
        "Written by `tools/write_validation.py` (`make validation`) from a run's "
        "`results/validation/` "
        "and `benchmarks/`; do not edit by hand. Bars: the paper's figure where it gives one, "
        "otherwise the project's target.",
        "",
        f"- run: files dated {run_date(sources)}",
        f"- machine (where this page was written): {os.cpu_count()} CPUs, "
        f"{memory_gib():.1f} GiB memory",
        f"- git commit (of the checkout that wrote this page): {git_commit(repo)}",
        "",
    ]
    for section in (
        tiller_section(sources.results),
        sfm_section(sources.results),
        scale_section(sources.results),
        grain_section(sources.results),
        classify_section(sources.results),
        [] if rerun is None else rerun_section(sources.results, rerun),
        benchmark_section(sources),
    ):
        lines += section
    return "\n".join(lines).rstrip() + "\n"


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--results", type=Path, default=Path("results"))
    parser.add_argument("--benchmarks", type=Path, default=Path("benchmarks"))
    parser.add_argument("--rules", type=Path, default=ROOT / "rules")
    parser.add_argument("--out", type=Path, default=Path("docs/validation.md"))
    parser.add_argument("--rerun", type=Path, help="results/ of a second run of the same batch")
    args = parser.parse_args(argv)
    page = validation_page(Sources(args.results, args.benchmarks, args.rules), ROOT, args.rerun)
    with atomic_path(args.out) as tmp:
        tmp.write_text(page)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
