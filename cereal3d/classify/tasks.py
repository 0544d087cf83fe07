"""Classification tasks (which label, which grains count) and the matrix a task is learnt from.

A task counts the grains whose label is known (a non-empty cell), that pass its `where` filter
(column -> allowed values) and, by default, carry no QC flag. Grains with a missing trait value are
left out and counted. Everything that would make the cross-validation meaningless is refused here,
before any model is fitted: one class, a binary task that is not two classes, a class with fewer
grains than folds, a trait column missing or all empty, and fewer scans than folds or a class on
too few scans for every training fold to hold it, unless the task allows plain folds then.

Plain folds are the fallback a task may allow (`when_few_scans: plain`) for a batch that has one
plate per class, as the demo has per variety: grouped folds cannot test a class whose only plate
is held out, and plain folds then measure plate and class together, so the figures may hold plate
effects (an upper bound). The task's data says so (`grouped` false, `not_grouped_because`), and the
stage flags every figure of the task and logs it.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import Any

import numpy as np
import pandas as pd

from cereal3d.errors import InputError
from cereal3d.grains.traits import TRAIT_COLUMNS


@dataclasses.dataclass(frozen=True)
class TaskSpec:
    """One task: the label column, binary or multi-class, the positive class of a binary task
    (F1 and AUC are that class's), which grains count, and what to do when its classes lie on too
    few scans for folds grouped by scan (refuse, or plain folds)."""

    name: str
    label: str
    kind: str                       # "binary" | "multiclass"
    positive: str | None
    where: dict[str, list[str]]
    when_few_scans: str             # "refuse" | "plain"

    @classmethod
    def from_config(cls, name: str, cfg: dict[str, Any]) -> TaskSpec:
        return cls(name, cfg["label"], cfg["kind"], cfg["positive"],
                   {column: list(values) for column, values in cfg["where"].items()},
                   cfg["when_few_scans"])


@dataclasses.dataclass(frozen=True)
class TaskData:
    """A task's grains: traits X (n, n_traits), labels y as class indices, the scan of each grain
    (the CV groups), the class names in index order, and the grains' table rows; whether its folds
    are grouped by scan, and if not, why."""

    X: np.ndarray
    y: np.ndarray
    groups: np.ndarray
    classes: list[str]
    traits: list[str]
    grains: pd.DataFrame
    n_flagged_left_out: int
    n_incomplete_left_out: int
    not_grouped_because: str        # empty when the folds are grouped by scan

    @property
    def grouped(self) -> bool:
        return not self.not_grouped_because

    @property
    def scheme(self) -> str:
        """The task's fold scheme: `grouped` by scan, or `plain` where the task allowed it."""
        return "grouped" if self.grouped else "plain"


def configured_traits(cfg: dict[str, Any]) -> list[str]:
    """The trait list of config `classify`: its `traits`, or the grains stage's 25 when null."""
    return list(cfg["traits"] or TRAIT_COLUMNS)


def check_traits(table: pd.DataFrame, traits: Sequence[str], source: str) -> None:
    """Refuse a table that lacks a trait column, holds one with no value at all or with one value
    for every grain (a failed measurement, not a trait), or a size (mm, mm2, mm3) not above 0."""
    missing = [t for t in traits if t not in table.columns]
    if missing:
        raise InputError(source, f"trait column(s) {', '.join(missing)} missing",
                         "use the grain_traits.tsv that the grains stage writes, or set "
                         "classify.traits to the columns the table has")
    values = table[list(traits)].apply(pd.to_numeric, errors="coerce")
    empty = [t for t in traits if values[t].isna().all()]
    if empty:
        raise InputError(source, f"trait column(s) {', '.join(empty)} hold no number",
                         "check the grains stage's log for why that trait was not measured, or "
                         "leave it out of classify.traits")
    constant = [t for t in traits if values[t].nunique() == 1]
    if constant:
        raise InputError(source, f"trait column(s) {', '.join(constant)} hold one value for "
                         "every grain", "check how the grains stage measured it, or leave it out "
                         "of classify.traits")
    sizes = [t for t in traits if t.endswith(("_mm", "_mm2", "_mm3"))]
    not_positive = [t for t in sizes if (values[t] <= 0).any()]
    if not_positive:
        raise InputError(source, f"size trait(s) {', '.join(not_positive)} hold values <= 0",
                         "a length, area or volume is positive; check the grains stage's output")


def task_data(table: pd.DataFrame, spec: TaskSpec, traits: Sequence[str], folds: int,
              exclude_flagged: bool, min_scans_per_class: int, source: str) -> TaskData:
    """The grains of `spec` from the grain-traits `table` (read from `source`), checked so that
    `folds`-fold cross-validation grouped by scan is meaningful: every class on at least
    `min_scans_per_class` scans (2 so that a training fold always holds it; 3 with nested grid
    search, so that its inner training folds do too), or, where the task allows plain folds
    instead, with the reason they are not grouped."""
    what = f"{source}, task {spec.name}"
    check_traits(table, traits, source)
    if spec.label not in table.columns:
        raise InputError(what, f"label column '{spec.label}' missing",
                         f"add it, or fix classify.tasks.{spec.name}.label")
    keep = table[spec.label].fillna("").astype(str).str.strip() != ""
    for column, allowed in spec.where.items():
        if column not in table.columns:
            raise InputError(what, f"filter column '{column}' missing",
                             f"fix classify.tasks.{spec.name}.where")
        keep &= table[column].astype(str).isin(allowed)
    flagged = keep & (table["flags"].fillna("").astype(str).str.strip() != "")
    n_flagged = int(flagged.sum()) if exclude_flagged else 0
    if exclude_flagged:
        keep &= ~flagged
    values = table[list(traits)].apply(pd.to_numeric, errors="coerce")
    incomplete = keep & values.isna().any(axis=1)
    keep &= ~incomplete
    grains = table[keep]
    labels = grains[spec.label].astype(str).str.strip().to_numpy()
    classes = _class_order(spec, sorted(set(labels)), what)
    _check_grains_per_class(labels, folds, what)
    not_grouped = _grouping_problem(grains, labels, folds, min_scans_per_class)
    if not_grouped and spec.when_few_scans == "refuse":
        raise InputError(what, not_grouped, "scan more plates of that class, filter it out with "
                         f"the task's where, or lower classify.folds; or set classify.tasks."
                         f"{spec.name}.when_few_scans to plain (folds not grouped, flagged)")
    y = np.array([classes.index(label) for label in labels], dtype=int)
    return TaskData(values[keep].to_numpy(float), y, grains["scan"].astype(str).to_numpy(),
                    classes, list(traits), grains, n_flagged, int(incomplete.sum()), not_grouped)


def _class_order(spec: TaskSpec, found: list[str], what: str) -> list[str]:
    """The classes, the positive one last for a binary task (so index 1 is the positive class)."""
    if len(found) < 2:
        raise InputError(what, f"only one class ({', '.join(found) or 'none'}) among the grains "
                         "it counts", "a classifier needs two; add scans of the other class or "
                         f"disable the task (classify.tasks.{spec.name})")
    if spec.kind == "multiclass":
        return found
    if len(found) != 2:
        raise InputError(what, f"binary task but the grains hold {len(found)} classes "
                         f"({', '.join(found)})", f"fix the label column or classify.tasks."
                         f"{spec.name}.where, or make the task multiclass")
    if spec.positive not in found:
        raise InputError(what, f"positive class '{spec.positive}' is not one of "
                         f"{', '.join(found)}", f"fix classify.tasks.{spec.name}.positive")
    return [c for c in found if c != spec.positive] + [spec.positive]


def _check_grains_per_class(labels: np.ndarray, folds: int, what: str) -> None:
    counts = pd.Series(labels).value_counts()
    few = counts[counts < folds]
    if len(few):
        raise InputError(what, "too few grains for the folds: " + ", ".join(
            f"{c} has {n}" for c, n in few.items()) + f", {folds}-fold cross-validation needs at "
            f"least {folds} per class", "scan more grains of that class or lower classify.folds")


def _grouping_problem(grains: pd.DataFrame, labels: np.ndarray, folds: int, min_scans: int
                      ) -> str:
    """Why folds grouped by scan cannot work for these grains, or '' if they can."""
    scans = grains["scan"].astype(str).to_numpy()
    if len(set(scans)) < folds:
        return f"{len(set(scans))} scans for {folds} folds grouped by scan"
    scans_per_class = pd.Series(scans).groupby(labels).nunique()
    few_scans = scans_per_class[scans_per_class < min_scans]
    if len(few_scans):
        return ("too few scans of " + ", ".join(f"{c} ({n})" for c, n in few_scans.items())
                + f": folds grouped by scan need every class on at least {min_scans} scans so "
                "that each training fold" + (" and its inner folds hold it" if min_scans > 2
                                             else " holds it"))
    return ""
