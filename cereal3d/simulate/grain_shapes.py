"""Synthetic cereal grains as fine closed triangle meshes with known size and shape.

A grain is built in its own frame (x length, y width, z thickness) as a stack of cross sections
along x: the section at polar angle phi from the +x tip lies at x = (L/2) cos(phi) and is a
superellipse scaled by the profile sin(phi)^tip_exponent (blunt tips below 1), an egg-like taper
along x and, for maize, a wedge that thins the kernel towards its tip (-x). Features cut into the
sections make shapes concave, as real grains are: a wheat crease along the ventral side (-z), an
unfilled grain's dent in a broad face (+z). Each section is a curve r(theta) > 0 around the axis,
so the surface never intersects itself. Finally each axis is scaled so that the mesh's extents are
exactly the drawn length, width and thickness.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

#: Rings of sections from tip to tip, and points around each section, of a grain's true mesh: on a
#: rice grain its facets are under 0.1 mm, finer than the scanner's point spacing. The mesh itself
#: is the true shape (scans are cast on it, truth is measured on it).
TRUTH_MESH_SECTIONS = (120, 96)

#: The same for the reference sphere, one object per scan: its mesh's volume is within 0.02 % of
#: the smooth sphere's.
SPHERE_MESH_SECTIONS = (300, 240)


@dataclass(frozen=True)
class GrainShape:
    """One grain's true shape; lengths in mm, feature sizes as fractions (see the module doc)."""

    length_mm: float
    width_mm: float
    thickness_mm: float
    tip_exponent: float = 0.6
    taper: float = 0.0  # radius x (1 + taper cos(phi)): the +x end fuller
    squareness: float = 2.0  # superellipse exponent of the sections (2: ellipse; larger: flatter)
    wedge: float = 0.0  # thickness x (1 + wedge cos(phi)): maize kernels thin towards the tip
    crease_depth: float = 0.0  # wheat crease depth as a fraction of the section's half thickness
    crease_width_rad: float = 0.3
    dent_depth: float = 0.0  # unfilled dent depth as a fraction of the half thickness
    dent_x: float = 0.0  # dent centre along x, as a fraction of the half length
    dent_length: float = 0.4  # dent extent along x (Gaussian sigma), fraction of the half length
    dent_width_rad: float = 0.5  # dent extent around the section (Gaussian sigma)


@dataclass(frozen=True)
class VarietySpec:
    """A variety's size distribution (mean and sd in mm), shape and share of unfilled grains;
    `shape` holds the extra GrainShape fields (crease, wedge, ...) shared by its grains."""

    species: str
    subspecies: str
    unfilled_fraction: float
    size_correlation: float  # between any two of length, width and thickness
    length_mm: tuple[float, float]
    width_mm: tuple[float, float]
    thickness_mm: tuple[float, float]
    tip_exponent: float
    squareness: float
    shape: Mapping[str, float]

    @classmethod
    def from_config(cls, cfg: Mapping[str, Any], size_correlation: float) -> VarietySpec:
        """From one entry of demo.grains.varieties and demo.grains.size_correlation."""
        return cls(
            species=str(cfg["species"]),
            subspecies=str(cfg["subspecies"] or ""),
            unfilled_fraction=float(cfg["unfilled_fraction"]),
            size_correlation=float(size_correlation),
            length_mm=tuple(cfg["length_mm"]),
            width_mm=tuple(cfg["width_mm"]),
            thickness_mm=tuple(cfg["thickness_mm"]),
            tip_exponent=float(cfg["tip_exponent"]),
            squareness=float(cfg["squareness"]),
            shape=dict(cfg.get("shape") or {}),
        )


@dataclass(frozen=True)
class UnfilledSpec:
    """How an unfilled grain differs from a filled one of its variety (ranges drawn per grain)."""

    thickness_factor: tuple[float, float]
    width_factor: tuple[float, float]
    dent_depth: tuple[float, float]
    dent_length: tuple[float, float]

    @classmethod
    def from_config(cls, cfg: Mapping[str, Any]) -> UnfilledSpec:
        return cls(
            **{
                key: tuple(cfg[key])
                for key in ("thickness_factor", "width_factor", "dent_depth", "dent_length")
            }
        )


