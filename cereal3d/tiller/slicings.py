"""The organs and traits from several slicings of one tiller, and the value they agree on.

A level-set skeleton depends on where its slices are cut: at a hard place of a noisy cloud (a
faint node, a blade touching the stem) a third of a slice can move a landmark by centimetres, and
so can differences in the last bits of a float between two machines. The skeleton is therefore
built with its slices cut at phase 0 and at each of `slicing_check_phases_mm`, the organs and
traits found on each (one reading per slicing), and each trait reported as the median of the
largest group of readings that agree within `slicing_tolerance_rel` (lengths) or
`slicing_tolerance_deg` (angles), when that group holds more than half the slicings. Without such
a majority the trait is the median of all its readings, flagged slicing_unstable: no slicing's
value is picked silently.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse import csr_matrix

from cereal3d.errors import InputError
from cereal3d.tiller.holes import hole_bridges
from cereal3d.tiller.isolate import Isolation, tiller_graph
from cereal3d.tiller.landmarks import TRAITS, traits_from_landmarks
from cereal3d.tiller.organs import Organs, find_organs
from cereal3d.tiller.params import TillerParams
from cereal3d.tiller.skeleton import Skeleton, level_set_skeleton, with_edges


def skeleton_from_base(points: np.ndarray, base_mm: np.ndarray, params: TillerParams,
                       phase_mm: float = 0.0, graph: csr_matrix | None = None) -> Skeleton:
    """Level-set skeleton rooted at the points nearest the stem base, its slices cut `phase_mm`
    later than from the root, on `graph` (the tiller's neighbour graph, built when not given);
    built again across the holes the first one shows (cereal3d.tiller.holes), when it shows any."""
    if graph is None:
        graph, _ = tiller_graph(points, params)
    d = np.linalg.norm(points - base_mm, axis=1)
    sources = np.flatnonzero(d <= d.min() + params.link_mm)
    skel = level_set_skeleton(points, graph, sources, params.slice_mm, phase_mm)
    bridges = hole_bridges(points, skel, params.bridge_mm, params.look_slices)
    if not bridges:
        return skel
    return level_set_skeleton(points, with_edges(graph, bridges), sources, params.slice_mm, phase_mm)


@dataclass(frozen=True)
class Slicing:
    """The organs and traits (traits_from_landmarks) from the skeleton with its slices cut
    `phase_mm` later; `organs` None where the organ search failed on it."""

    phase_mm: float
    organs: Organs | None
    values: dict[str, float]


def measure_slicings(iso: Isolation, params: TillerParams) -> list[Slicing]:
    """One Slicing per phase: 0, then each of `slicing_check_phases_mm`. Raises the first
    slicing's InputError only when the organ search fails on every one."""
    graph, _ = tiller_graph(iso.points_mm, params)
    slicings, first_error = [], None
    for phase in (0.0, *params.slicing_check_phases_mm):
        skel = skeleton_from_base(iso.points_mm, iso.base_mm, params, phase, graph)
        try:
            organs = find_organs(iso.points_mm, iso.colors, skel, params)
        except InputError as error:
            first_error = first_error or error
            slicings.append(Slicing(phase, None, {}))
            continue
        slicings.append(Slicing(phase, organs, traits_from_landmarks(organs.landmarks)))
    if all(s.organs is None for s in slicings):
        raise first_error
    return slicings


@dataclass(frozen=True)
class Consensus:
    """One trait over the slicings: `value` the median of the largest agreeing group of readings
    (`agreeing`, indices into the slicings) when it holds more than half the slicings
    (`majority`), else the median of every reading; `spread` the range of every reading (the
    trait's unit; None with fewer than two readings); `value` None where no slicing gave one."""

    value: float | None
    spread: float | None
    agreeing: tuple[int, ...]
    majority: bool


def agree(low: float, high: float, name: str, params: TillerParams) -> bool:
    """Whether two readings of a trait (low <= high) agree: within `slicing_tolerance_deg` for an
    angle, within `slicing_tolerance_rel` of the smaller for a length."""
    if name.endswith("_deg"):
        return high - low <= params.slicing_tolerance_deg
    return high - low <= params.slicing_tolerance_rel * abs(low)


def consensus(readings: list[float | None], name: str, params: TillerParams) -> Consensus:
    """The consensus of one trait's readings, one per slicing (None: that slicing gave none).

    The agreeing group is the largest run of sorted readings whose ends agree (`agree`); of
    groups as large, the narrowest, then the one holding the earliest slicing: so the same
    readings give the same value whatever their order of arrival in the last bit."""
    given = [(float(v), i) for i, v in enumerate(readings) if v is not None and np.isfinite(v)]
    if not given:
        return Consensus(None, None, (), False)
    values = np.array([v for v, _ in given])
    order = np.argsort(values, kind="stable")
    best: tuple | None = None
    for lo in range(len(order)):
        hi = lo
        while hi + 1 < len(order) and agree(values[order[lo]], values[order[hi + 1]], name, params):
            hi += 1
        members = tuple(sorted(given[j][1] for j in order[lo:hi + 1]))
        key = (-len(members), values[order[hi]] - values[order[lo]], members[0])
        if best is None or key < best[0]:
            best = (key, members)
    members = best[1]
    majority = 2 * len(members) > len(readings)
    chosen = [v for v, i in given if i in members] if majority else list(values)
    spread = float(values.max() - values.min()) if len(values) > 1 else None
    return Consensus(float(np.median(chosen)), spread, members, majority)


def consensus_by_trait(slicings: list[Slicing], params: TillerParams) -> dict[str, Consensus]:
    return {name: consensus([s.values.get(name) for s in slicings], name, params) for name in TRAITS}


def most_agreeing(slicings: list[Slicing], agreed: dict[str, Consensus]) -> Slicing:
    """The slicing (with organs) in the agreeing group of the most traits, the earliest of those
    tied: its landmarks and organs are the ones written, so that they match the reported values
    wherever it agrees."""
    usable = [i for i, s in enumerate(slicings) if s.organs is not None]
    return slicings[max(usable, key=lambda i: (sum(i in c.agreeing for c in agreed.values()), -i))]
