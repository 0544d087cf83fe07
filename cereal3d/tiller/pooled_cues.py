"""Node 1, the panicle base and the panicle tip from the cues of every slicing of a tiller's skeleton.

Each slicing places node 1 and the panicle base from the stem's profile along its own axis
(cereal3d.tiller.profile). A cue near its threshold, a node's ring that stands out from the stem
by about `node_darkness` and `node_swelling`, passes on some slicings and not on others, and a
slicing on which it fails falls back to a weaker cue (the sheath's widening, which a noisy stem
fits as well centimetres away) that can land most of a sheath away; the same holds for the
panicle's neck, where the colour change and the narrowing agree on some slicings only. One
slicing's miss is no evidence against what another saw, so the cues are pooled: node 1 is the
ring that the most slicings see where node 1 is sought, the panicle base the neck where the most
slicings' two cues agree, the tip (which has no surer cue) the place most slicings give, and
every slicing takes them, so that the slicings agree on them. Without a surer cue on any
slicing, the place most slicings' own readings give is taken. Where the readings give more than
one place, or a slicing whose own cue held put it elsewhere, the landmark is flagged
slicings_disagree: a majority is no proof.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from cereal3d.tiller.organs import Organs
from cereal3d.tiller.params import TillerParams
from cereal3d.tiller.qc_flags import GroupFlags, merge_flags

#: A reading: the slicing it comes from (index), where (mm) and how strong.
Reading = tuple[int, np.ndarray, float]


def groups(readings: list[Reading], reach_mm: float) -> list[list[Reading]]:
    """The readings grouped by place, strongest first: each joins the first group whose strongest
    reading lies within `reach_mm` of it, or starts its own."""
    found: list[list[Reading]] = []
    for reading in sorted(readings, key=lambda r: (-r[2], r[0])):
        home = next((g for g in found if np.linalg.norm(g[0][1] - reading[1]) <= reach_mm), None)
        if home is None:
            found.append([reading])
        else:
            home.append(reading)
    return found


def most_seen(readings: list[Reading], reach_mm: float) -> tuple[np.ndarray, bool] | None:
    """The place that the most slicings' readings give (its strongest reading; on a tie, the
    group with the strongest), and whether readings give another place too; None without any."""
    found = groups(readings, reach_mm)
    if not found:
        return None
    best = max(found, key=lambda g: (len({i for i, _, _ in g}), g[0][2]))
    return best[0][1], len(found) > 1


def _without(flags: GroupFlags, dropped: dict[str, set[str]]) -> GroupFlags:
    return {group: tuple(f for f in values if f not in dropped.get(group, set())) for group, values in flags.items()}


def with_pooled(organs: list[Organs | None], name: str, group: str, sure: list[Reading], reach_mm: float,
                resolved: dict[str, set[str]] | None = None) -> list[Organs | None]:
    """Every slicing's organs that hold landmark `name` with it at the place the most slicings
    give (most_seen, within `reach_mm`): from the readings of the surest cue (`sure`), or, without
    any, from the slicings' own landmarks. Taken from the surest cue, it clears the doubts of the
    weaker ones (`resolved`, flags per group). It is flagged slicings_disagree in `group` where
    the readings it was taken from give more than one place, or where a slicing's own landmark,
    free of those doubts, lies farther than `reach_mm` from it: a slicing that missed the surest
    cue is no evidence against it, one whose own cue held is."""
    own = [(i, o.landmarks[name], 0.0) for i, o in enumerate(organs) if o is not None and name in o.landmarks]
    from_sure = most_seen(sure, reach_mm)
    pooled = from_sure or most_seen(own, reach_mm)
    if pooled is None:
        return organs
    position, elsewhere = pooled
    doubted = {i for i, o in enumerate(organs) if o is not None
               and any(set(o.flags.get(g, ())) & flags for g, flags in (resolved or {}).items())}
    elsewhere = elsewhere or any(np.linalg.norm(at - position) > reach_mm for i, at, _ in own if i not in doubted)
    out = []
    for o in organs:
        if o is None or name not in o.landmarks:
            out.append(o)
            continue
        flags = _without(o.flags, resolved or {}) if from_sure else o.flags
        if elsewhere:
            flags = merge_flags(flags, {group: ("slicings_disagree",)})
        out.append(replace(o, landmarks={**o.landmarks, name: position}, flags=flags))
    return out


def with_pooled_cues(organs: list[Organs | None], params: TillerParams) -> list[Organs | None]:
    """The slicings' organs with node 1, the panicle base and the panicle's tip pooled over them
    (with_pooled). Node 1's surest cue is a node's ring where node 1 is sought (Organs.node_1_rings;
    places within `node_min_internode_mm` are one); it clears the sheath widening's doubt. The
    panicle base's is a neck where the colour change and the narrowing agree (a base not flagged
    panicle_base_ambiguous; within `panicle_base_cues_mm`). The tip has no surer cue than its
    own (within `panicle_base_cues_mm`)."""
    rings = [(i, position, score) for i, o in enumerate(organs) if o is not None for position, score in o.node_1_rings]
    organs = with_pooled(organs, "node_1", "node_1", rings, params.node_min_internode_mm,
                         {"node_1": {"sheath_start_ambiguous"}, "nodes": {"node_not_found"}})
    necks = [(i, o.landmarks["panicle_base"], 1.0) for i, o in enumerate(organs) if o is not None
             and "panicle_base" in o.landmarks and "panicle_base_ambiguous" not in o.flags["panicle"]]
    organs = with_pooled(organs, "panicle_base", "panicle", necks, params.panicle_base_cues_mm,
                         {"panicle": {"panicle_base_ambiguous"}})
    return with_pooled(organs, "panicle_tip", "panicle_tip", [], params.panicle_base_cues_mm)
