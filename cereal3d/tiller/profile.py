"""Along the stem: where its radius or colour steps (a sheath's start, the panicle's neck) and its
node bands, from its points' arc lengths along the axis, distances from it and colours.

The searches fit the points themselves, not a binned profile, so that a few centimetres of a
noisy multi-view stereo stem still place a step to a few millimetres where the data can.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from cereal3d.tiller.params import TillerParams
from cereal3d.tiller.qc_flags import GroupFlags

#: Step of the searches along the stem for a step in radius or colour (mm), and the fewest points
#: each side of a candidate place for it to count.
SEARCH_STEP_MM = 0.5
MIN_SIDE_POINTS = 10


def luminance(colors: np.ndarray) -> np.ndarray:
    return colors @ np.array([0.299, 0.587, 0.114])


def chromaticity(colors: np.ndarray) -> np.ndarray:
    """Red and green shares of r + g + b: a surface's colour without the brightness that shading
    and the side a camera saw it from change."""
    return colors[:, :2] / np.maximum(colors.sum(axis=1, keepdims=True), 1e-6)


class BandScores(NamedTuple):
    """Per bin of arc length along the stem (centres, mm): how much darker and how much wider it is
    than the stem on both sides of it, in units of `node_darkness` and `node_swelling` (1 = just
    a band)."""

    centres: np.ndarray
    dark: np.ndarray
    swell: np.ndarray


def band_scores(s: np.ndarray, lum: np.ndarray, radius: np.ndarray, s_max: float,
                params: TillerParams) -> BandScores | None:
    """How band-like each bin `node_band_mm` / 2 long is (BandScores), from the stem's points' arc
    lengths, brightnesses and distances from the axis; None when the stem is too short or too
    empty to compare each bin with `node_window_mm` either side.

    A band is darker (or wider) than the stem on BOTH sides of it, so the step where a sheath
    starts or a colour changes is not taken for one."""
    step = params.node_band_mm / 2
    edges = np.arange(0.0, s_max + step, step)
    n_bins = len(edges) - 1
    gap, window = int(np.ceil(params.node_band_mm / step)), int(np.ceil(params.node_window_mm / step))
    if n_bins < 2 * window + 3:
        return None
    count, profiles = bin_medians(s, [lum, radius], edges)
    if np.count_nonzero(count) < 2 * window:
        return None
    dark_side, wide_side = (_side_medians(p, gap, window) for p in profiles)
    dark = (np.min(dark_side, axis=0) - profiles[0]) / np.maximum(np.min(dark_side, axis=0), 1e-6)
    swell = (profiles[1] - np.max(wide_side, axis=0)) / np.maximum(np.max(wide_side, axis=0), 1e-6)
    for score in (dark, swell):  # too near an end to compare both sides
        score[:window], score[n_bins - window:] = -np.inf, -np.inf
    return BandScores(0.5 * (edges[:-1] + edges[1:]), dark / params.node_darkness, swell / params.node_swelling)


def node_bands(scores: BandScores | None, params: TillerParams, both: bool = False) -> list[tuple[float, float]]:
    """The dark bands or swellings along the stem (candidate nodes; with `both`, the bands both
    darker and wider, as a node is): (arc length, score), base first, at least
    `node_min_internode_mm` apart, each the strongest near it."""
    if scores is None:
        return []
    score = np.minimum(scores.dark, scores.swell) if both else np.maximum(scores.dark, scores.swell)
    half = max(1, int(params.node_min_internode_mm / (params.node_band_mm / 2)))
    peaks: list[int] = []
    for i in np.argsort(-score, kind="stable"):
        if score[i] < 1.0:
            break
        if all(abs(i - j) > half for j in peaks):
            peaks.append(i)
    return sorted((float(scores.centres[i]), float(score[i])) for i in peaks)


def bin_medians(s: np.ndarray, values: list[np.ndarray], edges: np.ndarray) -> tuple[np.ndarray, list[np.ndarray]]:
    """The points per bin of arc length (`edges`; points beyond them count in the end bins) and,
    per array of `values`, the median in each bin, interpolated across the empty ones."""
    n_bins = len(edges) - 1
    b = np.clip(np.digitize(s, edges) - 1, 0, n_bins - 1)
    count = np.bincount(b, minlength=n_bins)
    filled = count > 0
    centres = 0.5 * (edges[:-1] + edges[1:])
    order = np.argsort(b, kind="stable")
    splits = np.cumsum(count)[:-1]
    profiles = []
    for v in values:
        med = np.array([np.median(g) if len(g) else np.nan for g in np.split(v[order], splits)])
        profiles.append(np.interp(centres, centres[filled], med[filled]) if filled.any() else med)
    return count, profiles


def _side_medians(profile: np.ndarray, gap: int, window: int) -> np.ndarray:
    """Median of the profile just before and just after each bin, leaving out `gap` bins around it."""
    padded = np.pad(profile, window, mode="edge")
    windows = np.lib.stride_tricks.sliding_window_view(padded, 2 * window + 1)
    before = np.median(windows[:, : window - gap + 1], axis=1)
    after = np.median(windows[:, window + gap:], axis=1)
    return np.stack([before, after])


class Sheaths(NamedTuple):
    """What the stem says about the leaves' sheaths (nodes_at_sheath_starts)."""

    nodes: list[float]  # arc lengths of the nodes, from node 1 down, then the bands below
    collars: list[float]  # the collars from the flag leaf down, those of sheaths whose blade is lost among them
    bladeless: list[int]  # ranks in `collars` (0 = the flag leaf) of the sheaths whose blade is lost
    doubtful: list[int]  # ranks from which on the numbering is in doubt: maybe such a sheath there
    node_1_rings: list[tuple[float, float]]  # the swellings (arc length, score) where node 1 was sought


