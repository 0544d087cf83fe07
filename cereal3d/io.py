"""Small, shared file helpers: atomic writes, JSON/TSV, and logging for rule scripts.

Outputs are written to a temporary sibling and renamed into place, so an interrupted job never
leaves a half-written file that a later run would trust.
"""

from __future__ import annotations

import contextlib
import json
import logging
import os
import shutil
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pandas as pd


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path beside `path`; rename it onto `path` only if the block succeeds."""
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=target.suffix, dir=target.parent)
    os.close(fd)
    os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; outputs get the user's usual mode
    try:
        yield Path(tmp)
        os.replace(tmp, target)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def atomic_directory(build: Callable[[Path], Any], staging: Path) -> Any:
    """Create a sibling folder, fill it with `build(tmp)`, rename it onto `staging` if that succeeds.

    Returns what `build` returns; a failed build leaves neither folder behind.
    """
    tmp = staging.parent / f".{staging.name}.partial"
    for path in (tmp, staging):
        if path.is_symlink() or path.is_file():
            path.unlink()
        elif path.exists():
            shutil.rmtree(path)
    try:
        tmp.mkdir(parents=True)
        result = build(tmp)
        tmp.rename(staging)
        return result
    finally:
        if tmp.exists():
            shutil.rmtree(tmp)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_json(path: str | os.PathLike, data: Any) -> None:
    """Write `data` as indented JSON, atomically."""
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(data, indent=2, sort_keys=False, default=_json_default) + "\n")


def read_json(path: str | os.PathLike) -> Any:
    return json.loads(Path(path).read_text())


def write_tsv(path: str | os.PathLike, table: pd.DataFrame, index: bool = False) -> None:
    """Write a tidy table as TSV, atomically; missing values are written as empty cells."""
    with atomic_path(path) as tmp:
        table.to_csv(tmp, sep="\t", index=index, na_rep="")


def _json_default(value: Any) -> Any:
    """Let numpy scalars and arrays, and paths, go into JSON."""
    if hasattr(value, "tolist"):
        return value.tolist()
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    raise TypeError(f"cannot write {type(value).__name__} as JSON")


def script_logger(log_path: str | os.PathLike | None, name: str) -> logging.Logger:
    """A logger that writes to the rule's log file and to stderr."""
    logger = logging.getLogger(f"cereal3d.{name}")
    logger.setLevel(logging.INFO)
    logger.handlers.clear()
    formatter = logging.Formatter("%(asctime)s %(levelname)s %(name)s: %(message)s")
    handlers: list[logging.Handler] = [logging.StreamHandler()]
    if log_path:
        Path(log_path).parent.mkdir(parents=True, exist_ok=True)
        handlers.append(logging.FileHandler(log_path, mode="w"))
    for handler in handlers:
        handler.setFormatter(formatter)
        logger.addHandler(handler)
    return logger
