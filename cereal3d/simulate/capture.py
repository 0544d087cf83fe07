"""A whole synthetic tiller capture: the rig, the phone path, the RGB-D frames, video and truth.

`write_capture` renders a capture in the capture layout that README.md ("Tiller captures") describes:
images/IMG_0001.jpg ... (phone, 4:3, EXIF focal length), depth/frame_000.color.jpg + .depth.png +
calibration.json (Azure-Kinect-like), optional video.mp4, and truth/ (truth.json, cameras.json,
tiller_mesh.ply, landmarks.json, landmarks.pp). The tiller is drawn from a landrace's true trait
values (a plain dict), so the demo closes the loop genotype -> tiller -> photos -> traits.
"""

from __future__ import annotations

import dataclasses
import os
import shutil
import tempfile
import zlib
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import open3d as o3d
from PIL import Image
from PIL.TiffImagePlugin import IFDRational

from cereal3d.io import write_json
from cereal3d.tiller.landmarks import TRAITS, traits_from_landmarks, write_picked_points
from cereal3d.simulate.camera import PinholeCamera, focal_px_from_35mm, look_at
from cereal3d.simulate.depth import DepthModel, simulate_depth
from cereal3d.simulate.render import RenderOptions, render, sensor_image
from cereal3d.simulate.scene import (
    Lighting,
    PlaneTexture,
    Scene,
    Surface,
    marker_wall,
    quad,
    t_frame,
    texture_pyramid,
)
from cereal3d.simulate.tiller import (
    Tiller,
    TillerShape,
    build_tiller,
    draw_tiller_params,
    hanging_pose,
    tiller_mesh,
    transformed,
)

#: The seven traits the tiller geometry is drawn from (tiller length follows from them).
INPUT_TRAITS = TRAITS[:7]


@dataclass(frozen=True)
class PhoneConfig:
    image_size: tuple[int, int]  # width, height (4:3, either orientation)
    focal_length_35mm: float
    focal_length_mm: float
    make: str
    model: str
    jpeg_quality: int


@dataclass(frozen=True)
class PathConfig:
    sweep_deg: float
    full_fraction: float
    stem_fraction: float
    full_distance_margin: float
    stem_distance_mm: float
    panicle_distance_mm: float
    jitter_deg: float


@dataclass(frozen=True)
class RigConfig:
    wall_width_mm: float
    marker_mm: float
    marker_pitch_mm: float
    texels_per_marker: int
    tiller_wall_distance_mm: tuple[float, float]
    panicle_floor_clearance_mm: float
    leaf_plane_jitter_deg: float
    min_wall_clearance_mm: float


@dataclass(frozen=True)
class DepthCameraConfig:
    n_frames: int
    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float
    distance_margin: float
    spread_deg: float
    jpeg_quality: int


@dataclass(frozen=True)
class VideoConfig:
    enabled: bool
    n_frames: int
    fps: float
    image_size: tuple[int, int]


@dataclass(frozen=True)
class CaptureConfig:
    """The demo.capture section of the config (see config/README.md)."""

    n_images: int
    phone: PhoneConfig
    path: PathConfig
    rig: RigConfig
    render: RenderOptions
    depth_camera: DepthCameraConfig
    depth_model: DepthModel
    video: VideoConfig
    tiller: TillerShape

    @classmethod
    def from_config(cls, cfg: Mapping[str, Any]) -> CaptureConfig:
        for key in ("phone", "video"):
            width, height = cfg[key]["image_size"]
            if 3 * max(width, height) != 4 * min(width, height):
                raise ValueError(
                    f"config demo.capture.{key}.image_size {width}x{height} is not 4:3 "
                    "(phones shoot 4:3); use e.g. [1200, 900] or [900, 1200]"
                )
        return cls(
            n_images=int(cfg["n_images"]),
            phone=_from_section(PhoneConfig, cfg["phone"]),
            path=_from_section(PathConfig, cfg["path"]),
            rig=_from_section(RigConfig, cfg["rig"]),
            render=_from_section(RenderOptions, cfg["render"]),
            depth_camera=_from_section(DepthCameraConfig, cfg["depth_camera"]),
            depth_model=_from_section(DepthModel, cfg["depth_model"]),
            video=_from_section(VideoConfig, cfg["video"]),
            tiller=_from_section(TillerShape, cfg["tiller"]),
        )


def _from_section(kind: type, section: Mapping[str, Any]) -> Any:
    """A settings dataclass from its config section (YAML lists become tuples)."""
    return kind(**{k: (tuple(v) if isinstance(v, list) else v) for k, v in section.items()})


@dataclass(frozen=True, eq=False)
class CaptureScene:
    scene: Scene
    tiller: Tiller  # in the world frame (mm), hanging
    wall_distance_mm: float
    clamp_mm: np.ndarray