def nodes_at_sheath_starts(candidates: list[float], swellings: list[tuple[float, float]], collars: list[float],
                           s_panicle: float, n_leaves: int, s: np.ndarray, radius: np.ndarray, chroma: np.ndarray,
                           params: TillerParams) -> tuple[Sheaths, GroupFlags]:
    """Nodes, knowing that each leaf's sheath grows from its node: below each collar (from the flag
    leaf down, the first `n_leaves`; a sheath is at most `max_sheath_mm` long), and above the next
    collar down, the node is the strongest of the `swellings` there (bands both darker and wider
    than the stem either side, node_bands with `both`: a node's ring, which neither a shadow nor a
    blade lying against the stem is); without one, where the stem's colour changes to the
    sheath's when it clearly does; otherwise the candidate band (`candidates`, darker or wider)
    nearest the place where the stem widens into the sheath, or the widening itself when no band
    is near. On a stereo stem the node's ring is the surest of these cues: on demo captures D01
    and D02 the sheath's widening fitted as well 8 cm from the node, and a stretch of culm
    tinted by the wall behind it passed the colour test 4 cm from it. Bands inside a sheath, or
    above the flag collar, are not nodes.

    A leaf whose blade is lost (broken off, or not reconstructed) leaves its sheath: one is sought
    between each node and the next collar down, and between the flag collar and the panicle base
    (`s_panicle`), and counts as a leaf there, so that the leaves below keep their numbers
    (with_lost_blade). Also returns the flags, under "nodes", and node 1's doubt, which the first
    internode alone depends on, under "node_1"."""
    sheaths = Sheaths([], list(collars), [], [], [])
    if collars:
        sheaths = with_lost_blade(0, collars[0] + params.collar_fit_mm, s_panicle - params.collar_fit_mm, s, radius,
                                  params, sheaths)
    s_flag = sheaths.collars[0] if sheaths.collars else s_panicle
    nodes, remaining = [], sorted((c for c in candidates if c < s_flag - params.node_band_mm), reverse=True)
    nodes_flags: list[str] = []
    node_1_flags: list[str] = []
    upper = np.inf
    k = 0
    while k < min(len(sheaths.collars), n_leaves):
        collars = sheaths.collars  # grows with the collars of sheaths whose blade is lost
        collar = collars[k]
        # the longest sheath, plus two windows of the stem below it: a sheath nearly that long
        # still has a lower stretch to be told from
        reach = params.max_sheath_mm + 2 * params.node_window_mm
        lo = max(collar - reach, collars[k + 1] if k + 1 < len(collars) else 0.0, 0.0)
        s_lo, s_hi = lo + params.node_band_mm, collar - params.collar_fit_mm
        if k == 0:
            sheaths = sheaths._replace(node_1_rings=[(at, score) for at, score in swellings if s_lo <= at <= s_hi])
        node = strongest_between(swellings, s_lo, s_hi)
        if node is None:
            node = colour_change_s(s, chroma, s_lo, s_hi, params)
        below = [c for c in remaining if c < min(collar, upper) - params.node_band_mm]
        if node is None:
            node, widening_flags, doubts = _node_at_widening(below, s, radius, lo, collar, params)
            nodes_flags.extend(widening_flags)
            if k == 0:
                node_1_flags.extend(doubts)
        if node is None:
            break
        nodes.append(node)
        remaining = [c for c in remaining if c < node - params.node_min_internode_mm]
        upper = node
        if k + 1 < len(collars):
            sheaths = with_lost_blade(k + 1, collars[k + 1] + params.collar_fit_mm, node - params.node_band_mm, s,
                                      radius, params, sheaths)
        k += 1
    return sheaths._replace(nodes=nodes + remaining), {"nodes": tuple(nodes_flags), "node_1": tuple(node_1_flags)}


