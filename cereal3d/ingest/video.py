"""Frames from a phone video: sample to a target count, keep the sharpest, drop blur and stills.

A phone video of a tiller holds thousands of frames, most of them near-copies of their neighbours
and many smeared by motion. Structure from motion wants a few hundred sharp, distinct views, so
the video is cut into `target_frames` equal windows, the sharpest of a few candidates per window
is kept, and a kept frame is dropped when it is blurred relative to the video's own sharpness
distribution or when it barely differs from the frame kept before it (the phone was held still).
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from cereal3d.errors import InputError


@dataclass(frozen=True)
class VideoParams:
    """How frames are taken from a video (config section `ingest.video`)."""

    target_frames: int
    candidates_per_window: int
    duplicate_max_difference: float


@dataclass(frozen=True)
class VideoFrame:
    """One candidate frame: its index in the video, pixels (BGR) and sharpness."""

    index: int
    bgr: np.ndarray
    sharpness: float


def sharpness(gray: np.ndarray, max_side_px: int) -> float:
    """Variance of the Laplacian on a copy shrunk to `max_side_px`: high for crisp edges.

    Shrinking first makes the number comparable between images of different resolution and keeps
    it cheap; blur that survives the shrink is blur SfM will suffer from too.
    """
    scale = max_side_px / max(gray.shape[:2])
    if scale < 1.0:
        gray = cv2.resize(gray, None, fx=scale, fy=scale, interpolation=cv2.INTER_AREA)
    return float(cv2.Laplacian(gray, cv2.CV_64F).var())


def thumbnail(gray: np.ndarray) -> np.ndarray:
    """A 64-pixel-wide, lightly blurred copy in [0, 1], for near-duplicate tests."""
    height, width = gray.shape[:2]
    small = cv2.resize(gray, (64, max(1, round(64 * height / width))), interpolation=cv2.INTER_AREA)
    return cv2.GaussianBlur(small.astype(np.float32) / 255.0, (3, 3), 0)


def thumbnail_difference(a: np.ndarray, b: np.ndarray) -> float:
    """Mean absolute difference of two thumbnails (0 = identical, 1 = opposite)."""
    if a.shape != b.shape:
        return 1.0
    return float(np.mean(np.abs(a - b)))


def frame_count(path: Path) -> int:
    """Number of frames in a video, counted by decoding when the container does not say."""
    capture = _open(path)
    count = int(capture.get(cv2.CAP_PROP_FRAME_COUNT))
    if count <= 0:
        count = 0
        while capture.grab():
            count += 1
    capture.release()
    return count


def candidate_frames(
    path: Path, params: VideoParams, sharpness_max_side_px: int
) -> Iterator[VideoFrame]:
    """Yield the sharpest of `candidates_per_window` evenly spaced frames in each window."""
    total = frame_count(path)
    if total == 0:
        raise InputError(
            str(path), "the video holds no decodable frames", "re-export it as MP4 (H.264)"
        )
    windows = _windows(total, params.target_frames, params.candidates_per_window)
    wanted = {index: window for window, indices in enumerate(windows) for index in indices}
    best: dict[int, VideoFrame] = {}
    capture = _open(path)
    for index in range(max(wanted) + 1):
        if not capture.grab():
            break
        if index not in wanted:
            continue
        ok, bgr = capture.retrieve()
        if not ok:
            continue
        window = wanted[index]
        gray = cv2.cvtColor(bgr, cv2.COLOR_BGR2GRAY)
        frame = VideoFrame(index, bgr, sharpness(gray, sharpness_max_side_px))
        if window not in best or frame.sharpness > best[window].sharpness:
            best[window] = frame
        if index == windows[window][-1]:
            yield best.pop(window)
    capture.release()
    yield from (best[window] for window in sorted(best))


def _windows(total: int, target: int, per_window: int) -> list[list[int]]:
    """Split frame indices 0..total-1 into `target` windows of up to `per_window` spaced picks."""
    n_windows = min(target, total)
    edges = np.linspace(0, total, n_windows + 1)
    windows = []
    for start, stop in zip(edges[:-1], edges[1:]):
        first, last = int(math.ceil(start)), max(int(math.ceil(stop)) - 1, int(math.ceil(start)))
        picks = np.unique(np.linspace(first, last, per_window).round().astype(int))
        windows.append([int(i) for i in picks if i < total])
    return [w for w in windows if w]


def _open(path: Path) -> cv2.VideoCapture:
    capture = cv2.VideoCapture(str(path))
    if not capture.isOpened():
        raise InputError(
            str(path), "OpenCV cannot open this video", "re-export it as MP4 (H.264) or MOV"
        )
    return capture
