"""An SfM-only batch on real phone photos: 23 iPhone 7 photos (landscape and portrait, EXIF kept)
with no depth frame, and the phone's intrinsics given in a calibration.json held fixed.

The photos are read from the shared data folder beside the checkout (../shared); they are not
copied into the repository. Dense stereo is planned for the sample but not run here (minutes on
two cores); ingest, SfM and the skipped scale are run through Snakemake, and their report holds
the scale figure.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import pandas as pd
import pytest

from helpers_browser import check_report
from helpers_workflow import (
    REPO, build_report, copy_workflow, dry_run, run_figures, snakemake, write_yaml,
)

pytestmark = [pytest.mark.workflow, pytest.mark.slow]

SHARED = Path(os.environ.get("CEREAL3D_SHARED", REPO.parent / "shared"))
MONSTREE = SHARED / "data" / "real_photos" / "monstree"
# The iPhone 7's photos as stored (1600 x 1200, before EXIF rotation): focal length and radial
# distortion as an unconstrained SfM of these photos estimates them (1323-1331 px, k 0.003-0.008).
CALIBRATION = {"width": 1600, "height": 1200, "fx": 1327.0, "fy": 1327.0, "cx": 800.0, "cy": 600.0,
               "distortion": [0.005, 0.0, 0.0, 0.0]}
FAST_SFM = {"max_image_size_px": 640, "max_num_features": 1024, "pairing": "exhaustive"}


@pytest.fixture(scope="module")
def sfm_batch(tmp_path_factory):
    if not MONSTREE.is_dir():
        pytest.skip(f"the shared real photos are not at {MONSTREE} (set CEREAL3D_SHARED)")
    work = copy_workflow(tmp_path_factory.mktemp("sfm_batch"))
    (work / "phone.calibration.json").write_text(json.dumps(CALIBRATION))
    pd.DataFrame({"sample": ["monstree"], "landrace": ["L001"], "images": [str(MONSTREE)],
                  "depth": [None], "calibration": ["phone.calibration.json"]}).to_csv(
        work / "samples.tsv", sep="\t", index=False)
    config = write_yaml(work / "batch.yaml", {
        "samples": "samples.tsv", "grain_scans": None, "demo": {"enabled": False},
        "gwas": {"genotypes": None}, "sfm": FAST_SFM,
    })
    plan = dry_run(work, "--configfile", str(config))
    targets = ["results/sfm/monstree/sfm.json", "results/scale/monstree/scale.json"]
    result = snakemake(work, *targets, "--cores", "2", "--configfile", str(config), timeout_s=900)
    return work, plan, result, (*targets, "--configfile", str(config))


def test_an_sfm_only_sample_is_reconstructed_but_never_scaled_or_measured(sfm_batch):
    _, plan, _, _ = sfm_batch
    assert {rule: plan.counts()[rule] for rule in ("ingest", "sfm", "dense", "scale")} == dict.fromkeys(
        ("ingest", "sfm", "dense", "scale"), 1)
    assert not plan.rules() & {"model", "tiller", "tiller_table", "validate_scale"}


def test_sfm_registers_most_real_phone_photos_without_a_depth_frame(sfm_batch):
    work, _, result, _ = sfm_batch
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    manifest = json.loads((work / "results" / "ingest" / "monstree" / "manifest.json").read_text())
    assert manifest["groups"]["phone"]["accepted"] == 23 and manifest["depth_frames"] == []
    sfm = json.loads((work / "results" / "sfm" / "monstree" / "sfm.json").read_text())
    assert sfm["groups"]["phone"]["total"] == 23
    assert sfm["registered_fraction"] >= 0.9, sfm["unregistered"]


def test_calibrated_intrinsics_are_held_fixed_for_portrait_and_landscape_photos(sfm_batch):
    work, _, _, _ = sfm_batch
    sfm = json.loads((work / "results" / "sfm" / "monstree" / "sfm.json").read_text())
    cameras = {(c["width"], c["height"]): c for c in sfm["cameras"].values()}
    assert set(cameras) == {(1600, 1200), (1200, 1600)}  # both orientations registered
    assert all(c["model"] == "OPENCV" for c in cameras.values())
    assert cameras[(1600, 1200)]["params"] == pytest.approx([1327, 1327, 800, 600, 0.005, 0, 0, 0])
    # a quarter turn clockwise (EXIF orientation 6): cx = height - cy, cy = cx
    assert cameras[(1200, 1600)]["params"] == pytest.approx([1327, 1327, 600, 800, 0.005, 0, 0, 0])


def test_the_scale_is_skipped_with_a_note_and_the_model_stays_in_sfm_units(sfm_batch):
    work, _, _, _ = sfm_batch
    scale = json.loads((work / "results" / "scale" / "monstree" / "scale.json").read_text())
    assert scale["mm_per_sfm_unit"] is None and scale["model_units"] == "sfm"
    assert scale["note"] == "no depth frame: model left in SfM units"
    assert "no depth frame: model left in SfM units" in (work / "logs" / "scale" / "monstree.log").read_text()
    assert not (work / "results" / "models").exists()


def test_the_report_holds_the_scale_figure_of_the_unscaled_sample(sfm_batch, chromium):
    work, _, result, args = sfm_batch
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    figures = run_figures(work)
    assert "results/scale/monstree/kde.png" in figures
    check_report(chromium, build_report(work, *args), figures)
