"""UQ figures saved as PNG files: convergence of running mean/std, histograms, Sobol index bars."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from .montecarlo import running_statistics
from .sobol import SobolIndices

_UNITS = {
    "eccentricity_ratio": "",
    "attitude_angle_deg": "deg",
    "min_film": "m",
    **{k: "N/m" for k in ("kxx", "kxy", "kyx", "kyy")},
    **{c: "N·s/m" for c in ("cxx", "cxy", "cyx", "cyy")},
}


def _pyplot():
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def _space(fig) -> None:
    # Fixed spacing: tight_layout renders the whole figure once more only to measure the labels.
    fig.subplots_adjust(left=0.07, right=0.98, bottom=0.1, top=0.94, wspace=0.35, hspace=0.6)


def _grid(n: int) -> tuple[int, int]:
    cols = min(4, n)
    return (n + cols - 1) // cols, cols


def plot_convergence(outputs: pd.DataFrame, path: str | Path) -> Path:
    """Running mean and std against N, each divided by its final value (so all outputs share an axis)."""
    plt = _pyplot()
    rows, cols = _grid(outputs.shape[1])
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 2.6 * rows), squeeze=False)
    for ax, name in zip(axes.flat, outputs.columns, strict=False):
        n, mean, std = running_statistics(outputs[name].to_numpy())
        if n.size:
            ax.semilogx(n, mean / mean[-1] if mean[-1] else mean, label="mean / final")
            ax.semilogx(n, std / std[-1] if std[-1] else std, label="std / final")
        ax.axhline(1.0, color="k", lw=0.5)
        ax.set_title(name, fontsize=9)
        ax.set_xlabel("N samples", fontsize=8)
        ax.set_ylim(0.8, 1.2)
    for ax in list(axes.flat)[outputs.shape[1] :]:
        ax.axis("off")
    axes.flat[0].legend(fontsize=7)
    _space(fig)
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_histograms(outputs: pd.DataFrame, path: str | Path, bins: int = 60) -> Path:
    """Histogram (density) of every output column."""
    plt = _pyplot()
    rows, cols = _grid(outputs.shape[1])
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 2.6 * rows), squeeze=False)
    for ax, name in zip(axes.flat, outputs.columns, strict=False):
        v = outputs[name].to_numpy(dtype=float)
        v = v[np.isfinite(v)]
        if v.size:
            ax.hist(v, bins=bins, density=True, color="C0", alpha=0.8)
            for q in np.quantile(v, [0.05, 0.5, 0.95]):
                ax.axvline(q, color="k", lw=0.6, ls="--")
        unit = _UNITS.get(name, "")
        ax.set_xlabel(f"{name} [{unit}]" if unit else name, fontsize=8)
        ax.tick_params(labelsize=7)
    for ax in list(axes.flat)[outputs.shape[1] :]:
        ax.axis("off")
    _space(fig)
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_sobol(indices: list[SobolIndices], path: str | Path) -> Path:
    """Bars of first (solid) and total (hatched) indices per output, one bar group per method."""
    plt = _pyplot()
    outputs = list(indices[0].outputs)
    rows, cols = _grid(len(outputs))
    fig, axes = plt.subplots(rows, cols, figsize=(3.4 * cols, 2.8 * rows), squeeze=False)
    n_inputs = len(indices[0].inputs)
    width = 0.8 / (2 * len(indices))
    x = np.arange(n_inputs)
    for ax, out in zip(axes.flat, outputs, strict=False):
        for m, idx in enumerate(indices):
            if out not in idx.outputs:
                continue
            j = idx.outputs.index(out)
            off = (2 * m) * width - 0.4 + width / 2
            ax.bar(x + off, idx.first[:, j], width, color=f"C{m}", label=f"S1 {idx.method}")
            ax.bar(
                x + off + width,
                idx.total[:, j],
                width,
                color=f"C{m}",
                alpha=0.5,
                hatch="//",
                label=f"ST {idx.method}",
            )
        ax.set_xticks(x, indices[0].inputs, rotation=45, fontsize=7, ha="right")
        ax.set_ylim(0, 1.05)
        ax.set_title(out, fontsize=9)
    for ax in list(axes.flat)[len(outputs) :]:
        ax.axis("off")
    axes.flat[0].legend(fontsize=6)
    _space(fig)
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
