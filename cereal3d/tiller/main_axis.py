"""The stem's axis through the level-set skeleton, which is rooted at the stem base: at every fork
the straightest round branch (a blade leaves the stem at an angle and is a flat strip; the stem
goes on round), smoothed, started where the stem comes out of the clamp, and extended to the
stem base. The test of slices for a blade's (`blade_like`) is shared with the leaves' search and
the check that the axis did not follow a blade (`blade_like_run_mm`)."""

from __future__ import annotations

import numpy as np

from cereal3d.tiller.params import TillerParams
from cereal3d.tiller.principal_axis import principal_axis
from cereal3d.tiller.polyline import arc_length, point_along
from cereal3d.tiller.skeleton import Skeleton, subtree_sizes


#: A child carrying less than this share of its biggest sibling's points is a stub (a spur, a
#: blade's tip), not the axis going on.
STUB_FRACTION = 0.1

#: With `dominant_first` (main_axis), a round child carrying at least this share of a fork's
#: points is the rachis going on, even where a sibling looks straighter.
DOMINANT_FRACTION = 0.75

#: What being that dominant round child is worth, in cosine of straightness (about 40 degrees of
#: turn near a straight line).
DOMINANT_BONUS = 0.3


def main_axis(skel: Skeleton, children: list[list[int]], params: TillerParams, round_first: bool = False,
              dominant_first: bool = False) -> list[int]:
    """Nodes from the root along the stem and on through the panicle: straightest round child
    (flatness is not held against a child that carries most of the fork's points), and of children
    about as straight, the one carrying most points.

    Two second looks (find_organs):
    - `round_first`: flatness is held against a child whenever a sibling is round and no stub,
      for where the axis went along a blade that touches the panicle, through which the geodesics
      reach most of the panicle;
    - `dominant_first`: a round child carrying most of the fork's points (`DOMINANT_FRACTION`) is
      preferred to a straighter one, for where the axis went along a panicle branch that runs
      merged with the rachis for some centimetres: the merged slices' centroids drift towards the
      branch, so it looks straighter than the rachis, and the rachis then passes for a leaf."""
    size = subtree_sizes(skel, children)
    root = int(np.argmin(np.where(skel.parent < 0, skel.geodesic_mm, np.inf) - skel.n_points * 1e-9))
    path = [root]
    look = params.look_slices
    while children[path[-1]]:
        kids = children[path[-1]]
        if len(kids) == 1:
            path.append(kids[0])
            continue
        back = skel.positions[path[-1]] - skel.positions[path[max(0, len(path) - 1 - look)]]
        aheads = [_straight_path(skel, kid, children, size, back, look) for kid in kids]
        blade = [blade_like(skel, ahead, params) for ahead in aheads]
        stub = [size[kid] < STUB_FRACTION * max(size[k] for k in kids) for kid in kids]  # a spur or a blade tip
        round_sibling = [any(not b and not st for b, st, k in zip(blade, stub, kids) if k != kid) for kid in kids]
        total = sum(size[k] for k in kids)
        scores = []
        for j, (kid, ahead) in enumerate(zip(kids, aheads)):
            forward = skel.positions[ahead[-1]] - skel.positions[path[-1]]
            cos = float(back @ forward / (np.linalg.norm(back) * np.linalg.norm(forward) + 1e-9))
            # a branch carrying most of the fork's points is the stem going on, even where a sheath
            # or a blade not yet split off makes it look flat; a blade carries only itself
            carries_most = size[kid] >= 0.5 * total
            flat = blade[j] and (not carries_most or (round_first and round_sibling[j]))
            dominant = dominant_first and not blade[j] and size[kid] >= DOMINANT_FRACTION * total
            scores.append(cos - 0.6 * flat - 2.0 * stub[j] + DOMINANT_BONUS * dominant
                          if len(path) > 1 else size[kid])
        top = max(scores)
        # as straight as each other: past a collar the stem carries the panicle, a blade only itself
        tied = [k for k, sc in zip(kids, scores) if sc >= top - params.axis_tie_cos]
        best = max(tied, key=lambda k: size[k])
        path.append(best)
    return path


def _straight_path(skel: Skeleton, start: int, children: list[list[int]], size: np.ndarray,
                   direction: np.ndarray, n: int) -> list[int]:
    """`n` nodes from `start`, always into the child that best keeps `direction` (a branch leaves
    at an angle; the axis goes on), among the children that are not stubs (a spur's one or two
    nodes would end the look ahead where the structure goes on)."""
    path = [start]
    unit = direction / max(np.linalg.norm(direction), 1e-9)
    while len(path) < n and children[path[-1]]:
        here = skel.positions[path[-1]]
        kids = children[path[-1]]
        biggest = max(size[c] for c in kids)
        path.append(max((c for c in kids if size[c] >= STUB_FRACTION * biggest),
                        key=lambda c: float((skel.positions[c] - here) @ unit)
                        / (np.linalg.norm(skel.positions[c] - here) + 1e-9)))
    return path


def _flatness(skel: Skeleton, nodes: list[int] | np.ndarray) -> float:
    """Median ratio of first to second cross-section width: a blade is a flat strip (ratio >> 1)."""
    w = skel.widths_mm[np.asarray(nodes)]
    return float(np.median(w[:, 0] / np.maximum(w[:, 1], 1e-3)))


