"""A rule script that fails leaves the reason in its log, where the failed job and qc.tsv point."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]


def run_script(body: str, log: Path) -> subprocess.CompletedProcess[str]:
    code = f"from cereal3d.io import script_logger\nlog = script_logger({str(log)!r}, 'demo')\n{body}"
    return subprocess.run([sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True,
                          timeout=60)


def test_an_input_error_that_ends_a_script_is_in_its_log(tmp_path: Path) -> None:
    log = tmp_path / "logs" / "ingest" / "A.log"
    done = run_script("from cereal3d.errors import InputError\n"
                      "raise InputError('sample A: photos/', 'no usable images', 'add photos')", log)
    assert done.returncode == 1
    text = log.read_text()
    assert "ERROR" in text and "sample A: photos/: no usable images; add photos" in text
    assert "Traceback" not in text  # the user's problem, stated once, without internals


def test_any_other_exception_is_logged_with_its_traceback(tmp_path: Path) -> None:
    log = tmp_path / "A.log"
    done = run_script("log.info('started')\n{}['missing_key']", log)
    assert done.returncode == 1
    text = log.read_text()
    assert "started" in text and "Traceback" in text and "KeyError: 'missing_key'" in text
