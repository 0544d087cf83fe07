"""The organs and traits from several slicings of one tiller, and the value they agree on.

A level-set skeleton depends on where its slices are cut: at a hard place of a noisy cloud (a
faint node, a blade touching the stem) a third of a slice can move a landmark by centimetres, and
so can differences in the last bits of a float between two machines. The skeleton is therefore
built with its slices cut at phase 0 and at each of `slicing_check_phases_mm`, the organs and
traits found on each (one reading per slicing; node 1, the panicle base and the panicle tip
pooled over the slicings first, cereal3d.tiller.pooled_cues), and each trait reported as the median of its
readings, with their range as its spread. Where any reading lies farther than
`slicing_tolerance_rel` (lengths) or `slicing_tolerance_deg` (angles) from that median, or no more
than half the slicings give one, the slicings do not agree and the trait is flagged
slicing_unstable: four slicings can agree on a node a slice away from the true one while the
fifth finds it, so a majority is no evidence that the value is right, and no value the slicings
disagree on is reported silently.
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
from cereal3d.tiller.pooled_cues import with_pooled_cues
from cereal3d.tiller.qc_flags import GroupFlags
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
    """One Slicing per phase: 0, then each of `slicing_check_phases_mm`, with node 1 and the
    panicle base pooled over them (cereal3d.tiller.pooled_cues). Raises the first slicing's
    InputError only when the organ search fails on every one."""
    graph, _ = tiller_graph(iso.points_mm, params)
    phases = (0.0, *params.slicing_check_phases_mm)
    found: list[Organs | None] = []
    first_error = None
    for phase in phases:
        skel = skeleton_from_base(iso.points_mm, iso.base_mm, params, phase, graph)
        try:
            found.append(find_organs(iso.points_mm, iso.colors, skel, params))
        except InputError as error:
            first_error = first_error or error
            found.append(None)
    if all(organs is None for organs in found):
        raise first_error
    pooled = with_pooled_cues(found, params)
    return [Slicing(phase, organs, {} if organs is None else traits_from_landmarks(organs.landmarks))
            for phase, organs in zip(phases, pooled)]


@dataclass(frozen=True)
class Consensus:
    """One trait over the slicings: `value` the median of their readings, `agreeing` the
    slicings (indices) whose reading agrees with it (`agree`), `stable` whether every reading
    does and they are more than half of all the slicings; `spread` the range of the readings (in
    the trait's unit; None with fewer than two); `value` None where no slicing gave one."""

    value: float | None
    spread: float | None
    agreeing: tuple[int, ...]
    stable: bool


def agree(reading: float, value: float, name: str, params: TillerParams) -> bool:
    """Whether a reading agrees with a trait's value: within `slicing_tolerance_deg` for an angle,
    within `slicing_tolerance_rel` of the value for a length."""
    if name.endswith("_deg"):
        return abs(reading - value) <= params.slicing_tolerance_deg
    return abs(reading - value) <= params.slicing_tolerance_rel * abs(value)


def consensus(readings: list[float | None], name: str, params: TillerParams) -> Consensus:
    """The consensus of one trait's readings, one per slicing (None: that slicing gave none).

    The median, not a group of agreeing readings: where the readings spread over more than the
    tolerance, which group is largest turns on the last reading in or out, while the median of
    five moves only as far as its middle readings do."""
    given = {i: float(v) for i, v in enumerate(readings) if v is not None and np.isfinite(v)}
    if not given:
        return Consensus(None, None, (), False)
    values = np.array(list(given.values()))
    value = float(np.median(values))
    agreeing = tuple(i for i, v in given.items() if agree(v, value, name, params))
    spread = float(values.max() - values.min()) if len(values) > 1 else None
    stable = len(agreeing) == len(given) and 2 * len(given) > len(readings)
    return Consensus(value, spread, agreeing, stable)


def consensus_by_trait(slicings: list[Slicing], params: TillerParams) -> dict[str, Consensus]:
    return {name: consensus([s.values.get(name) for s in slicings], name, params) for name in TRAITS}


def most_agreeing(slicings: list[Slicing], agreed: dict[str, Consensus]) -> Slicing:
    """The slicing (with organs) that agrees with the most traits' values, the earliest of those
    tied: its landmarks and organs are the ones written, so that they match the reported values
    wherever it agrees."""
    usable = [i for i, s in enumerate(slicings) if s.organs is not None]
    return slicings[max(usable, key=lambda i: (sum(i in c.agreeing for c in agreed.values()), -i))]


def flags_most_slicings_raise(slicings: list[Slicing]) -> GroupFlags:
    """The landmark-group flags that at least half of the slicings with organs raise.

    The landmarks written come from one slicing, but a doubt (a leaf numbering, a node) that most
    slicings raise holds for the values the slicings agree on, whether or not that one raised it.
    """
    usable = [s.organs for s in slicings if s.organs is not None]
    counts: dict[tuple[str, str], int] = {}
    for organs in usable:
        for group, flags in organs.flags.items():
            for flag in set(flags):
                counts[(group, flag)] = counts.get((group, flag), 0) + 1
    raised: dict[str, tuple[str, ...]] = {}
    for (group, flag), n in sorted(counts.items()):
        if 2 * n >= len(usable):
            raised[group] = (*raised.get(group, ()), flag)
    return raised
