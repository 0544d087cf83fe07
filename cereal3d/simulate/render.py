"""A CPU renderer on Open3D's RaycastingScene: Lambert shading, edge anti-aliasing, z-depth, noise.

Open3D's OffscreenRenderer needs Vulkan/EGL, which headless machines lack; ray casting runs anywhere.
One ray per pixel centre finds the surfaces and depth; pixels at a silhouette or depth edge (and so
every pixel of a thin stem) are then re-rendered with s x s sub-pixel rays and averaged, which is
where aliasing shows. Textures are mip-mapped by the pixel footprint (see scene.PlaneTexture), so
far-away markers do not shimmer either. `sensor_image` then varies exposure and white balance a
little from shot to shot and adds optics blur and read + shot noise.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
import open3d as o3d

from cereal3d.simulate.camera import PinholeCamera
from cereal3d.simulate.scene import Scene, SurfaceHits

NO_HIT = np.iinfo(np.uint32).max


@dataclass(frozen=True)
class RenderOptions:
    """How images are formed. Defaults are given by the capture config (demo.capture, config/demo.yaml)."""

    supersampling: int = 3  # s: an edge pixel averages s x s sub-pixel rays
    depth_edge_fraction: float = (
        0.02  # a relative depth jump above this between neighbours is an edge
    )
    blur_px: float = 0.5  # Gaussian optics blur (sigma, px) before noise
    read_noise_dn: float = 1.5  # sensor read noise (sigma, 8-bit levels)
    shot_noise_dn: float = 0.35  # shot noise: sigma = shot_noise_dn * sqrt(level)
    exposure_jitter: float = 0.0  # per-image auto-exposure gain error (sigma, relative)
    white_balance_jitter: float = (
        0.0  # per-image, per-channel white-balance error (sigma, relative)
    )


@dataclass(frozen=True, eq=False)
class Rendering:
    rgb: np.ndarray  # H x W x 3 float32 in [0, 1], noise-free
    depth_mm: np.ndarray  # H x W float32 z-depth at pixel centres (mm); 0 where nothing is hit
    surface_index: np.ndarray  # H x W int32 index of the surface at each pixel centre; -1 for none


def render(scene: Scene, camera: PinholeCamera, options: RenderOptions) -> Rendering:
    """Render colour, z-depth and surface ids of `scene` seen by `camera`."""
    h, w = camera.height, camera.width
    u, v = np.meshgrid(np.arange(w, dtype=np.float32) + 0.5, np.arange(h, dtype=np.float32) + 0.5)
    centres = np.stack([u.ravel(), v.ravel()], axis=1)
    rgb, depth, gid = _shade(scene, camera, centres)
    gid_img = gid.reshape(h, w)
    depth_img = depth.reshape(h, w)
    edges = _edge_pixels(gid_img, depth_img, options.depth_edge_fraction)
    s = options.supersampling
    if s > 1 and edges.any():
        rows, cols = np.nonzero(edges)
        offsets = (np.arange(s) + 0.5) / s
        ox, oy = np.meshgrid(offsets, offsets)
        sub = np.stack([cols[:, None] + ox.ravel(), rows[:, None] + oy.ravel()], axis=-1).reshape(
            -1, 2
        )
        sub_rgb, _, _ = _shade(scene, camera, sub)
        rgb.reshape(h, w, 3)[rows, cols] = sub_rgb.reshape(len(rows), s * s, 3).mean(axis=1)
    surface = np.where(gid_img == NO_HIT, -1, gid_img).astype(np.int32)
    return Rendering(rgb.reshape(h, w, 3).astype(np.float32), depth_img.astype(np.float32), surface)


def _shade(
    scene: Scene, camera: PinholeCamera, pixels: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Colour (N x 3), z-depth (N, 0 for none) and geometry id (N) of the rays through `pixels`."""
    directions = camera.ray_directions(pixels)
    rays = np.empty((len(pixels), 6), np.float32)
    rays[:, :3] = camera.centre
    rays[:, 3:] = directions
    hit = scene.raycasting.cast_rays(o3d.core.Tensor.from_numpy(rays))
    t = hit["t_hit"].numpy()
    gid = hit["geometry_ids"].numpy()
    valid = np.nonzero(gid != NO_HIT)[0]
    lighting = scene.lighting
    rgb = np.empty((len(pixels), 3), np.float32)
    rgb[:] = lighting.background_rgb
    if len(valid):
        normals = hit["primitive_normals"].numpy()[valid]
        normals /= np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-12)
        dirs = directions[valid]
        tv = t[valid]
        facing = np.einsum("ij,ij->i", normals, dirs)
        # Two-sided surfaces (leaves): shade the side that faces the camera.
        normals *= -np.sign(facing)[:, None]
        light = np.asarray(lighting.key_direction, np.float32)
        light /= np.linalg.norm(light)
        irradiance = lighting.ambient + lighting.key * np.clip(normals @ light, 0.0, None)
        points = camera.centre.astype(np.float32) + dirs * tv[:, None]
        ray_len = np.linalg.norm(dirs, axis=1)
        cos_incidence = np.clip(np.abs(facing) / ray_len, 0.2, 1.0)
        footprint = tv * ray_len / np.float32(camera.fx) / cos_incidence
        prim = hit["primitive_ids"].numpy()[valid]
        bary = hit["primitive_uvs"].numpy()[valid]
        ids = gid[valid]
        albedo = np.empty((len(valid), 3), np.float32)
        for index in np.unique(ids):
            sel = np.nonzero(ids == index)[0]
            albedo[sel] = scene.surfaces[int(index)].colour(
                SurfaceHits(points[sel], prim[sel], bary[sel], footprint[sel])
            )
        rgb[valid] = albedo * irradiance[:, None]
    depth = np.where(gid != NO_HIT, t, np.float32(0.0))
    return rgb, depth, gid


def _edge_pixels(gid: np.ndarray, depth: np.ndarray, depth_edge_fraction: float) -> np.ndarray:
    """Pixels whose 8-neighbourhood holds another surface or a depth jump."""
    edges = np.zeros(gid.shape, bool)
    for dy, dx in ((0, 1), (1, 0), (1, 1), (1, -1)):
        a = (slice(0, gid.shape[0] - dy), slice(max(0, -dx), gid.shape[1] - max(0, dx)))
        b = (slice(dy, None), slice(max(0, dx), gid.shape[1] + min(0, dx) or None))
        jump = (gid[a] != gid[b]) | (
            np.abs(depth[a] - depth[b]) > depth_edge_fraction * np.maximum(depth[a], depth[b])
        )
        edges[a] |= jump
        edges[b] |= jump
    return edges


def sensor_image(rgb: np.ndarray, options: RenderOptions, rng: np.random.Generator) -> np.ndarray:
    """The 8-bit image a camera would record: auto exposure and white balance (never quite the same
    from shot to shot), optics blur, then shot and read noise."""
    gain = (1.0 + options.exposure_jitter * rng.standard_normal()) * (
        1.0 + options.white_balance_jitter * rng.standard_normal(3)
    )
    img = np.clip(rgb * gain.astype(np.float32), 0.0, 1.0).astype(np.float32) * 255.0
    if options.blur_px > 0:
        img = cv2.GaussianBlur(img, (0, 0), options.blur_px)
    sigma = np.sqrt(options.read_noise_dn**2 + options.shot_noise_dn**2 * img)
    img = img + sigma * rng.standard_normal(img.shape, dtype=np.float32)
    return np.clip(np.round(img), 0, 255).astype(np.uint8)