def capture_rng(seed: int, sample: str) -> np.random.Generator:
    """One generator per sample, from the demo seed and the sample name (not its position)."""
    return np.random.default_rng([seed, zlib.crc32(sample.encode())])


def build_capture_scene(
    traits: Mapping[str, float], cfg: CaptureConfig, rng: np.random.Generator
) -> CaptureScene:
    """The rig: marker wall, floor, T-frame with clamp, and the tiller hanging panicle-down."""
    missing = [t for t in INPUT_TRAITS if t not in traits]
    if missing:
        raise ValueError(f"the trait values lack {', '.join(missing)}")
    rig = cfg.rig
    upright = build_tiller(draw_tiller_params(traits, cfg.tiller, rng))
    length = np.linalg.norm(upright.landmarks["panicle_tip"] - upright.landmarks["stem_base"])
    wall_distance = float(rng.uniform(*rig.tiller_wall_distance_mm))
    stem_base = np.array([0.0, wall_distance, rig.panicle_floor_clearance_mm + length])
    azimuth = float(rng.uniform(-rig.leaf_plane_jitter_deg, rig.leaf_plane_jitter_deg))
    tiller = transformed(upright, *hanging_pose(stem_base, azimuth))
    # A tiller hangs free of the wall (the plane y = 0): where a leaf or a curved panicle would
    # reach into it, the tiller is hung farther out instead.
    reach = min(float(surface.vertices[:, 1].min()) for surface in tiller.surfaces)
    if reach < rig.min_wall_clearance_mm:
        stem_base[1] += rig.min_wall_clearance_mm - reach
        wall_distance = float(stem_base[1])
        tiller = transformed(upright, *hanging_pose(stem_base, azimuth))
    jaw = stem_base - np.array([0.0, 0.0, 12.0])
    wall_height = stem_base[2] + 3 * rig.marker_mm
    wall = marker_wall(
        rig.wall_width_mm,
        wall_height,
        rng,
        rig.marker_mm,
        rig.marker_pitch_mm,
        rig.texels_per_marker,
    )
    surfaces = [
        wall,
        _floor(rig.wall_width_mm, rng),
        *t_frame(jaw, pole_offset_x_mm=-450.0),
        *tiller.surfaces,
    ]
    return CaptureScene(Scene(tuple(surfaces), Lighting()), tiller, wall_distance, jaw)


def _floor(width_mm: float, rng: np.random.Generator, depth_mm: float = 3000.0) -> Surface:
    """A grey concrete floor in front of the wall: weak texture, as real floors."""
    texels = 512
    noise = cv2.GaussianBlur(rng.standard_normal((texels, texels)).astype(np.float32), (0, 0), 2.0)
    grey = np.clip(0.42 + 0.05 * noise / noise.std(), 0, 1)
    image = np.repeat(grey[:, :, None], 3, axis=2) * np.array([1.0, 0.98, 0.94], np.float32)
    mm_per_texel = max(width_mm, depth_mm) / texels
    origin = np.array([-width_mm / 2, 0.0, 0.0])
    texture = PlaneTexture(
        texture_pyramid(image, 8),
        origin,
        np.array([1.0, 0, 0]),
        np.array([0, 1.0, 0]),
        mm_per_texel,
    )
    vertices, triangles = quad(origin, [0, depth_mm, 0], [width_mm, 0, 0])
    return Surface("floor", vertices, triangles, texture)


def phone_intrinsics(phone: PhoneConfig) -> tuple[int, int, float]:
    width, height = phone.image_size
    return width, height, focal_px_from_35mm(width, height, phone.focal_length_35mm)


