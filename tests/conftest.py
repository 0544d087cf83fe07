"""Shared fixtures: `small_capture` renders one small synthetic tiller capture per test session, and
`small_sfm` runs it once through ingest and structure from motion with the default config."""

from __future__ import annotations

import copy
import dataclasses
from pathlib import Path
from typing import Any

import pytest
import yaml
from fixtures.defaults import default_config

ROOT = Path(__file__).resolve().parents[1]
SMALL_CAPTURE_YAML = ROOT / "tests" / "data" / "small_capture.yaml"


def _deep_update(base: dict[str, Any], overrides: dict[str, Any]) -> dict[str, Any]:
    for key, value in overrides.items():
        if isinstance(value, dict) and isinstance(base.get(key), dict):
            _deep_update(base[key], value)
        else:
            base[key] = value
    return base


def small_capture_config() -> dict[str, Any]:
    """The small test capture's settings: {"capture": demo.capture config, "sample", "landrace",
    "seed", "traits"}; the schema defaults of demo.capture with tests/data/small_capture.yaml applied.
    """
    defaults = default_config()["demo"]["capture"]
    small = yaml.safe_load(SMALL_CAPTURE_YAML.read_text())
    small["capture"] = _deep_update(copy.deepcopy(defaults), small["capture"])
    return small


@pytest.fixture(scope="session")
def small_capture(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A capture folder (images/, depth/, truth/) in the demo layout: 36 phone images at 600x800 and
    one 1280x720 RGB-D frame of one tiller, rendered once per session (about 40 s on 2 cores)."""
    from cereal3d.simulate.capture import CaptureConfig, write_capture

    settings = small_capture_config()
    out = tmp_path_factory.mktemp("small_capture") / settings["sample"]
    write_capture(
        out,
        settings["traits"],
        settings["landrace"],
        settings["sample"],
        CaptureConfig.from_config(settings["capture"]),
        settings["seed"],
    )
    return out


@dataclasses.dataclass(frozen=True)
class SfmRun:
    """A capture taken through ingest and SfM: its folders, the manifest and the SfM result."""

    capture: Path
    staging: Path
    work_dir: Path
    manifest: dict
    result: Any  # cereal3d.sfm.SfmResult


SFM_THREADS = 2


def ingest_and_map(capture: Path, out: Path, ingest: Any, sfm: Any) -> SfmRun:
    """Stage `capture` for COLMAP and map it (cereal3d.ingest, cereal3d.sfm), as the rules do."""
    from cereal3d.ingest.capture import check_usable, stage_capture
    from cereal3d.sfm.run import run_sfm

    staging = out / "images"
    manifest = stage_capture(capture.name, capture / "images", capture / "depth", staging, ingest)
    check_usable(manifest, ingest)
    result = run_sfm(capture.name, staging, manifest, out / "work", sfm, SFM_THREADS)
    return SfmRun(capture, staging, out / "work", manifest, result)


@pytest.fixture(scope="session")
def small_sfm(small_capture: Path, tmp_path_factory: pytest.TempPathFactory) -> SfmRun:
    """The shared small capture through ingest and SfM with config/config.yaml, once per session."""
    from cereal3d.ingest.capture import IngestParams
    from cereal3d.sfm.run import SfmParams

    config = default_config()
    return ingest_and_map(small_capture, tmp_path_factory.mktemp("sfm"),
                          IngestParams.from_config(config["ingest"]),
                          SfmParams.from_config(config["sfm"]))


@pytest.fixture(scope="module")
def upright_scene():
    """The default hand-built tiller scene (tests/fixtures/tiller_clouds.py), not moved to a random
    frame (y is up), for tests that cut or edit it."""
    import numpy as np

    from fixtures.tiller_clouds import SceneSpec, make_scene

    return make_scene(np.random.default_rng(1), SceneSpec(rigid_transform=False))


@pytest.fixture(scope="session")
def chromium():
    """One headless Chromium for the session's report checks (tests/helpers_browser.py)."""
    from helpers_browser import headless_chromium

    with headless_chromium() as browser:
        yield browser