def strongest_between(bands: list[tuple[float, float]], s_lo: float, s_hi: float) -> float | None:
    """Arc length of the strongest of the bands (arc length, score) between s_lo and s_hi; None
    when there is none."""
    inside = [(score, at) for at, score in bands if s_lo <= at <= s_hi]
    return max(inside)[1] if inside else None


def with_lost_blade(rank: int, s_lo: float, s_hi: float, s: np.ndarray, radius: np.ndarray,
                    params: TillerParams, sheaths: Sheaths) -> Sheaths:
    """`sheaths` with what a sheath whose blade is lost between s_lo and s_hi (bladeless_sheath_s)
    says: one that fits at least `bladeless_sheath_min_fit` counts as the leaf of `rank` (its top
    end joins the collars there); one that fits at least `bladeless_sheath_doubt_fit` puts the
    numbering from `rank` on in doubt (on a noisy stem a lost blade's sheath fits less well, and
    so does the noise of a bare stem)."""
    found = bladeless_sheath_s(s, radius, s_lo, s_hi, params)
    if found is None:
        return sheaths
    top, explained = found
    if explained >= params.bladeless_sheath_min_fit:
        collars = list(sheaths.collars)
        collars.insert(rank, top)
        return sheaths._replace(collars=collars, bladeless=[*sheaths.bladeless, rank])
    if explained >= params.bladeless_sheath_doubt_fit:
        return sheaths._replace(doubtful=[*sheaths.doubtful, rank])
    return sheaths


def bladeless_sheath_s(s: np.ndarray, radius: np.ndarray, s_lo: float, s_hi: float, params: TillerParams
                       ) -> tuple[float, float] | None:
    """The upper end (the collar) of the stretch between s_lo and s_hi most like a sheath without
    its blade, and the share of the variance of the stem's radius profile it explains; None when
    there is no such stretch.

    A sheath is a stretch of the stem at least `bladeless_sheath_min_mm` long and at least
    `sheath_min_widening` (relative) wider than the stem on both sides of it, each side at least
    `node_window_mm` long. The fit is one width for it and one for the stem around it, to the
    medians of bins `node_band_mm` / 2 long (a blade lying against the stem for a while moves a
    median little). A stretch of the exposed stem between two leaves is one width, give or take
    its noise."""
    step = params.node_band_mm / 2
    edges = np.arange(s_lo, s_hi + step, step)
    n = len(edges) - 1
    side, shortest = int(np.ceil(params.node_window_mm / step)), int(np.ceil(params.bladeless_sheath_min_mm / step))
    if n < 2 * side + shortest:
        return None
    inside = (s >= edges[0]) & (s < edges[-1])
    count, (profile,) = bin_medians(s[inside], [radius[inside]], edges)
    if np.count_nonzero(count) < 2 * side + shortest:
        return None
    total, total_sq = np.concatenate([[0.0], np.cumsum(profile)]), float(np.sum(profile ** 2))
    variance = total_sq - total[-1] ** 2 / n
    i, j = np.meshgrid(np.arange(n + 1), np.arange(n + 1), indexing="ij")
    n_in, n_out = np.maximum(j - i, 1), np.maximum(n - (j - i), 1)
    sum_in = total[j] - total[i]
    wide = sum_in / n_in >= (1 + params.sheath_min_widening) * (total[-1] - sum_in) / n_out
    ok = (i >= side) & (j - i >= shortest) & (n - j >= side) & wide
    if not ok.any() or variance <= 0:
        return None
    explained = np.where(ok, 1 - (total_sq - sum_in ** 2 / n_in - (total[-1] - sum_in) ** 2 / n_out) / variance,
                         -np.inf)
    best = np.unravel_index(int(np.argmax(explained)), explained.shape)
    return float(edges[best[1]]), float(explained[best])