def draw_grain(
    variety: VarietySpec, filled: bool, unfilled: UnfilledSpec, rng: np.random.Generator
) -> GrainShape:
    """One grain of `variety`: sizes from its normal distributions, correlated (a bigger grain is
    bigger every way), an unfilled grain thinner and dented (a narrow dent, or a long shallow one
    that flattens a side)."""
    rho = variety.size_correlation
    common = rng.standard_normal()
    length, width, thickness = (
        mean + sd * (math.sqrt(rho) * common + math.sqrt(1 - rho) * rng.standard_normal())
        for mean, sd in (variety.length_mm, variety.width_mm, variety.thickness_mm)
    )
    shape = GrainShape(
        length,
        width,
        thickness,
        variety.tip_exponent,
        squareness=variety.squareness,
        **variety.shape,
    )
    if filled:
        return shape
    return replace(
        shape,
        width_mm=width * rng.uniform(*unfilled.width_factor),
        thickness_mm=thickness * rng.uniform(*unfilled.thickness_factor),
        dent_depth=float(rng.uniform(*unfilled.dent_depth)),
        dent_x=float(rng.uniform(-0.4, 0.4)),
        dent_length=float(rng.uniform(*unfilled.dent_length)),
    )


def sphere(radius_mm: float) -> GrainShape:
    """A sphere as a GrainShape (profile sin(phi), elliptic sections, no features)."""
    return GrainShape(2 * radius_mm, 2 * radius_mm, 2 * radius_mm, tip_exponent=1.0)


def grain_mesh(
    shape: GrainShape, sections: tuple[int, int] = TRUTH_MESH_SECTIONS
) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (n, 3) in mm, centred on the bounding box, and outward triangles (m, 3)."""
    n_rings, n_around = sections
    phi = np.linspace(0, math.pi, n_rings + 1)[1:-1]
    theta = np.linspace(-math.pi, math.pi, n_around, endpoint=False)
    cos_phi = np.cos(phi)[:, None]
    profile = np.sin(phi)[:, None] ** shape.tip_exponent * (1 + shape.taper * cos_phi)
    c, s = np.cos(theta)[None, :], np.sin(theta)[None, :]
    n = shape.squareness
    radius = (np.abs(c) ** n + np.abs(s) ** n) ** (-1 / n) * np.ones_like(cos_phi)
    if shape.crease_depth:
        radius = radius * (
            1 - shape.crease_depth * _bump(theta + math.pi / 2, shape.crease_width_rad)
        )
    if shape.dent_depth:
        along = np.exp(-0.5 * ((cos_phi - shape.dent_x) / shape.dent_length) ** 2)
        radius = radius * (
            1 - shape.dent_depth * along * _bump(theta - math.pi / 2, shape.dent_width_rad)
        )
    x = np.broadcast_to(cos_phi, radius.shape)
    y = profile * radius * c
    z = profile * radius * s * (1 + shape.wedge * cos_phi)
    rings = np.stack([x, y, z], axis=-1).reshape(-1, 3)
    tips = np.array([[1.0, 0, 0], [-1.0, 0, 0]])
    vertices = np.vstack([tips[:1], rings, tips[1:]])
    vertices = _scale_to_extents(vertices, (shape.length_mm, shape.width_mm, shape.thickness_mm))
    return vertices, _sphere_topology(len(phi), n_around)


def _bump(angle: np.ndarray, width: float) -> np.ndarray:
    """A Gaussian bump of the wrapped angle, 1 at 0."""
    wrapped = (angle + math.pi) % (2 * math.pi) - math.pi
    return np.exp(-0.5 * (wrapped / width) ** 2)[None, :]


def _scale_to_extents(vertices: np.ndarray, extents: tuple[float, float, float]) -> np.ndarray:
    lo, hi = vertices.min(axis=0), vertices.max(axis=0)
    return (vertices - (lo + hi) / 2) * (np.asarray(extents) / (hi - lo))


@functools.lru_cache(maxsize=8)
def _sphere_topology(n_rings: int, n_around: int) -> np.ndarray:
    """Triangles of a tip, n_rings rings of n_around vertices and the other tip, facing outward
    (rings run from +x to -x and theta turns from +y to +z, the right-handed sense about +x)."""
    ring = np.arange(n_around)
    step = (ring + 1) % n_around
    last = 1 + n_rings * n_around
    a = 1 + np.arange(n_rings - 1)[:, None] * n_around  # first vertex of each ring but the last
    b = a + n_around
    band = np.concatenate(
        [
            np.stack([a + ring, b + ring, a + step], axis=-1),
            np.stack([a + step, b + ring, b + step], axis=-1),
        ],
        axis=1,
    ).reshape(-1, 3)
    top = np.stack([np.zeros(n_around, int), 1 + ring, 1 + step], axis=-1)
    base = 1 + (n_rings - 1) * n_around
    bottom = np.stack([np.full(n_around, last), base + step, base + ring], axis=-1)
    faces = np.vstack([top, band, bottom])
    faces.flags.writeable = False
    return faces