def phone_path(
    cs: CaptureScene, cfg: CaptureConfig, n_images: int, rng: np.random.Generator
) -> list[PinholeCamera]:
    """Phone poses in the paper's order: a full-coverage sweep, a slow stem sweep, close panicle views.

    Every view aims at the tiller with the wall behind it, as a person walking a half circle in
    front of the wall would; a little hand-held jitter is added to aim and roll.
    """
    width, height, f = phone_intrinsics(cfg.phone)
    p = cfg.path
    marks = cs.tiller.landmarks
    top, bottom = marks["stem_base"], marks["panicle_tip"]
    axis_x, axis_y = float(top[0]), cs.wall_distance_mm
    half_fov = np.arctan(0.5 * height / f)
    length = top[2] - bottom[2]
    full_r = 0.5 * length / np.tan(half_fov) * p.full_distance_margin
    n_full = max(2, round(p.full_fraction * n_images))
    n_stem = max(2, round(p.stem_fraction * n_images))
    n_pan = max(2, n_images - n_full - n_stem)
    n_full = n_images - n_stem - n_pan
    half = np.radians(p.sweep_deg / 2)
    views: list[tuple[float, float, float, float]] = []  # (angle, radius, camera z, target z)
    mid = 0.5 * (top[2] + bottom[2])
    for i, a in enumerate(np.linspace(-half, half, n_full)):
        z = mid + 0.08 * length * np.sin(3 * i)
        views.append((a, full_r, z, mid))
    stem_top, stem_bottom = top[2] - 60.0, marks["panicle_base"][2]
    for a, z in zip(
        np.linspace(0.6 * half, -0.6 * half, n_stem), np.linspace(stem_top, stem_bottom, n_stem)
    ):
        views.append((a, p.stem_distance_mm, z, z))
    pan_mid = 0.5 * (marks["panicle_base"][2] + bottom[2])
    for i, a in enumerate(np.linspace(-0.8 * half, 0.8 * half, n_pan)):
        z = pan_mid + (60.0 if i % 2 else -40.0)
        views.append((a, p.panicle_distance_mm, z, pan_mid))
    cameras = []
    for a, r, z, target_z in views:
        centre = np.array([axis_x + r * np.sin(a), axis_y + r * np.cos(a), z])
        target = np.array([axis_x, axis_y, target_z])
        jitter = np.radians(p.jitter_deg) * rng.standard_normal(3)
        target = target + np.linalg.norm(target - centre) * np.array([jitter[0], 0.0, jitter[1]])
        roll = jitter[2]
        up = np.array([np.sin(roll) * np.cos(a), -np.sin(roll) * np.sin(a), np.cos(roll)])
        cameras.append(look_at(centre, target, width, height, f, up=up))
    return cameras


def depth_camera_poses(cs: CaptureScene, cfg: CaptureConfig) -> list[PinholeCamera]:
    """Depth-camera frames: in front of the tiller, far enough to see all of it, spread in angle."""
    dc = cfg.depth_camera
    marks = cs.tiller.landmarks
    top, bottom = marks["stem_base"], marks["panicle_tip"]
    length = top[2] - bottom[2]
    r = max(
        cfg.depth_model.min_range_mm * 1.2,
        0.5 * length / np.tan(np.arctan(0.5 * dc.height / dc.fy)) * dc.distance_margin,
    )
    mid = 0.5 * (top[2] + bottom[2])
    angles = (
        np.radians(np.linspace(-dc.spread_deg / 2, dc.spread_deg / 2, dc.n_frames))
        if dc.n_frames > 1
        else [0.0]
    )
    cams = []
    for a in angles:
        centre = np.array([top[0] + r * np.sin(a), cs.wall_distance_mm + r * np.cos(a), mid])
        cam = look_at(
            centre,
            [top[0], cs.wall_distance_mm, mid],
            dc.width,
            dc.height,
            dc.fx,
            dc.fy,
            dc.cx,
            dc.cy,
        )
        cams.append(cam)
    return cams


def write_phone_jpeg(path: Path, rgb: np.ndarray, phone: PhoneConfig) -> None:
    """A JPEG with the EXIF a phone writes: Make, Model, FocalLength, FocalLengthIn35mmFilm."""
    exif = Image.Exif()
    exif[0x010F] = phone.make
    exif[0x0110] = phone.model
    sub = exif.get_ifd(0x8769)
    sub[0x920A] = IFDRational(round(phone.focal_length_mm * 100), 100)
    sub[0xA405] = int(round(phone.focal_length_35mm))
    Image.fromarray(rgb).save(path, quality=phone.jpeg_quality, exif=exif)