def _node_at_widening(below: list[float], s: np.ndarray, radius: np.ndarray, lo: float, collar: float,
                      params: TillerParams) -> tuple[float | None, tuple[str, ...], tuple[str, ...]]:
    """The candidate band (arc lengths `below`) nearest where the stem widens into the sheath
    between lo and `collar_fit_mm` below the collar (nearer, the blade's base widens the stem);
    the widening itself when no band is near; the highest band, flagged sheath_start_not_found,
    when the stem does not widen; None when there is neither. Returns it with its flags and its
    doubt: sheath_start_ambiguous for a widening that another place far from it fits within
    `sheath_fit_margin` as well (a noisy stem: the data cannot say where the sheath starts)."""
    start, margin = sheath_start_s(s, radius, lo, collar - params.collar_fit_mm, params)
    doubts = ("sheath_start_ambiguous",) if start is not None and margin < params.sheath_fit_margin else ()
    if start is not None:
        flags: tuple[str, ...] = ()
    elif not below:
        return None, (), doubts
    else:
        flags, start = ("sheath_start_not_found",), below[0]
    near = [c for c in below if abs(c - start) <= params.node_window_mm]
    return (min(near, key=lambda c: abs(c - start)) if near else start), flags, doubts


def two_stretch_fit(along: np.ndarray, values: np.ndarray, s_lo: float, s_hi: float, window: float,
                    rising: bool = False) -> tuple[float | None, np.ndarray, np.ndarray, float]:
    """The split of points (sorted arc lengths `along`, `values` per point and channel) into a
    lower and an upper stretch, each at least `window` long and `MIN_SIDE_POINTS` strong, that fits
    one value to each best (least absolute deviations: a stretch's odd points, a blade lying
    against the stem for a while, pull a median little). Returns the split (None when there is
    none), upper minus lower, the median absolute residual per channel, and the margin: how much
    more (relative) the best split farther than 2 x `window` away costs (inf when there is none;
    near 0 when the data cannot say where the step is). With `rising`, only splits where the
    (single-channel) value goes up are fitted."""
    best, best_cost = None, np.inf
    step, spread = np.zeros(values.shape[1]), np.ones(values.shape[1])
    tried: list[tuple[float, float]] = []
    for c in np.arange(s_lo + window, s_hi - window, SEARCH_STEP_MM):
        k = int(np.searchsorted(along, c))
        if k < MIN_SIDE_POINTS or len(along) - k < MIN_SIDE_POINTS:
            continue
        lower, upper = np.median(values[:k], axis=0), np.median(values[k:], axis=0)
        if rising and upper[0] <= lower[0]:
            continue
        residual = np.abs(np.vstack([values[:k] - lower, values[k:] - upper]))
        cost = float(residual.sum())
        tried.append((float(c), cost))
        if cost < best_cost:
            best, best_cost, step, spread = float(c), cost, upper - lower, np.median(residual, axis=0)
    far = [cost for c, cost in tried if best is not None and abs(c - best) > 2 * window]
    margin = (min(far) - best_cost) / max(best_cost, 1e-9) if far else np.inf
    return best, step, spread, margin


def _sorted_within(s: np.ndarray, values: np.ndarray, s_lo: float, s_hi: float) -> tuple[np.ndarray, np.ndarray]:
    """The points between s_lo and s_hi, sorted by arc length: (arc lengths, values)."""
    inside = (s >= s_lo) & (s <= s_hi)
    order = np.argsort(s[inside], kind="stable")
    return s[inside][order], values[inside][order]


def colour_change_s(s: np.ndarray, chroma: np.ndarray, s_lo: float, s_hi: float, params: TillerParams
                    ) -> float | None:
    """Where along [s_lo, s_hi] the stem changes from one colour to another: the two-stretch fit
    of its chromaticities (each channel in units of its spread). None when the two colours differ
    by less than `sheath_colour_contrast` times the points' spread about them (the median absolute
    residual) in every channel (no clear change: shading alone changes brightness, not
    chromaticity; the spread about the two colours, not about one, so that a clear change does
    not widen its own yardstick), or when the change is gradual: across the split, within
    `node_window_mm`, less than `sheath_colour_sharpness` of it (a culm that yellows along its
    length is no sheath's start)."""
    along, colour = _sorted_within(s, chroma, s_lo, s_hi)
    if len(along) < 2 * MIN_SIDE_POINTS:
        return None
    centre = np.median(colour, axis=0)
    colour = (colour - centre) / np.maximum(np.median(np.abs(colour - centre), axis=0), 1e-6)
    best, step, spread, _ = two_stretch_fit(along, colour, s_lo, s_hi, params.node_window_mm)
    channel = int(np.argmax(np.abs(step) / np.maximum(spread, 1e-6)))
    if best is None or abs(step[channel]) < params.sheath_colour_contrast * spread[channel]:
        return None
    w = params.node_window_mm
    just_below = colour[(along >= best - w) & (along < best), channel]
    just_above = colour[(along >= best) & (along < best + w), channel]
    if min(len(just_below), len(just_above)) < MIN_SIDE_POINTS:
        return None
    local = abs(np.median(just_above) - np.median(just_below))
    return best if local >= params.sheath_colour_sharpness * abs(step[channel]) else None


