"""QC flags per landmark group ("stem", "panicle", "nodes", "node_1", each leaf and its tip):
each search returns the flags it raises with its result, and its caller merges them
(`merge_flags`), so that no search writes into flags it was handed and a flag's origin is the
function that returned it."""

from __future__ import annotations

from collections.abc import Iterable, Mapping

#: Flags per landmark group, in the order they were raised.
GroupFlags = dict[str, tuple[str, ...]]


def merge_flags(*parts: Mapping[str, Iterable[str]]) -> GroupFlags:
    """The flags of every part, per group: each group's flags in the order of the parts."""
    merged: dict[str, list[str]] = {}
    for part in parts:
        for group, flags in part.items():
            merged.setdefault(group, []).extend(flags)
    return {group: tuple(flags) for group, flags in merged.items()}
