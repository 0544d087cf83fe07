"""Agreement of measured tiller traits with a reference (manual measurement, or the demo's truth).

Lengths get R², RMSE, rRMSE (RMSE / mean of the reference, %) and MAPE (%); angles get MAE and
RMSE in degrees (a percentage of an angle means little). Each over all the values and over the
unflagged ones alone (what a user keeps who drops flagged traits, as the GWAS does). One scatter
per trait with the 1:1 line, flagged values hollow.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
import pandas as pd


@dataclass(frozen=True)
class Agreement:
    trait: str
    reference: str
    unit: str
    n: int
    r2: float
    rmse: float
    rrmse_pct: float
    mape_pct: float
    mae: float
    bias: float


def agreement(measured: np.ndarray, reference: np.ndarray, trait: str, reference_name: str, unit: str) -> Agreement:
    """Metrics over the pairs where both values are present. R² is 1 - SSres/SStot about the
    reference mean (NaN with fewer than two pairs or no spread in the reference)."""
    m, r = np.asarray(measured, float), np.asarray(reference, float)
    ok = np.isfinite(m) & np.isfinite(r)
    m, r = m[ok], r[ok]
    n = int(len(m))
    if n == 0:
        return Agreement(trait, reference_name, unit, 0, *(float("nan"),) * 6)
    err = m - r
    rmse = float(np.sqrt(np.mean(err**2)))
    ss_tot = float(np.sum((r - r.mean()) ** 2))
    spread = ss_tot > 1e-12 * float(np.sum(r**2))  # equal references (to rounding) have no R²
    r2 = float(1 - np.sum(err**2) / ss_tot) if n >= 2 and spread else float("nan")
    lengths = unit != "deg"
    rrmse = 100 * rmse / float(np.mean(r)) if lengths and np.mean(r) != 0 else float("nan")
    mape = float(100 * np.mean(np.abs(err) / np.abs(r))) if lengths and np.all(r != 0) else float("nan")
    return Agreement(trait, reference_name, unit, n, r2, rmse, rrmse, mape, float(np.mean(np.abs(err))),
                     float(np.mean(err)))


def agreement_table(pairs: pd.DataFrame) -> pd.DataFrame:
    """`pairs` has columns sample, trait, unit, reference, measured, expected and, optionally,
    flagged: one row per metric set, its `subset` "all" or (with flagged) "unflagged"."""
    rows = []
    for (ref, trait), g in pairs.groupby(["reference", "trait"], sort=False):
        subsets = {"all": g}
        if "flagged" in g:
            subsets["unflagged"] = g[~g["flagged"].astype(bool)]
        for subset, values in subsets.items():
            metrics = agreement(values["measured"], values["expected"], trait, ref, g["unit"].iloc[0])
            rows.append({**asdict(metrics), "subset": subset})
    return pd.DataFrame(rows)


def scatter(pairs: pd.DataFrame, metrics: pd.DataFrame, path: str) -> None:
    """One panel per trait (and reference): measured against expected, with the 1:1 line."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from cereal3d.plotting import save_figure

    groups = list(pairs.groupby(["reference", "trait"], sort=False))
    n = max(1, len(groups))
    cols = min(4, n)
    rows = int(np.ceil(n / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(3.6 * cols, 3.4 * rows), squeeze=False)
    for ax in axes.ravel()[n:]:
        ax.axis("off")
    for ax, ((ref, trait), g) in zip(axes.ravel(), groups):
        unit = g["unit"].iloc[0]
        flagged = g["flagged"].astype(bool) if "flagged" in g else pd.Series(False, index=g.index)
        ax.scatter(g["expected"][~flagged], g["measured"][~flagged], s=18)
        if flagged.any():
            ax.scatter(g["expected"][flagged], g["measured"][flagged], s=18, facecolors="none",
                       edgecolors="C3", label="flagged")
        values = np.r_[g["expected"].to_numpy(float), g["measured"].to_numpy(float)]
        values = values[np.isfinite(values)]
        lo, hi = (values.min(), values.max()) if len(values) else (0.0, 1.0)
        pad = 0.05 * (hi - lo) + 1e-6
        ax.plot([lo - pad, hi + pad], [lo - pad, hi + pad], "k--", lw=1, label="1:1")
        row = metrics[(metrics["trait"] == trait) & (metrics["reference"] == ref) & (metrics["subset"] == "all")].iloc[0]
        text = (f"n={row.n}  MAE={row.mae:.2f} {unit}" if unit == "deg"
                else f"n={row.n}  rRMSE={row.rrmse_pct:.2f}%\nMAPE={row.mape_pct:.2f}%  R²={row.r2:.3f}")
        ax.text(0.03, 0.97, text, transform=ax.transAxes, va="top", fontsize=8)
        ax.legend(loc="lower right", fontsize=7)
        ax.set_title(f"{trait} vs {ref}", fontsize=9)
        ax.set_xlabel(f"{ref} ({unit})")
        ax.set_ylabel(f"measured ({unit})")
    save_figure(fig, path, dpi=120)


def collect_pairs(table_path: str, manual_tiller_length_cm: dict[str, float | None],
                  truth_files: dict[str, str]) -> pd.DataFrame:
    """Measured/expected pairs: tiller length vs the sheet's manual value, every trait vs the truth;
    `flagged` where the measured value carries QC flags (its `<trait>_flags` column in the table).

    `truth_files` maps a sample to its truth.json (simulated captures only; validation alone reads it).
    """
    from cereal3d.io import read_json
    from cereal3d.tiller.landmarks import TRAITS

    table = pd.read_csv(table_path, sep="\t", dtype={"sample": str})
    rows = []
    for rec in table.to_dict("records"):
        sample = rec["sample"]
        flagged = {name: isinstance(rec.get(f"{name}_flags"), str) and rec[f"{name}_flags"] != "" for name in TRAITS}
        manual = manual_tiller_length_cm.get(sample)
        if manual is not None and np.isfinite(float(manual)):
            rows.append((sample, "tiller_length_cm", "cm", "manual", rec["tiller_length_cm"], float(manual),
                         flagged["tiller_length_cm"]))
        if sample in truth_files:
            truth = read_json(truth_files[sample])
            traits = truth.get("traits", truth)
            for name in TRAITS:
                if name in traits and traits[name] is not None:
                    value = traits[name]["value"] if isinstance(traits[name], dict) else traits[name]
                    rows.append((sample, name, "deg" if name.endswith("_deg") else "cm", "truth", rec[name],
                                 float(value), flagged[name]))
    return pd.DataFrame(rows, columns=["sample", "trait", "unit", "reference", "measured", "expected", "flagged"])


def manual_tiller_lengths(sheet: pd.DataFrame) -> dict[str, float]:
    """sample -> manual_tiller_length_cm for the rows of the sample sheet that give one."""
    if "manual_tiller_length_cm" not in sheet:
        return {}
    values = pd.to_numeric(sheet["manual_tiller_length_cm"], errors="coerce")
    return {str(s): float(v) for s, v in zip(sheet["sample"], values) if pd.notna(v)}


def truth_files(
    samples: list[str], truth_root: str, demo_outdir: str | None, name: str
) -> dict[str, str]:
    """sample -> {truth_root}/{sample}/truth/{name} where it exists, or where the demo's
    simulate rules will write it (`truth_root` inside `demo_outdir`)."""
    import os
    from pathlib import Path

    files = {s: f"{truth_root}/{s}/truth/{name}" for s in samples}
    in_demo = demo_outdir is not None and Path(truth_root).is_relative_to(demo_outdir)
    return {s: f for s, f in files.items() if in_demo or os.path.exists(f)}
