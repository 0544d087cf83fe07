"""The scale rule through Snakemake on a capture with a depth frame, and its KDE in the report.

The session's shared small capture has been staged and mapped once (`small_sfm`); its ingest and
SfM outputs are written where those rules put them, so Snakemake runs only the scale rule on them.
The report must then hold the real scale figure (the KDE of the k_i with its peak and interval),
not the "not scaled" note an SfM-only sample gets.
"""

from __future__ import annotations

import json
import shutil

import pandas as pd
import pytest

from cereal3d.evaluation.scale import scale_error
from helpers_browser import check_report
from helpers_workflow import build_report, copy_workflow, run_figures, snakemake, write_yaml

pytestmark = [pytest.mark.workflow, pytest.mark.slow]


@pytest.fixture(scope="module")
def scale_run(small_sfm, tmp_path_factory):
    work = copy_workflow(tmp_path_factory.mktemp("scale_report"))
    sample = small_sfm.capture.name
    ingest = work / "results" / "ingest" / sample
    shutil.copytree(small_sfm.staging, ingest / "images")
    (ingest / "manifest.json").write_text(json.dumps(small_sfm.manifest))
    sfm = work / "results" / "sfm" / sample
    (sfm / "sparse").mkdir(parents=True)
    small_sfm.result.reconstruction.write(str(sfm / "sparse"))
    (sfm / "sfm.json").write_text(json.dumps(small_sfm.result.summary))
    pd.DataFrame({"sample": [sample], "landrace": ["L001"],
                  "images": [str(small_sfm.capture / "images")],
                  "depth": [str(small_sfm.capture / "depth")]}).to_csv(
        work / "samples.tsv", sep="\t", index=False)
    config = write_yaml(work / "batch.yaml", {
        "samples": "samples.tsv", "grain_scans": None, "demo": {"enabled": False},
        "gwas": {"genotypes": None},
    })
    args = (f"results/scale/{sample}/scale.json", "--configfile", str(config))
    result = snakemake(work, *args, "--cores", "1")
    return work, sample, result, args


def test_the_scale_rule_alone_recovers_the_true_scale_within_0_3_percent(scale_run, small_sfm):
    work, sample, result, _ = scale_run
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    ran = result.stdout + result.stderr
    assert "rule scale:" in ran and "rule sfm:" not in ran and "rule ingest:" not in ran
    scale = json.loads((work / "results" / "scale" / sample / "scale.json").read_text())
    error = scale_error(scale, small_sfm.result.reconstruction,
                        small_sfm.capture / "truth" / "cameras.json")
    assert abs(error.error_rel) <= 0.003, error


def test_the_report_holds_the_scale_kde_of_a_scaled_sample(scale_run, chromium):
    work, sample, result, args = scale_run
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    figures = run_figures(work)
    assert figures == [f"results/scale/{sample}/kde.png"]
    report = check_report(chromium, build_report(work, *args), figures)
    caption = report.entries[figures[0]]["caption"]
    assert "KDE" in caption or "kernel" in caption.lower(), caption
