"""An Azure-Kinect-like depth error model applied to a true z-depth image (aligned to colour).

What a time-of-flight camera does to depth, and so what scale recovery must survive:
  - noise that grows with distance: sigma(z) = noise_mm_at_1m * (z / 1 m) ** noise_exponent;
  - an optional bias: z' = z * (1 + bias_fraction) + bias_mm;
  - invalid (0) pixels out of range, next to depth edges (mixed returns are filtered out) and so
    on every structure thinner than about two edge bands (a 4 mm stem at 1 m is ~2.5 px wide);
  - flying pixels: some of the edge pixels survive with a depth between the two sides;
  - sparse random dropouts.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np


@dataclass(frozen=True)
class DepthModel:
    """Depth-sensor error settings (config demo.capture.depth_model)."""

    min_range_mm: float
    max_range_mm: float
    noise_mm_at_1m: float
    noise_exponent: float
    bias_mm: float
    bias_fraction: float
    edge_jump_fraction: (
        float  # a neighbour this much nearer or farther (relative) marks a depth edge
    )
    edge_band_px: int  # pixels within this distance of a depth edge are invalid ...
    flying_pixel_fraction: float  # ... except this fraction of them, which get a mixed depth
    dropout_fraction: float

    def sigma_mm(self, z_mm: np.ndarray) -> np.ndarray:
        return self.noise_mm_at_1m * (np.asarray(z_mm, float) / 1000.0) ** self.noise_exponent


@dataclass(frozen=True, eq=False)
class DepthMasks:
    edge_band: np.ndarray  # pixels next to a depth edge (invalid unless flying)
    flying: np.ndarray  # edge-band pixels kept with a mixed depth


def depth_edge_band(true_mm: np.ndarray, model: DepthModel) -> np.ndarray:
    """Pixels within edge_band_px of a depth discontinuity (or of a pixel with no return)."""
    z = true_mm.astype(np.float32)
    near = cv2.erode(np.where(z > 0, z, np.float32(1e9)), np.ones((3, 3), np.uint8))
    far = cv2.dilate(z, np.ones((3, 3), np.uint8))
    next_to_hole = cv2.dilate((z <= 0).astype(np.uint8), np.ones((3, 3), np.uint8)) > 0
    edge = ((far - near) > model.edge_jump_fraction * np.maximum(near, 1.0)) | next_to_hole
    size = 2 * model.edge_band_px + 1
    band = cv2.dilate(edge.astype(np.uint8), np.ones((size, size), np.uint8)) > 0
    return band & (z > 0)


def edge_masks(true_mm: np.ndarray, model: DepthModel, rng: np.random.Generator) -> DepthMasks:
    band = depth_edge_band(true_mm, model)
    flying = band & (rng.random(band.shape) < model.flying_pixel_fraction)
    return DepthMasks(band, flying)


def simulate_depth(true_mm: np.ndarray, model: DepthModel, rng: np.random.Generator) -> np.ndarray:
    """The uint16 depth image (mm, 0 = invalid) a sensor would report for the true z-depth."""
    z = true_mm.astype(float)
    masks = edge_masks(true_mm, model, rng)
    size = 2 * model.edge_band_px + 1
    kernel = np.ones((size, size), np.uint8)
    z32 = true_mm.astype(np.float32)
    near = cv2.erode(np.where(z32 > 0, z32, np.float32(1e9)), kernel).astype(float)
    far = cv2.dilate(z32, kernel).astype(float)
    mix = rng.random(z.shape)
    mixed = np.where(near < 1e8, near + mix * (far - near), z)
    measured = np.where(masks.flying, mixed, z)
    measured = measured * (1.0 + model.bias_fraction) + model.bias_mm
    measured = measured + model.sigma_mm(np.maximum(measured, 0.0)) * rng.standard_normal(z.shape)
    valid = (z > 0) & (~masks.edge_band | masks.flying)
    valid &= (measured >= model.min_range_mm) & (measured <= model.max_range_mm)
    valid &= rng.random(z.shape) >= model.dropout_fraction
    return np.where(valid, np.round(measured), 0).astype(np.uint16)
