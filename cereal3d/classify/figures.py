"""Figures of the classification stage: per preset, a confusion matrix and ROC curves per model
(from the out-of-fold predictions of the task's folds: grouped by scan, every grain scored by a
model that never saw its scan, unless the task could not be grouped, which the title then says);
the trait correlation heatmap (the paper's Fig. 14) and filled-vs-unfilled trait
distributions per variety (Fig. 15)."""

from __future__ import annotations

from collections.abc import Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from sklearn.metrics import confusion_matrix, roc_curve  # noqa: E402

from cereal3d.classify.cv import out_of_fold  # noqa: E402
from cereal3d.classify.run import TaskReport  # noqa: E402


def _panels(n: int) -> tuple[Figure, np.ndarray]:
    columns = min(n, 3)
    rows = -(-n // columns)
    figure, axes = plt.subplots(rows, columns, figsize=(4.2 * columns, 3.9 * rows), squeeze=False)
    for ax in axes.flat[n:]:
        ax.set_visible(False)
    return figure, axes.flat


def confusion_figure(report: TaskReport, preset: str, models: Sequence[str]) -> Figure:
    """Out-of-fold confusion matrix of each model (counts; colour: share of the true class)."""
    classes, n = report.data.classes, len(report.data.y)
    figure, axes = _panels(len(models))
    for ax, model in zip(axes, models):
        predicted, _ = out_of_fold(report.folds, model, preset, report.data.scheme, n)
        counts = confusion_matrix(report.data.y, predicted, labels=range(len(classes)))
        ax.imshow(counts / counts.sum(1, keepdims=True), cmap="Blues", vmin=0, vmax=1)
        if len(classes) <= 12:
            for (i, j), value in np.ndenumerate(counts):
                ax.text(j, i, str(value), ha="center", va="center", fontsize=7)
        ax.set_xticks(range(len(classes)), classes, rotation=90, fontsize=7)
        ax.set_yticks(range(len(classes)), classes, fontsize=7)
        accuracy = np.trace(counts) / counts.sum()
        ax.set(title=f"{model} ({preset}): {100 * accuracy:.1f} %", xlabel="predicted",
               ylabel="true")
    figure.suptitle(f"{report.metrics['task'].iloc[0]}: out-of-fold confusion, {_folds(report)}")
    return figure


def roc_figure(report: TaskReport, preset: str, models: Sequence[str]) -> Figure:
    """Out-of-fold ROC curve of each model (one-vs-rest, one curve per class, when multi-class)."""
    classes, n = report.data.classes, len(report.data.y)
    figure, axes = _panels(len(models))
    for ax, model in zip(axes, models):
        _, scores = out_of_fold(report.folds, model, preset, report.data.scheme, n)
        shown = [len(classes) - 1] if len(classes) == 2 else range(len(classes))
        for k in shown:
            fpr, tpr, _ = roc_curve(report.data.y == k, scores[:, k])
            ax.plot(fpr, tpr, lw=1.2 if len(classes) == 2 else 0.8, label=classes[k])
        ax.plot([0, 1], [0, 1], color="grey", lw=0.6, ls="--")
        row = report.metrics.query("model == @model and preset == @preset and folds == "
                                   "@report.data.scheme")
        ax.set(title=f"{model} ({preset}): AUC {row['auc'].iloc[0]:.3f} (fold mean)",
               xlabel="false positive rate", ylabel="true positive rate")
        ax.legend(fontsize=6, loc="lower right")
    figure.suptitle(f"{report.metrics['task'].iloc[0]}: out-of-fold ROC, {_folds(report)}")
    return figure


def _folds(report: TaskReport) -> str:
    if report.data.grouped:
        return "folds grouped by scan"
    return "PLAIN folds, not grouped by scan (too few scans per class): may hold plate effects"


def correlation_figure(grains: pd.DataFrame, traits: Sequence[str]) -> Figure:
    """Pearson correlation between every pair of traits over the grains (Fig. 14)."""
    correlation = grains[list(traits)].apply(pd.to_numeric, errors="coerce").corr().to_numpy()
    figure, ax = plt.subplots(figsize=(9, 8))
    image = ax.imshow(correlation, cmap="RdBu_r", vmin=-1, vmax=1)
    ax.set_xticks(range(len(traits)), traits, rotation=90, fontsize=7)
    ax.set_yticks(range(len(traits)), traits, fontsize=7)
    figure.colorbar(image, ax=ax, label="Pearson r")
    ax.set_title(f"Trait correlation over {len(grains)} grains")
    return figure


def filled_figure(grains: pd.DataFrame, traits: Sequence[str]) -> Figure:
    """Each of `traits` per variety, filled and unfilled grains side by side (Fig. 15)."""
    known = grains[grains["filled"].fillna("").isin(["filled", "unfilled"])]
    varieties = sorted(known["variety"].astype(str).unique())
    figure, axes = _panels(len(traits))
    for ax, trait in zip(axes, traits):
        for offset, state, colour in ((-0.2, "filled", "tab:green"), (0.2, "unfilled", "tab:red")):
            values = [pd.to_numeric(known.loc[(known["variety"] == v) & (known["filled"] == state),
                                              trait], errors="coerce").dropna() for v in varieties]
            ax.boxplot(values, positions=np.arange(len(varieties)) + offset, widths=0.35,
                       patch_artist=True, boxprops={"facecolor": colour, "alpha": 0.5},
                       flierprops={"markersize": 2}, label=state)
        ax.set_xticks(range(len(varieties)), varieties, rotation=90, fontsize=7)
        ax.set_title(trait, fontsize=9)
    axes[0].legend(fontsize=7)
    figure.suptitle("Filled vs unfilled grains per variety")
    return figure