def blade_like(skel: Skeleton, nodes: list[int] | np.ndarray, params: TillerParams) -> bool:
    """Whether these slices are a blade's: flat, and wide (a spikelet is flat but narrow)."""
    return bool(_flatness(skel, nodes) >= params.blade_flatness
                and np.median(skel.widths_mm[np.asarray(nodes), 0]) >= params.blade_min_width_mm)


def blade_like_run_mm(skel: Skeleton, axis: list[int], axis_s: np.ndarray, s_end: float,
                      params: TillerParams) -> float:
    """The longest stretch of the axis before `s_end` along which its slices, taken over
    `collar_fit_mm`, look like a blade's. Past a collar the stem looks so only until the blade has
    split off it; much longer, and the axis has followed a blade instead of the peduncle."""
    look = params.look_slices
    longest, start = 0.0, None
    for i in range(int(np.searchsorted(axis_s, s_end))):
        if blade_like(skel, axis[i:i + look], params):
            start = i if start is None else start
            longest = max(longest, float(axis_s[i] - axis_s[start]))
        else:
            start = None
    return longest


def smooth_axis(skel: Skeleton, axis: list[int], params: TillerParams) -> np.ndarray:
    """The stem axis polyline: node centroids, where wide (a leaf not yet separated) interpolated."""
    pos = skel.positions[axis].copy()
    width = skel.widths_mm[axis]
    typical = np.median(width[:, 0])
    good = (width[:, 0] <= params.axis_wide_ratio * typical) & (width[:, 0] <= params.axis_round_ratio * width[:, 1])
    good[0] = good[-1] = True
    s = np.r_[0, np.cumsum(np.linalg.norm(np.diff(pos, axis=0), axis=1))]
    for a in range(3):
        pos[~good, a] = np.interp(s[~good], s[good], pos[good, a])
    kernel = np.ones(5) / 5
    padded = np.pad(pos, ((2, 2), (0, 0)), mode="edge")
    smooth = np.stack([np.convolve(padded[:, a], kernel, mode="valid") for a in range(3)], axis=1)
    smooth[0], smooth[-1] = pos[0], pos[-1]
    return smooth


def stem_start(axis_line: np.ndarray, params: TillerParams) -> int:
    """Index on the axis where the stem comes out of the clamp.

    The skeleton is rooted at the end of the thin structure nearest the clamp, and the clamp's
    edges and the frame's bar, reconstructed as thin lines, often carry the axis some centimetres
    round the clamp first. The stem hangs nearly straight out of it: from `base_search_mm` along
    the axis, it is followed back towards the root while each next point stays within
    `base_line_tol_mm` of the line through the stem from half to three times `collar_fit_mm`
    below it (not nearer, so the last points taken do not steer it round the corner; that long,
    so a hole's wobble in the axis does not tilt it): a gently bent stem is followed, and the turn
    onto the clamp is not. The axis may leave that line for up to `base_wobble_mm` and come back
    to it (over a hole a stereo stem's axis can wobble by more than the tolerance, some 9 mm for
    14 mm, and stopping there would cut off the stem below); off it for longer, it has turned onto
    the clamp, and the stem starts at the last point on it.
    """
    s = arc_length(axis_line)
    start = int(np.searchsorted(s, params.base_search_mm))
    if start >= len(axis_line) - 2:
        return 0
    on_line = i = start
    while i > 0:
        off = _off_stem_line(axis_line, s, i, params)
        if off is None:
            break
        i -= 1
        if off <= params.base_line_tol_mm:
            on_line = i
        elif s[on_line] - s[i] > params.base_wobble_mm:
            break
    return on_line


def _off_stem_line(axis_line: np.ndarray, s: np.ndarray, i: int, params: TillerParams) -> float | None:
    """How far the axis point before index i lies from the line through the stem from half to three
    times `collar_fit_mm` past i (stem_start); None when too few points lie there."""
    ahead = s[i:] - s[i]
    below = axis_line[i:][(ahead >= params.collar_fit_mm / 2) & (ahead <= 3.0 * params.collar_fit_mm)]
    if len(below) < 3:
        return None
    centre, direction = principal_axis(below)
    return float(np.linalg.norm(np.cross(axis_line[i - 1] - centre, direction)))


def stem_base(points: np.ndarray, axis_line: np.ndarray, params: TillerParams) -> np.ndarray:
    """The stem base: the axis extended to the cloud's end along the stem's first stretch, plus
    what the clamp hides (`clamp_grip_mm`)."""
    base_dir = point_along(axis_line, axis_line[0], params.collar_fit_mm) - axis_line[0]
    base_dir /= max(np.linalg.norm(base_dir), 1e-9)
    rel = points - axis_line[0]
    near_base = rel[(np.linalg.norm(rel, axis=1) <= params.collar_fit_mm / 2)
                    & (np.linalg.norm(np.cross(rel, base_dir), axis=1) <= params.base_line_tol_mm)]
    overshoot = min(0.0, float(np.percentile(near_base @ base_dir, 1))) if len(near_base) else 0.0
    return axis_line[0] + (overshoot - params.clamp_grip_mm) * base_dir
