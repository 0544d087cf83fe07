"""Tiller traits, automatically from the actual-size model or from CloudCompare picks.

Both modes end in the same place: a set of named landmarks fed to
`cereal3d.tiller.landmarks.traits_from_landmarks`, so a trait means the same thing whichever way it was
measured; the automatic mode measures on several slicings of its skeleton and reports the value
they agree on (cereal3d.tiller.slicings). Every trait carries its unit, its method, its QC flags
and, automatic, its spread over the slicings; a trait that could not be measured is None with a
flag saying why, never a silent number.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from cereal3d.errors import InputError
from cereal3d.tiller.landmarks import ANGLE_TRAITS, LEAVES, LENGTH_TRAITS, TRAITS, Landmarks, traits_from_landmarks
from cereal3d.tiller.isolate import Isolation, isolate_tiller
from cereal3d.tiller.organs import ORGANS
from cereal3d.tiller.params import TillerParams
from cereal3d.tiller.principal_axis import principal_axis
from cereal3d.tiller.qc_flags import GroupFlags, merge_flags
from cereal3d.tiller.slicings import (
    consensus_by_trait, flags_most_slicings_raise, measure_slicings, most_agreeing,
)

#: Which landmark groups (flag keys of Organs.flags) each trait depends on.
TRAIT_GROUPS: dict[str, tuple[str, ...]] = {
    "flag_leaf_length_cm": ("flag_leaf", "flag_leaf_tip"),
    "panicle_length_cm": ("panicle", "panicle_tip"),
    "first_internode_length_cm": ("panicle", "nodes", "node_1"),
    "stem_length_cm": ("stem", "panicle", "nodes"),
    "flag_leaf_angle_deg": ("flag_leaf",),
    "second_leaf_angle_deg": ("leaf2",),
    "third_leaf_angle_deg": ("leaf3",),
    "tiller_length_cm": ("stem", "panicle", "panicle_tip", "nodes"),
}
#: Isolation flags and the traits they cast doubt on (the others, e.g. wall_not_found when the model
#: was cropped to the tiller, are kept in traits.json's qc only).
ISOLATION_FLAG_TRAITS: dict[str, tuple[str, ...]] = {
    "clamp_not_found": ("stem_length_cm", "tiller_length_cm"),
    "stem_base_in_support": ("stem_length_cm", "tiller_length_cm"),
    "stem_beyond_clamp": ("stem_length_cm", "tiller_length_cm"),
    "colour_cast": ("stem_length_cm", "tiller_length_cm"),
    "stem_base_end_uncertain": TRAITS,
    "tiller_fragmented": TRAITS,
}


def implausible(values: dict[str, float], params: TillerParams) -> dict[str, list[str]]:
    """Flags, per trait, for values no cereal tiller has: a panicle or a flag leaf longer than
    `max_organ_to_stem` times the stem (on a cloud too noisy or incomplete for its organs to be
    told apart, the skeleton takes part of the stem, or a support, for a leaf or the panicle; every
    length, LENGTH_TRAITS, is then in doubt), and a leaf angle above `max_leaf_angle_deg` (a blade's first stretch
    pointing back to the stem base)."""
    flags: dict[str, list[str]] = {name: [] for name in TRAITS}
    stem = values.get("stem_length_cm")
    if stem is not None and any(values.get(organ, 0.0) > params.max_organ_to_stem * stem
                                for organ in ("panicle_length_cm", "flag_leaf_length_cm")):
        for name in LENGTH_TRAITS:
            if values.get(name) is not None:
                flags[name].append("implausible_proportions")
    for name in ANGLE_TRAITS.values():
        if values.get(name, 0.0) > params.max_leaf_angle_deg:
            flags[name].append("implausible_angle")
    return flags


def trait_unit(name: str) -> str:
    return "deg" if name.endswith("_deg") else "cm"


@dataclass(frozen=True)
class Trait:
    """A measured trait; `spread` (in `unit`) is how far the automatic mode's slicings spread it
    (cereal3d.tiller.slicings), None for picks or a single slicing."""

    value: float | None
    unit: str
    method: str
    flags: tuple[str, ...]
    spread: float | None = None

    def to_json(self) -> dict:
        return {"value": self.value, "unit": self.unit, "method": self.method, "flags": list(self.flags),
                "spread": self.spread}


@dataclass(frozen=True)
class AutoResult:
    """What the automatic mode found: landmarks, traits, and the geometry behind them."""

    traits: dict[str, Trait]
    landmarks: Landmarks
    points_mm: np.ndarray
    point_organ: np.ndarray
    skeleton_edges: list
    qc: dict = field(default_factory=dict)


def traits_with_flags(values: dict[str, float], method: str, group_flags: GroupFlags,
                      extra_flags: dict[str, list[str]] | None = None,
                      spreads: dict[str, float | None] | None = None) -> dict[str, Trait]:
    """Every trait (`values` from traits_from_landmarks), with the flags of the landmark groups it
    depends on and its spread; missing ones as None."""
    traits = {}
    for name in TRAITS:
        flags = sorted({f for g in TRAIT_GROUPS[name] for f in group_flags.get(g, [])}
                       | set((extra_flags or {}).get(name, [])))
        value = values.get(name)
        if value is not None and not np.isfinite(value):
            value, flags = None, sorted({*flags, "not_finite"})
        if value is None and not flags:
            flags = ["landmarks_missing"]
        spread = (spreads or {}).get(name)
        traits[name] = Trait(None if value is None else float(value), trait_unit(name), method, tuple(flags),
                             None if value is None else spread)
    return traits


def _broken_off(landmarks: Landmarks, leaf: str, leaf_pts: np.ndarray, dropped: np.ndarray,
                params: TillerParams) -> bool:
    """Whether dropped stray pieces lie just beyond the leaf's tip (a blade tip cut off by a hole):
    within `fragment_gap_mm` of the tip and farther from the collar, at least `bridge_min_points`
    of them, as many as make a piece worth bridging; or at least `tip_fragment_min_points` on the
    blade's course past its tip (within `trace_max_turn_deg` of the direction of the leaf's points
    `leaf_pts` over the last `collar_fit_mm`, or `link_mm` across it): a thin tip's last
    centimetres come out of multi-view stereo as a sparse strip. Fewer, or off the course, are the
    stray points that multi-view stereo scatters round any blade's edge."""
    tip, collar = landmarks[f"{leaf}_tip"], landmarks[f"{leaf}_collar"]
    near = dropped[np.linalg.norm(dropped - tip, axis=1) <= params.fragment_gap_mm]
    beyond = near[np.linalg.norm(near - collar, axis=1) > np.linalg.norm(tip - collar)]
    if len(beyond) >= params.bridge_min_points:
        return True
    last = leaf_pts[np.linalg.norm(leaf_pts - tip, axis=1) <= params.collar_fit_mm]
    if len(beyond) < params.tip_fragment_min_points or len(last) < 3:
        return False
    _, course = principal_axis(last, towards=tip - last.mean(axis=0))
    rel = beyond - tip
    along = rel @ course
    across = np.linalg.norm(rel - np.outer(along, course), axis=1)
    on_course = (along > 0) & (across <= params.link_mm + np.tan(np.radians(params.trace_max_turn_deg)) * along)
    return int(on_course.sum()) >= params.tip_fragment_min_points


