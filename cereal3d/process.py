"""External programs (COLMAP, GEMMA) started so that they die with the job that started them.

When Snakemake's job is killed (Ctrl-C, a cluster's time limit, `kill -9`), a child started with
plain `subprocess.run` is orphaned and keeps running, holding the CPU, the GPU and half-written
outputs. On Linux the child asks the kernel for SIGTERM when its parent dies (prctl
PR_SET_PDEATHSIG), set between fork and exec; elsewhere the call is a plain `subprocess.run`.
"""

from __future__ import annotations

import ctypes
import signal
import subprocess
import sys
from collections.abc import Sequence
from typing import Any

PR_SET_PDEATHSIG = 1  # from <linux/prctl.h>


def run_tied(command: Sequence[str], **kwargs: Any) -> subprocess.CompletedProcess:
    """`subprocess.run(command, **kwargs)`, with the child killed (SIGTERM) if this process dies."""
    if sys.platform.startswith("linux"):
        kwargs.setdefault("preexec_fn", _die_with_parent)
    return subprocess.run(list(command), **kwargs)


def _die_with_parent() -> None:
    """Runs in the child before exec: ask for SIGTERM when the parent exits."""
    libc = ctypes.CDLL(None, use_errno=True)
    libc.prctl(PR_SET_PDEATHSIG, signal.SIGTERM, 0, 0, 0)
