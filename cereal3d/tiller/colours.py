"""Colour in the tiller's isolation: a dim model brightened, the wall's white balance, and the
plant-coloured points and grey (support) skeleton nodes told apart by chroma."""

from __future__ import annotations

import numpy as np

from cereal3d.tiller.params import TillerParams
from cereal3d.tiller.skeleton import Skeleton, node_mean


def brightened(colors: np.ndarray, params: TillerParams) -> np.ndarray:
    """The colours of a dim model brightened so that its brightest (the 99th percentile of each
    point's brightest channel) reach `colour_white_level`; a brighter model, or one without
    colour, as it is. The grey and plant tests compare absolute chroma (max - min of RGB), which
    a dim exposure shrinks along with everything else: at half exposure the plant looks grey."""
    if len(colors) == 0:
        return colors
    level = float(np.percentile(colors.max(axis=1), 99))
    if level <= 0.0 or level >= params.colour_white_level:
        return colors
    return np.clip(colors * (params.colour_white_level / level), 0.0, 1.0)


def colour_usable(colors: np.ndarray, params: TillerParams) -> bool:
    """Whether the model's colours can tell a green-yellow plant from a grey or black support
    (not when it has no colour, or nearly everything is neutral)."""
    chroma = colors.max(axis=1) - colors.min(axis=1)
    return bool(np.mean(chroma < params.support_max_chroma) < 0.9)


def wall_gains(colors: np.ndarray, on_wall: np.ndarray) -> np.ndarray | None:
    """Per RGB channel, the gains that make the wall's points (`on_wall`) average grey, or None
    without wall points.

    A wall of many colourful markers averages about grey (the demo's within 5 %), so gains far from
    1 say the photos have a colour cast, which makes a grey support look coloured to the grey and
    plant tests: a cool cast of 3 % (red x 0.97, blue x 1.03) was enough for the bluish grey frame
    bar of a simulated rig to be taken for stem. A wall of one colour, or of a few large patches,
    gives gains far from 1 without any cast."""
    if not on_wall.any():
        return None
    mean = colors[on_wall].mean(axis=0)
    return mean.mean() / mean if mean.min() > 0.0 else None


def plant_coloured(colors: np.ndarray, params: TillerParams) -> np.ndarray:
    """Points of a clear colour (chroma at least twice `support_max_chroma`): plant, not grey metal."""
    return (colors.max(axis=1) - colors.min(axis=1)) >= 2 * params.support_max_chroma


def neutral_nodes(skeleton: Skeleton, colors: np.ndarray | None, params: TillerParams) -> np.ndarray | None:
    """Nodes with almost no clearly coloured point (a metal pole, a clamp), or None without colour.

    Clearly coloured is a chroma of at least twice `support_max_chroma`, and a node is support
    when fewer than `support_max_colour_share` of its points are: window matching fattens a stem's
    silhouette with points that carry the background's colour, so a green stem in front of a grey
    wall can have half its points grey, yet many are plainly green; a metal support, even with
    sensor noise in its colours, has hardly any."""
    if colors is None:
        return None
    return node_mean(skeleton, plant_coloured(colors, params).astype(float)) < params.support_max_colour_share