def measure_auto(points_mm: np.ndarray, colors: np.ndarray, params: TillerParams, what: str) -> AutoResult:
    """Isolate the tiller, skeletonise it with its slices cut at each phase, find its organs and
    measure on each, and report per trait the value the slicings agree on with their spread
    (cereal3d.tiller.slicings); `what` names the sample. The landmarks and organs are those of
    the slicing that agrees with the most traits; a landmark's flags, that slicing's and those most
    slicings raise.

    `colors` are RGB in [0, 1] (zeros when the model has none). Raises InputError when the scene
    holds no tiller or more than one.
    """
    start = time.perf_counter()
    iso: Isolation = isolate_tiller(points_mm, colors, params, what)
    slicing_start = time.perf_counter()
    slicings = measure_slicings(iso, params)
    slicing_seconds = time.perf_counter() - slicing_start
    agreed = consensus_by_trait(slicings, params)
    chosen = most_agreeing(slicings, agreed)
    organs = chosen.organs
    extra: dict[str, list[str]] = {name: [] for name in TRAITS}
    for flag in iso.flags:
        for name in ISOLATION_FLAG_TRAITS.get(flag, ()):
            extra[name].append(flag)
    broken: GroupFlags = {}
    for leaf in (name for name in LEAVES if f"{name}_tip" in organs.landmarks):
        leaf_pts = iso.points_mm[organs.point_organ == ORGANS[leaf][0]]
        if _broken_off(organs.landmarks, leaf, leaf_pts, iso.dropped_mm, params):
            broken[f"{leaf}_tip"] = ("leaf_broken",)
    values = {name: c.value for name, c in agreed.items() if c.value is not None}
    for name, flags in implausible(values, params).items():
        extra[name].extend(flags)
    for name, c in agreed.items():
        if c.value is not None and not c.stable:
            extra[name].append("slicing_unstable")
    group_flags = merge_flags(organs.flags, flags_most_slicings_raise(slicings), broken)
    traits = traits_with_flags(values, "auto", group_flags, extra,
                               {name: c.spread for name, c in agreed.items()})
    qc = {
        "n_points_input": iso.n_input,
        "n_points_tiller": int(len(iso.points_mm)),
        "n_points_wall_or_behind": iso.n_wall_or_behind,
        "n_points_stray": iso.n_stray,
        "n_points_support": iso.n_support,
        "wall_found": iso.wall is not None,
        "colour_gains": None if iso.colour_gains is None else [round(float(g), 4) for g in iso.colour_gains],
        "isolation_flags": list(iso.flags),
        "values_per_slicing_phase_mm": {f"{s.phase_mm:g}": s.values for s in slicings},
        "landmarks_slicing_phase_mm": chosen.phase_mm,
        "seconds": round(time.perf_counter() - start, 2),
        "slicings_seconds": round(slicing_seconds, 2),
    }
    return AutoResult(traits, organs.landmarks, iso.points_mm, organs.point_organ, organs.skeleton_edges, qc)


