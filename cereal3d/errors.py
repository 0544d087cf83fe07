"""User-facing errors: each says which input is wrong, what is wrong, and what to do."""

from __future__ import annotations


class InputError(Exception):
    """A problem with a user's input that the user can fix.

    The message names the sample (or file), the problem, and the remedy, so that a log line alone
    tells a user what to do.
    """

    def __init__(self, what: str, problem: str, remedy: str) -> None:
        self.what, self.problem, self.remedy = what, problem, remedy
        super().__init__(f"{what}: {problem}; {remedy}")


class OutputWriteError(OSError):
    """An output that did not read back complete after writing (disk full, quota, a cut write).

    The output is not moved into place, so no later run trusts it; the job fails with this message.
    """

    def __init__(self, path: object, problem: str) -> None:
        self.path, self.problem = str(path), problem
        super().__init__(
            f"output {self.path} {problem}; it was not kept. Check free disk space and quota "
            "on the results folder, then rerun")
