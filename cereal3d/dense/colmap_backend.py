"""The GPU backend: COLMAP's PatchMatch stereo and stereo fusion, through pycolmap or a `colmap` binary.

PatchMatch needs CUDA. pycolmap reports whether it was built with CUDA (`pycolmap.has_cuda`); a
`colmap` binary says "with CUDA" or "without CUDA" in its `colmap -h` banner. A build with CUDA
is still no use without a visible NVIDIA device, so both are checked: that is what `auto` relies
on, and what the `dense` rule asks SLURM for a GPU by.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pycolmap

from cereal3d.process import run_tied


@dataclass(frozen=True)
class CudaSupport:
    pycolmap_cuda: bool  # pycolmap built with CUDA
    colmap_binary: str | None  # path of a `colmap` on PATH built with CUDA
    device_visible: bool  # an NVIDIA device is visible to this process

    @property
    def usable(self) -> bool:
        return self.device_visible and (self.pycolmap_cuda or self.colmap_binary is not None)

    def describe(self) -> str:
        return (
            f"pycolmap with CUDA: {self.pycolmap_cuda}; colmap binary with CUDA: "
            f"{self.colmap_binary or 'none'}; NVIDIA device visible: {self.device_visible}"
        )


def colmap_binary_has_cuda(banner: str) -> bool:
    """True when a `colmap -h` banner says the build has CUDA ("... with CUDA)")."""
    return "with cuda" in banner.lower() and "without cuda" not in banner.lower()


def nvidia_device_visible() -> bool:
    """An NVIDIA device node exists and CUDA_VISIBLE_DEVICES does not hide every device."""
    hidden = os.environ.get("CUDA_VISIBLE_DEVICES")
    if hidden is not None and hidden.strip() in ("", "-1", "none", "NoDevFiles"):
        return False
    return any(Path("/dev").glob("nvidia[0-9]*"))


def detect_cuda() -> CudaSupport:
    binary = shutil.which("colmap")
    binary_cuda = None
    if binary:
        try:
            banner = run_tied(
                [binary, "-h"], capture_output=True, text=True, timeout=30, check=False
            ).stdout
        except (OSError, subprocess.TimeoutExpired):
            banner = ""
        binary_cuda = binary if colmap_binary_has_cuda(banner) else None
    return CudaSupport(bool(pycolmap.has_cuda), binary_cuda, nvidia_device_visible())


def choose_backend(requested: str, cuda: CudaSupport) -> str:
    """'colmap' or 'cpu' for the configured `dense.backend` (auto | colmap | cpu)."""
    if requested == "cpu":
        return "cpu"
    if requested == "colmap":
        if not cuda.usable:
            raise RuntimeError(
                "dense.backend is 'colmap', but COLMAP PatchMatch needs CUDA and none is usable "
                f"here ({cuda.describe()}); set dense.backend to 'cpu' or 'auto', or run this rule "
                "on a GPU node with a CUDA build of pycolmap or colmap"
            )
        return "colmap"
    if requested == "auto":
        return "colmap" if cuda.usable else "cpu"
    raise ValueError(f"unknown dense.backend '{requested}' (auto | colmap | cpu)")


def patch_match_options(cfg: dict[str, Any]) -> pycolmap.PatchMatchOptions:
    """pycolmap PatchMatch options from the `dense.colmap.patch_match` config section."""
    options = pycolmap.PatchMatchOptions()
    for key, value in cfg.items():
        setattr(options, key, value)
    return options


def stereo_fusion_options(cfg: dict[str, Any]) -> pycolmap.StereoFusionOptions:
    options = pycolmap.StereoFusionOptions()
    for key, value in cfg.items():
        setattr(options, key, value)
    return options


def cli_flag(value: Any) -> str:
    return str(int(value)) if isinstance(value, bool) else str(value)


def colmap_commands(
    binary: str, sparse_dir: Path, image_dir: Path, workspace: Path, fused_ply: Path,
    cfg: dict[str, Any],
) -> list[list[str]]:
    """The three `colmap` command lines equivalent to the pycolmap calls, options included."""
    undistort = [
        binary, "image_undistorter", "--image_path", str(image_dir), "--input_path",
        str(sparse_dir), "--output_path", str(workspace), "--output_type", "COLMAP",
        "--max_image_size", str(cfg["max_image_size_px"]),
    ]
    stereo = [binary, "patch_match_stereo", "--workspace_path", str(workspace),
              "--workspace_format", "COLMAP"]
    for key, value in cfg["patch_match"].items():
        stereo += [f"--PatchMatchStereo.{key}", cli_flag(value)]
    fusion = [binary, "stereo_fusion", "--workspace_path", str(workspace), "--workspace_format",
              "COLMAP", "--input_type", "geometric", "--output_type", "PLY", "--output_path",
              str(fused_ply)]
    for key, value in cfg["fusion"].items():
        fusion += [f"--StereoFusion.{key}", cli_flag(value)]
    return [undistort, stereo, fusion]


def run_colmap_mvs(
    sparse_dir: Path, image_dir: Path, workspace: Path, fused_ply: Path, cfg: dict[str, Any],
    cuda: CudaSupport,
) -> None:
    """Undistort, PatchMatch (geometric consistency) and fuse into `fused_ply` (COLMAP's PLY:
    positions, normals, colours), with pycolmap when it has CUDA, else the `colmap` binary."""
    workspace.mkdir(parents=True, exist_ok=True)
    if cuda.pycolmap_cuda:
        pycolmap.undistort_images(
            output_path=str(workspace), input_path=str(sparse_dir), image_path=str(image_dir),
            output_type="COLMAP",
            undistort_options=pycolmap.UndistortCameraOptions(
                max_image_size=int(cfg["max_image_size_px"])
            ),
        )
        pycolmap.patch_match_stereo(
            str(workspace), workspace_format="COLMAP", options=patch_match_options(cfg["patch_match"])
        )
        pycolmap.stereo_fusion(
            str(fused_ply), str(workspace), workspace_format="COLMAP", input_type="geometric",
            options=stereo_fusion_options(cfg["fusion"]), output_type="ply",
        )
        return
    for command in colmap_commands(cuda.colmap_binary, sparse_dir, image_dir, workspace,
                                   fused_ply, cfg):
        run_tied(command, check=True)
