"""The support a grain stands in: the plate, or the top of its holder (a plasticine mound, the
reference sphere's ring). Below the support's top the grain is hidden, and the support's own points
must not be taken for the grain's.

Counted in height bins of 0.05 mm, an upright grain alone gives a steady count per bin (its
density: the median count over 40-80 % of its height). Over its lower half, a holder shows either
as bins crowded well beyond that (a mound: its flat top is the median height of the points near
the most crowded of the bins holding 3 x the grain's density) or as a gap of empty bins (a ring
under a round object, whose underside the scanner cannot see: the ring's top is where the gap
begins). The higher of the two is the support.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

_BIN_MM = 0.05
_CROWDED = 3.0
_GAP_BINS = 4


def support_height(points: np.ndarray, above_plane_mm: float) -> float:
    """Height (stage frame) of the top of what an object stands in; 0.0 when it stands on the plate."""
    z = points[:, 2]
    height = float(np.percentile(z, 99.9))
    edges = np.arange(0.0, height + _BIN_MM, _BIN_MM)
    counts, edges = np.histogram(z, bins=edges)
    mid = 0.5 * (edges[:-1] + edges[1:])
    upper = (mid > 0.4 * height) & (mid < 0.8 * height)
    density = float(np.median(counts[upper])) if upper.any() else 0.0
    lower = np.flatnonzero((mid < 0.5 * height) & (mid > above_plane_mm))
    candidates = [0.0]
    crowded = lower[counts[lower] > _CROWDED * max(density, 1.0)]
    if len(crowded):
        candidates.append(_flat_top(points, mid[crowded[np.argmax(counts[crowded])]]))
    empty = counts[lower] == 0
    for k in range(len(lower) - _GAP_BINS + 1):
        if empty[k:k + _GAP_BINS].all() and (k == 0 or not empty[k - 1]):
            candidates.append(float(edges[lower[k]]))
    return max(candidates)


def _flat_top(points: np.ndarray, peak_mm: float) -> float:
    """Height of a holder's flat top: the median height of the points within two bins of the most
    crowded bin that lie nearer (seen from above) to the grain standing in it than the others do.

    The flat top is horizontal, so its points crowd one height, and the scanner's noise spreads
    them evenly about it; but the mound's sloping sides begin just outside it, and the first tenth
    of a millimetre of their fall holds as many points as the flat top does, all below it: their
    share of the window would draw the median down by about half the noise. They lie farther from
    the grain than the flat top, so the nearer half of the window is the flat top (and the grain's
    own wall, which spreads evenly over the window's heights).
    """
    z = points[:, 2]
    near = np.flatnonzero(np.abs(z - peak_mm) <= 2 * _BIN_MM)
    grain = points[z > peak_mm + 4 * _BIN_MM, :2]
    if len(grain) == 0:
        return float(np.median(z[near]))
    distance, _ = cKDTree(grain).query(points[near, :2])
    return float(np.median(z[near[distance <= np.median(distance)]]))
