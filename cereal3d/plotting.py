"""Shared figure helpers: every PNG cereal3d writes goes through `save_figure`."""

from __future__ import annotations

import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from cereal3d.io import atomic_path  # noqa: E402
from cereal3d.verify import check_png  # noqa: E402


def save_figure(fig: plt.Figure, path: str | os.PathLike, dpi: int = 110, fit: str = "layout") -> None:
    """Write `fig` as PNG, atomically and decoded back before it is kept (a failed or cut write
    leaves no file), and close it. `fit`: "layout" (tight_layout first), "bbox" (the saved image
    cropped to what is drawn) or "none" (the figure as laid out)."""
    if fit == "layout":
        fig.tight_layout()
    with atomic_path(path, check_png) as tmp:
        fig.savefig(tmp, dpi=dpi, format="png", bbox_inches="tight" if fit == "bbox" else None)
    plt.close(fig)