def write_capture(
    out_dir: str | os.PathLike,
    traits: Mapping[str, float],
    landrace: str,
    sample: str,
    cfg: CaptureConfig,
    seed: int,
    progress: Callable[[str], None] = lambda _: None,
) -> dict[str, Any]:
    """Render one capture into out_dir (images/, depth/, truth/, video.mp4), atomically.

    Everything goes into a temporary sibling first and is renamed into place at the end, so an
    interrupted run never leaves a capture that looks complete. Returns the truth summary.
    """
    out = Path(out_dir)
    out.parent.mkdir(parents=True, exist_ok=True)
    rng = capture_rng(seed, sample)
    cs = build_capture_scene(traits, cfg, rng)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=out.parent))
    tmp.chmod(0o755)
    try:
        for sub in ("images", "depth", "truth"):
            (tmp / sub).mkdir()
        cameras: dict[str, dict[str, Any]] = {}
        phones = phone_path(cs, cfg, cfg.n_images, rng)
        for i, cam in enumerate(phones, start=1):
            name = f"IMG_{i:04d}.jpg"
            shot = render(cs.scene, cam, cfg.render)
            write_phone_jpeg(
                tmp / "images" / name, sensor_image(shot.rgb, cfg.render, rng), cfg.phone
            )
            cameras[f"phone/{name}"] = cam.to_dict()
            progress(f"phone image {i}/{len(phones)}")
        plant = [
            i
            for i, n in enumerate(cs.scene.surface_names)
            if n in {s.name for s in cs.tiller.surfaces}
        ]
        for k, cam in enumerate(depth_camera_poses(cs, cfg)):
            frame = f"frame_{k:03d}"
            shot = render(cs.scene, cam, cfg.render)
            colour = sensor_image(shot.rgb, cfg.render, rng)
            Image.fromarray(colour).save(
                tmp / "depth" / f"{frame}.color.jpg", quality=cfg.depth_camera.jpeg_quality
            )
            depth = simulate_depth(shot.depth_mm, cfg.depth_model, rng)
            cv2.imwrite(str(tmp / "depth" / f"{frame}.depth.png"), depth)
            cameras[f"depth/{frame}.color.jpg"] = cam.to_dict()
            progress(
                f"depth frame {k + 1}/{cfg.depth_camera.n_frames} ({np.isin(shot.surface_index, plant).mean():.1%} tiller pixels)"
            )
        dc = cfg.depth_camera
        write_json(
            tmp / "depth" / "calibration.json",
            {
                "width": dc.width,
                "height": dc.height,
                "fx": dc.fx,
                "fy": dc.fy,
                "cx": dc.cx,
                "cy": dc.cy,
            },
        )
        if cfg.video.enabled:
            _write_video(tmp / "video.mp4", cs, cfg, rng)
            progress("video written")
        truth = _write_truth(tmp / "truth", cs, cameras, traits, landrace, sample, seed)
        _move_into_place(tmp, out)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp)
    return truth


def _write_video(
    path: Path, cs: CaptureScene, cfg: CaptureConfig, rng: np.random.Generator
) -> None:
    """An MP4 of a continuous path (the same kind of sweep, denser), for video ingestion."""
    width, height = cfg.video.image_size
    phone = dataclasses.replace(cfg.phone, image_size=(width, height))
    video_cfg = dataclasses.replace(
        cfg, phone=phone, path=dataclasses.replace(cfg.path, jitter_deg=0.0)
    )
    writer = cv2.VideoWriter(
        str(path), cv2.VideoWriter_fourcc(*"mp4v"), cfg.video.fps, (width, height)
    )
    if not writer.isOpened():
        raise RuntimeError(f"OpenCV cannot write MP4 video to {path}")
    try:
        for cam in phone_path(cs, video_cfg, cfg.video.n_frames, rng):
            frame = sensor_image(render(cs.scene, cam, cfg.render).rgb, cfg.render, rng)
            writer.write(np.ascontiguousarray(frame[:, :, ::-1]))
    finally:
        writer.release()


def _write_truth(
    folder: Path,
    cs: CaptureScene,
    cameras: dict[str, Any],
    traits_in: Mapping[str, float],
    landrace: str,
    sample: str,
    seed: int,
) -> dict[str, Any]:
    marks = cs.tiller.landmarks
    traits = traits_from_landmarks(marks)
    truth = {
        "sample": sample,
        "landrace": landrace,
        "units": "mm",
        "mm_per_unit": 1.0,
        "world_frame": "mm; z up; floor z = 0; marker wall in the plane y = 0 facing +y; tiller hung panicle-down",
        "traits": traits,
        "traits_requested": {k: float(traits_in[k]) for k in INPUT_TRAITS},
        "tiller_wall_distance_mm": cs.wall_distance_mm,
        "clamp_mm": cs.clamp_mm,
        "tiller_params": dataclasses.asdict(cs.tiller.params),
        "seed": seed,
    }
    write_json(folder / "truth.json", truth)
    write_json(folder / "cameras.json", cameras)
    write_json(
        folder / "landmarks.json", {k: np.asarray(v, float).tolist() for k, v in marks.items()}
    )
    write_picked_points(folder / "landmarks.pp", marks)
    o3d.io.write_triangle_mesh(
        str(folder / "tiller_mesh.ply"), tiller_mesh(cs.tiller), write_ascii=False
    )
    return truth


def _move_into_place(tmp: Path, out: Path) -> None:
    """Rename the finished capture onto `out`, replacing only the parts it holds."""
    if not out.exists():
        os.replace(tmp, out)
        return
    for item in tmp.iterdir():
        target = out / item.name
        if target.is_dir():
            shutil.rmtree(target)
        elif target.exists():
            target.unlink()
        os.replace(item, target)
