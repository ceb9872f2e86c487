"""Figures of surrogate accuracy, saved as PNG files (matplotlib, no display needed)."""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pandas as pd

#: Values spanning more than this ratio (largest / smallest |value|) are drawn on log (one sign) or
#: symmetric-log (both signs) axes: the coefficients span decades between light and heavy load.
DECADES_RATIO = 100.0
#: The relative error of a point divides by |true|, floored at this fraction of the largest |true| so that
#: a value crossing zero (a cross-coupled term) does not turn a small absolute error into an infinite one.
RELATIVE_FLOOR = 0.01


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _scale_axis(ax, values: np.ndarray, axis: str) -> None:
    finite = np.abs(values[np.isfinite(values)])
    nonzero = finite[finite > 0]
    if nonzero.size == 0 or nonzero.max() / nonzero.min() < DECADES_RATIO:
        return
    set_scale = ax.set_xscale if axis == "x" else ax.set_yscale
    if np.all(values[np.isfinite(values)] > 0):
        set_scale("log")
    else:
        # Linear below a power of ten near the smallest tenth of the magnitudes, logarithmic beyond; the linear
        # part two decades wide so that the labels at −t, 0 and +t do not run into each other.
        threshold = 10.0 ** math.ceil(math.log10(float(np.quantile(nonzero, 0.1))))
        set_scale("symlog", linthresh=threshold, linscale=2.0)


def parity_plot(
    true: pd.DataFrame,
    predicted: pd.DataFrame,
    outputs: Sequence[str],
    path: str | os.PathLike,
    title: str = "",
    scores: pd.DataFrame | None = None,
) -> Path:
    """Predicted against true value, one panel per output with the y = x line, and under each the per-point
    relative error; engineering units, log or symmetric-log axes where the values span decades. Returns
    ``path``."""
    from matplotlib.ticker import MaxNLocator

    from ..plots.units import display, to_display

    plt = _pyplot()
    n = len(outputs)
    cols = min(4, n)
    rows = math.ceil(n / cols)
    fig = plt.figure(figsize=(3.4 * cols, 4.4 * rows + 0.4), layout="constrained")
    grid = fig.add_gridspec(2 * rows, cols, height_ratios=[3, 1.3] * rows)
    for k, name in enumerate(outputs):
        r, c = divmod(k, cols)
        ax = fig.add_subplot(grid[2 * r, c])
        err_ax = fig.add_subplot(grid[2 * r + 1, c], sharex=ax)
        y = to_display(name, np.asarray(true[name], dtype=float))
        yhat = to_display(name, np.asarray(predicted[name], dtype=float))
        low, high = float(np.nanmin([y.min(), yhat.min()])), float(np.nanmax([y.max(), yhat.max()]))
        ax.plot([low, high], [low, high], color="0.5", lw=0.8, label="y = x")
        ax.scatter(y, yhat, s=3, alpha=0.5, linewidths=0)
        _scale_axis(ax, np.concatenate([y, yhat]), "x")
        _scale_axis(ax, np.concatenate([y, yhat]), "y")
        unit = display(name).unit
        text = display(name).symbol + (f" ({unit})" if unit else "")
        if scores is not None and name in scores.index:
            text += f"   R² = {scores.loc[name, 'r2']:.5f}"
        ax.set_title(text, fontsize=8)
        ax.set_ylabel("surrogate", fontsize=7)
        ax.tick_params(labelsize=7, labelbottom=False)
        ax.grid(True, which="major", alpha=0.3)
        floor = RELATIVE_FLOOR * float(np.nanmax(np.abs(y))) if y.size else 1.0
        relative = (yhat - y) / np.maximum(np.abs(y), floor if floor > 0 else 1.0)
        err_ax.scatter(y, 100.0 * relative, s=3, alpha=0.5, linewidths=0, color="tab:red")
        err_ax.axhline(0.0, color="0.5", lw=0.8)
        err_ax.set_xlabel("solver (test split)", fontsize=7)
        err_ax.set_ylabel("error (%)", fontsize=7)
        err_ax.tick_params(labelsize=7)
        err_ax.grid(True, alpha=0.3)
        if ax.get_xscale() == "linear":
            # Few ticks: long labels of a linear axis (cxy in kN·s/m) otherwise run into each other.
            err_ax.xaxis.set_major_locator(MaxNLocator(4))
    fig.supxlabel(
        f"error = (surrogate − solver) / |solver|, |solver| floored at {RELATIVE_FLOOR:.0%} of its largest value",
        fontsize=7,
    )
    if title:
        fig.suptitle(title, fontsize="medium")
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


def adaptive_curve_plot(curve: pd.DataFrame, path: str | os.PathLike, goal: dict[str, float], title: str = "") -> Path:
    """Per-point K/C error on the test rows (95th percentile and maximum, %) against training rows: the
    adaptive rounds beside plain LHS with the same number of rows.

    ``curve`` has columns ``stage`` ("initial", "adaptive k", "plain lhs"), ``train_size``,
    ``coefficient_p95``, ``coefficient_max`` (fractions); ``goal`` the targets ``coefficient_p95`` and
    ``coefficient_max`` (fractions), drawn as horizontal lines.
    """
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.0, 4.2))
    first = curve[curve["stage"] == "initial"]
    adaptive = pd.concat([first, curve[curve["stage"].str.startswith("adaptive")]]).sort_values("train_size")
    plain = pd.concat([first, curve[curve["stage"] == "plain lhs"]]).sort_values("train_size")
    for frame, label, color in ((adaptive, "adaptive rounds", "C0"), (plain, "plain LHS", "C1")):
        if len(frame) < 2 and label == "plain LHS":
            continue
        ax.semilogy(frame["train_size"], 100 * frame["coefficient_p95"], "o-", color=color, label=f"{label}: p95")
        ax.semilogy(frame["train_size"], 100 * frame["coefficient_max"], "s--", color=color, label=f"{label}: max")
    ax.axhline(100 * goal["coefficient_p95"], color="0.4", ls=":", lw=1, label="goal p95")
    ax.axhline(100 * goal["coefficient_max"], color="0.4", ls="-.", lw=1, label="goal max")
    ax.set_xlabel("training rows")
    ax.set_ylabel("K, C term error / matrix max on the test rows, %")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    if title:
        ax.set_title(title, fontsize=10)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
