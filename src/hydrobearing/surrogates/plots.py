"""Figures of surrogate accuracy, saved as PNG files (matplotlib, no display needed)."""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pandas as pd

UNITS = {
    "eccentricity_ratio": "-",
    "attitude_angle_deg": "deg",
    "min_film": "m",
    **{k: "N/m" for k in ("kxx", "kxy", "kyx", "kyy")},
    **{c: "N·s/m" for c in ("cxx", "cxy", "cyx", "cyy")},
}


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def parity_plot(
    true: pd.DataFrame,
    predicted: pd.DataFrame,
    outputs: Sequence[str],
    path: str | os.PathLike,
    title: str = "",
    scores: pd.DataFrame | None = None,
) -> Path:
    """Predicted against true value, one panel per output, with the y = x line; returns ``path``."""
    plt = _pyplot()
    n = len(outputs)
    cols = min(4, n)
    rows = math.ceil(n / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 3.0 * rows), squeeze=False)
    for ax, name in zip(axes.flat, outputs, strict=False):
        y = np.asarray(true[name], dtype=float)
        yhat = np.asarray(predicted[name], dtype=float)
        low, high = float(min(y.min(), yhat.min())), float(max(y.max(), yhat.max()))
        ax.plot([low, high], [low, high], color="0.5", lw=0.8)
        ax.scatter(y, yhat, s=3, alpha=0.5)
        label = f"{name} [{UNITS.get(name, '')}]"
        if scores is not None and name in scores.index:
            label += f"\nR² = {scores.loc[name, 'r2']:.5f}"
        ax.set_title(label, fontsize=8)
        ax.tick_params(labelsize=7)
    for ax in list(axes.flat)[n:]:
        ax.set_visible(False)
    fig.supxlabel("solver (test split)")
    fig.supylabel("surrogate")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def learning_curve_plot(curve: pd.DataFrame, path: str | os.PathLike, title: str = "") -> Path:
    """Test NRMSE (mean and worst over outputs) against training size, every surrogate on one figure.

    ``curve`` has columns ``surrogate``, ``train_size``, ``mean_nrmse``, ``max_nrmse``.
    """
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(5.5, 4.0))
    for kind, group in curve.groupby("surrogate", sort=False):
        group = group.sort_values("train_size")
        (line,) = ax.loglog(group["train_size"], group["mean_nrmse"], "o-", label=f"{kind}: mean over outputs")
        ax.loglog(group["train_size"], group["max_nrmse"], "s--", color=line.get_color(), label=f"{kind}: worst")
    ax.set_xlabel("training samples")
    ax.set_ylabel("test NRMSE (RMSE / range)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    if title:
        ax.set_title(title)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