def measure_landmarks(landmarks: Landmarks) -> dict[str, Trait]:
    """Traits from picked points; a trait whose picks are missing is None, flagged with what is missing."""
    needs = {
        "flag_leaf_length_cm": ["flag_leaf_collar", "flag_leaf_tip"],
        "panicle_length_cm": ["panicle_base", "panicle_tip"],
        "first_internode_length_cm": ["panicle_base", "node_1"],
        "stem_length_cm": ["stem_base", "panicle_base"],
        "tiller_length_cm": ["stem_base", "panicle_base", "panicle_tip"],
        **{trait: [f"{leaf}_collar", f"{leaf}_blade", f"{leaf}_stem"] for leaf, trait in ANGLE_TRAITS.items()},
    }
    missing = {name: [f"landmark_missing:{n}" for n in names if n not in landmarks] for name, names in needs.items()}
    return traits_with_flags(traits_from_landmarks(landmarks), "landmarks", {}, missing)


def combine(auto: dict[str, Trait] | None, picked: dict[str, Trait] | None, from_picks: set[str],
            auto_error: str | None) -> dict[str, Trait]:
    """Per trait: the picked value where the trait is switched to picks, the automatic one otherwise."""
    out = {}
    for name in TRAITS:
        if picked is not None and name in from_picks:
            out[name] = picked[name]
        elif auto is not None:
            out[name] = auto[name]
        else:
            out[name] = Trait(None, trait_unit(name), "auto", (f"auto_failed: {auto_error}",))
    return out


@dataclass(frozen=True)
class SampleResult:
    traits: dict[str, Trait]
    landmarks: Landmarks  # the landmarks the traits were computed from (auto, picks, or both)
    auto: AutoResult | None
    qc: dict


def measure_sample(points_mm: np.ndarray, colors: np.ndarray, picks: Landmarks | None, from_picks: set[str],
                   params: TillerParams, what: str) -> SampleResult:
    """One sample: automatic traits, picked traits where the sample has picks, or both combined.

    With picks for every trait, a failure of the automatic mode is recorded, not raised: the picks
    alone give the traits. Without picks, the automatic mode's InputError is the sample's error.
    """
    picked = measure_landmarks(picks) if picks is not None else None
    needs_auto = picks is None or not set(TRAITS) <= from_picks
    auto, auto_error = None, None
    try:
        auto = measure_auto(points_mm, colors, params, what)
    except InputError as error:
        if needs_auto:
            raise
        auto_error = error.problem
    traits = combine(auto.traits if auto else None, picked, from_picks if picks is not None else set(), auto_error)
    landmarks = dict(auto.landmarks) if auto else {}
    if picks is not None:
        landmarks.update(picks)
    qc = dict(auto.qc) if auto else {"auto_error": auto_error}
    if picks is not None and auto is not None:
        qc["auto_values"] = {name: auto.traits[name].value for name in TRAITS}
    return SampleResult(traits, landmarks, auto, qc)


def failed_sample(message: str) -> SampleResult:
    """A sample that could not be measured: every trait None, flagged with the error."""
    traits = {name: Trait(None, trait_unit(name), "auto", (f"error: {message}",)) for name in TRAITS}
    return SampleResult(traits, {}, None, {"error": message})
