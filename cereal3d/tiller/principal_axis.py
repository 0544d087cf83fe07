"""The direction along which a set of points spreads most: a stem stretch's line, a branch's."""

from __future__ import annotations

import numpy as np


def principal_axis(
    points: np.ndarray, towards: np.ndarray | None = None, weights: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """(centre, unit direction) of the points' first principal axis.

    An axis has no sign of its own, so where `towards` is given the direction is turned to have
    a positive component along it (outwards along a branch, inwards from a stem end). `weights`
    (per point) weigh the centre and the spread, for points that stand for different numbers of
    cloud points.
    """
    if weights is None:
        centre = points.mean(axis=0)
        spread = points - centre
    else:
        centre = np.average(points, axis=0, weights=weights)
        spread = (points - centre) * np.sqrt(weights)[:, None]
    direction = np.linalg.svd(spread, full_matrices=False)[2][0]
    if towards is not None and direction @ towards < 0:
        direction = -direction
    return centre, direction
