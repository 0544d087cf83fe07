"""An external program started by a job dies with the job (a kill leaves no orphan running)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


def alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    with open(f"/proc/{pid}/stat") as handle:  # a zombie (exited, not yet reaped) is not running
        return handle.read().split(")")[-1].split()[0] != "Z"


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="PR_SET_PDEATHSIG is Linux-only")
def test_a_child_program_dies_when_its_job_is_killed(tmp_path: Path) -> None:
    pid_file = tmp_path / "child.pid"
    job = subprocess.Popen(
        [sys.executable, "-c",
         "from cereal3d.process import run_tied\n"
         f"run_tied(['sh', '-c', 'echo $$ > {pid_file}; exec sleep 120'])"],
        cwd=REPO)
    deadline = time.monotonic() + 30
    while not (pid_file.exists() and pid_file.read_text().strip()):
        assert time.monotonic() < deadline, "the child never started"
        time.sleep(0.05)
    child = int(pid_file.read_text())
    assert alive(child)
    job.send_signal(signal.SIGKILL)  # as a cluster's time limit or `kill -9` does
    job.wait(timeout=10)
    deadline = time.monotonic() + 10
    while alive(child) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not alive(child)