def sheath_start_s(s: np.ndarray, radius: np.ndarray, s_lo: float, s_hi: float, params: TillerParams
                   ) -> tuple[float | None, float]:
    """Where along [s_lo, s_hi] the stem widens into a sheath going towards the panicle: the
    two-stretch fit of its points' distances from the axis, when the upper stretch is at least
    `sheath_min_widening` (relative) wider; else None. A fit over the whole stretch, not a step between
    neighbouring windows: a sheath widens the stem by a fraction of a millimetre, less than the
    noise of a few centimetres of a multi-view stereo stem, and a blade lying against the stem or
    a hole's edge makes sharper local steps than the sheath's start. Also returns the fit's margin
    (see two_stretch_fit)."""
    along, r = _sorted_within(s, radius, s_lo, s_hi)
    if len(along) < 2 * MIN_SIDE_POINTS:
        return None, np.inf
    best, step, _, margin = two_stretch_fit(along, r[:, None], s_lo, s_hi, params.node_window_mm, rising=True)
    if best is None:
        return None, np.inf
    lower = float(np.median(r[along < best]))
    return (best, margin) if step[0] >= params.sheath_min_widening * max(lower, 1e-6) else (None, np.inf)


def radius_step(s: np.ndarray, radius: np.ndarray, s_lo: float, s_hi: float, params: TillerParams) -> float | None:
    """Where the axis narrows going towards the panicle most sharply within [s_lo, s_hi] (the
    peduncle becoming the rachis), or None when no step of at least `node_swelling` (relative)
    stands out."""
    w = params.node_window_mm / 2
    best, best_drop = None, params.node_swelling
    for c in np.arange(s_lo, s_hi + SEARCH_STEP_MM / 2, SEARCH_STEP_MM):
        before = radius[(s >= c - w) & (s < c)]
        after = radius[(s >= c) & (s < c + w)]
        if len(before) < MIN_SIDE_POINTS or len(after) < MIN_SIDE_POINTS:
            continue
        r0, r1 = np.median(before), np.median(after)
        drop = (r0 - r1) / max(r0, 1e-6)
        if drop > best_drop:
            best, best_drop = float(c), drop
    return best


def panicle_base_s(s: np.ndarray, radius: np.ndarray, chroma: np.ndarray, s_lo: float, s_branch: float,
                   params: TillerParams) -> tuple[float, tuple[str, ...]]:
    """Arc length of the panicle base (the neck node), from the stem's points near the axis
    (arc lengths, distances, chromaticities) between the last collar and past the first branching
    (`s_branch`). First choice: where the peduncle's colour changes to the panicle's, when it
    clearly does before `s_branch` + `node_band_mm` (on a tiller whose flag leaf touches the
    panicle, its lowest branches may join the leaf in the skeleton, and the first branching seen
    comes late). Otherwise where the peduncle narrows to the rachis within `collar_fit_mm` before
    the first branching. Otherwise the first branching, flagged panicle_base_ambiguous; so is the
    colour change where the narrowing is found too, farther than `panicle_base_cues_mm` from it
    (each cue alone can be wrong: on a thinned cloud the colours changed 6 cm before the neck).
    Returns it with its flags."""
    change = colour_change_s(s, chroma, s_lo, s_branch + params.node_window_mm, params)
    neck = radius_step(s, radius, max(s_lo, s_branch - params.collar_fit_mm), s_branch + params.node_band_mm, params)
    if change is not None and change <= s_branch + params.node_band_mm:
        cues_apart = neck is not None and abs(change - neck) > params.panicle_base_cues_mm
        return change, ("panicle_base_ambiguous",) if cues_apart else ()
    if neck is None:
        return s_branch, ("panicle_base_ambiguous",)
    return neck, ()
