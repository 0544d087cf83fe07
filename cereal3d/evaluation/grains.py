"""Grain traits against the demo truth or a lab's manual (micrometer) measurements: MAPE, RMSE and
R^2 per trait and per species, the reference sphere's area and volume error, and a scatter per trait
(measured against reference, as the grain paper's Fig. 12)."""

from __future__ import annotations

import math
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from cereal3d.grains.traits import TRAIT_COLUMNS  # noqa: E402
from cereal3d.plotting import save_figure  # noqa: E402

#: Traits shown in the scatter figure.
SCATTER_TRAITS = ("l_mm", "w_mm", "h_mm", "S_mm2", "V_mm3", "S_xy_mm2")
#: Species name of the reference sphere's scans.
SPHERE_SPECIES = "reference"


def paired(table: pd.DataFrame, references: dict[str, pd.DataFrame]) -> pd.DataFrame:
    """Long table of (scan, position, species, trait, measured, reference) for every measured grain
    whose reference (truth or manual table of that scan) has the trait."""
    rows = []
    for scan, reference in references.items():
        measured = table[table["scan"] == scan]
        merged = measured.merge(reference, on="position", suffixes=("", "_ref"))
        for trait in TRAIT_COLUMNS:
            if f"{trait}_ref" not in merged:
                continue
            ok = merged[trait].notna() & merged[f"{trait}_ref"].notna()
            rows.append(pd.DataFrame({"scan": scan, "position": merged.loc[ok, "position"],
                                      "species": merged.loc[ok, "species"], "trait": trait,
                                      "measured": merged.loc[ok, trait], "reference": merged.loc[ok, f"{trait}_ref"]}))
    columns = ["scan", "position", "species", "trait", "measured", "reference"]
    return pd.concat(rows, ignore_index=True) if rows else pd.DataFrame(columns=columns)


def metrics(pairs: pd.DataFrame) -> pd.DataFrame:
    """Per trait, per species (and 'all' grains, the sphere left out): n, MAPE %, RMSE, R^2, bias %."""
    grains = pairs[pairs["species"] != SPHERE_SPECIES]
    groups = [(("all", trait), frame) for trait, frame in grains.groupby("trait", sort=False)]
    groups += [((species, trait), frame) for (species, trait), frame in grains.groupby(["species", "trait"], sort=False)]
    rows = []
    for (species, trait), frame in groups:
        error = frame["measured"] - frame["reference"]
        spread = ((frame["reference"] - frame["reference"].mean()) ** 2).sum()
        rows.append({"trait": trait, "species": species, "n": len(frame),
                     "mape_pct": float((error.abs() / frame["reference"].abs()).mean() * 100),
                     "bias_pct": float((error / frame["reference"].abs()).mean() * 100),
                     "rmse": float(np.sqrt((error**2).mean())),
                     "r2": float(1 - (error**2).sum() / spread) if spread > 0 else math.nan})
    return pd.DataFrame(rows, columns=["trait", "species", "n", "mape_pct", "bias_pct", "rmse", "r2"])


def sphere_errors(table: pd.DataFrame, radius_mm: float) -> dict:
    """Surface-area and volume errors (%) of each reference sphere scan against the sphere of
    `radius_mm` (4 pi r^2, 4/3 pi r^3)."""
    spheres = table[(table["species"] == SPHERE_SPECIES) & table["S_mm2"].notna()]
    area, volume = 4 * math.pi * radius_mm**2, 4 / 3 * math.pi * radius_mm**3
    scans = [{"scan": row.scan, "S_mm2": {"value": row.S_mm2, "unit": "mm2"},
              "V_mm3": {"value": row.V_mm3, "unit": "mm3"},
              "S_error_pct": 100 * (row.S_mm2 / area - 1), "V_error_pct": 100 * (row.V_mm3 / volume - 1)}
             for row in spheres.itertuples(index=False)]
    return {"radius_mm": radius_mm, "true_S_mm2": area, "true_V_mm3": volume, "scans": scans}


def scatter_figure(path: str | os.PathLike, pairs: pd.DataFrame) -> None:
    """Measured against reference, one panel per trait of SCATTER_TRAITS, coloured by species."""
    fig, axes = plt.subplots(2, 3, figsize=(12, 7.5))
    grains = pairs[pairs["species"] != SPHERE_SPECIES]
    for ax, trait in zip(axes.ravel(), SCATTER_TRAITS):
        frame = grains[grains["trait"] == trait]
        for species, part in frame.groupby("species"):
            ax.scatter(part["reference"], part["measured"], s=8, label=species)
        if len(frame):
            low, high = frame[["reference", "measured"]].min().min(), frame[["reference", "measured"]].max().max()
            ax.plot([low, high], [low, high], "k--", lw=0.8)
        ax.set_title(trait)
        ax.set_xlabel(f"reference {trait}")
        ax.set_ylabel(f"measured {trait}")
    axes[0, 0].legend(fontsize=8)
    save_figure(fig, path, 100)
