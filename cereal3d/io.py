"""Small, shared file helpers: atomic writes, JSON/TSV, and logging for rule scripts.

Outputs are written to a temporary sibling, read back by a `verify` check (cereal3d.verify) and
only then renamed into place, so neither an interrupted job nor a write that was cut short (disk
full) leaves a file that a later run would trust.
"""

from __future__ import annotations

import contextlib
import errno
import json
import logging
import os
import shutil
import sys
import tempfile
import traceback
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pandas as pd

from cereal3d.errors import InputError, OutputWriteError
from cereal3d.verify import Verify, check_json, check_text, check_tsv


#: The errors of a write that the disk, quota or file-size limit refused.
WRITE_FAILURES = frozenset({errno.ENOSPC, errno.EFBIG, errno.EDQUOT, errno.EROFS, errno.EIO})


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike, verify: Verify | None = None) -> Iterator[Path]:
    """Yield a temporary path beside `path`; rename it onto `path` only if the block succeeds and
    `verify(tmp)` (when given) finds the written file complete."""
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=target.suffix, dir=target.parent)
    os.close(fd)
    os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; outputs get the user's usual mode
    try:
        yield Path(tmp)
        _verified(verify, Path(tmp), target)
        os.replace(tmp, target)
    except OSError as error:
        if error.errno in WRITE_FAILURES:  # name the output, not the hidden temporary
            raise OutputWriteError(target, f"could not be written ({error.strerror})") from error
        raise
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def atomic_directory(build: Callable[[Path], Any], staging: Path, verify: Verify | None = None) -> Any:
    """Create a sibling folder, fill it with `build(tmp)`, rename it onto `staging` if that succeeds
    and `verify(tmp)` (when given) finds its content complete.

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
        _verified(verify, tmp, staging)
        tmp.rename(staging)
        return result
    finally:
        if tmp.exists():
            shutil.rmtree(tmp)


def _verified(verify: Verify | None, written: Path, target: Path) -> None:
    """Run `verify` on the temporary output; its error names the final output, not the temporary."""
    if verify is None:
        return
    try:
        verify(written)
    except OutputWriteError as error:
        raise OutputWriteError(target, error.problem) from None


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_json(path: str | os.PathLike, data: Any) -> None:
    """Write `data` as indented JSON, atomically."""
    with atomic_path(path, check_json) as tmp:
        tmp.write_text(json.dumps(data, indent=2, sort_keys=False, default=_json_default) + "\n")


def read_json(path: str | os.PathLike) -> Any:
    return json.loads(Path(path).read_text())


def write_text(path: str | os.PathLike, text: str) -> None:
    """Write `text` (UTF-8), atomically."""
    with atomic_path(path, check_text(text)) as tmp:
        tmp.write_text(text, encoding="utf-8")


def write_tsv(path: str | os.PathLike, table: pd.DataFrame, index: bool = False) -> None:
    """Write a tidy table as TSV, atomically; missing values are written as empty cells."""
    with atomic_path(path, check_tsv(len(table)) if len(table.columns) else None) as tmp:
        table.to_csv(tmp, sep="\t", index=index, na_rep="")


def _json_default(value: Any) -> Any:
    """Let numpy scalars and arrays, and paths, go into JSON."""
    if hasattr(value, "tolist"):
        return value.tolist()
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    raise TypeError(f"cannot write {type(value).__name__} as JSON")


def script_logger(log_path: str | os.PathLike | None, name: str) -> logging.Logger:
    """A logger that writes to the rule's log file and to stderr, and that records the error that
    ends the script.

    Every rule script calls this first, so the log that a failed job (and qc.tsv) points the user
    to holds the reason: an InputError's message (what, problem, remedy), or any other exception
    with its traceback. The exit status stays non-zero, so the job still fails.
    """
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
    sys.excepthook = _log_uncaught(logger, sys.__excepthook__)
    return logger


def _log_uncaught(logger: logging.Logger, fallback: Callable[..., Any]) -> Callable[..., None]:
    """An excepthook writing the exception that ends a script into `logger` (stderr included)."""
    def hook(kind: type[BaseException], error: BaseException, tb: Any) -> None:
        if issubclass(kind, KeyboardInterrupt):
            fallback(kind, error, tb)
        elif isinstance(error, InputError):
            logger.error("%s", error)
        else:
            logger.error("%s", "".join(traceback.format_exception(kind, error, tb)).rstrip())
    return hook
