"""UQ figures saved as PNG files: convergence of the running mean and std, each output's distribution with
its quantiles named, and the Sobol indices with their bootstrap intervals.

Values are shown in engineering units (µm, MN/m, kN·s/m, °; :mod:`hydrobearing.plots.units`).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from ..plots.units import display, label, to_display
from .montecarlo import running_statistics
from .sobol import SobolIndices

#: Quantiles marked on each distribution, with their line styles and legend names.
QUANTILE_LINES = ((0.05, ":", "5 % quantile"), (0.5, "-", "median"), (0.95, "--", "95 % quantile"))
#: The y range of the convergence panels: running value / final value in [1 − band, 1 + band].
CONVERGENCE_BAND = 0.2
#: A first-order index this far below 0, or above its total index, is flagged on the Sobol figure as sampling
#: error: both are impossible for the exact indices (0 ≤ S1 ≤ ST), so only the estimate can get there.
SOBOL_FLAG_MARGIN = 0.01


def _pyplot():
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def _grid(n: int) -> tuple[int, int]:
    cols = min(4, n)
    return (n + cols - 1) // cols, cols


def _save(fig, path: str | Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    _pyplot().close(fig)
    return path


def plot_convergence(outputs: pd.DataFrame, path: str | Path) -> Path:
    """Running mean and std against N, each divided by its final value (so all outputs share an axis)."""
    plt = _pyplot()
    rows, cols = _grid(outputs.shape[1])
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 2.7 * rows + 0.6), squeeze=False, layout="constrained")
    for ax, name in zip(axes.flat, outputs.columns, strict=False):
        n, mean, std = running_statistics(outputs[name].to_numpy())
        if n.size:
            ax.semilogx(n, mean / mean[-1] if mean[-1] else mean, label="running mean / final mean")
            ax.semilogx(n, std / std[-1] if std[-1] else std, label="running std / final std")
        ax.axhline(1.0, color="k", lw=0.5)
        ax.set_title(display(name).symbol, fontsize=9)
        ax.set_xlabel("samples N", fontsize=8)
        ax.set_ylabel("value / final value", fontsize=8)
        ax.set_ylim(1.0 - CONVERGENCE_BAND, 1.0 + CONVERGENCE_BAND)
        ax.tick_params(labelsize=7)
        ax.grid(True, which="both", alpha=0.3)
    for ax in list(axes.flat)[outputs.shape[1] :]:
        ax.axis("off")
    handles, labels = axes.flat[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=2, fontsize=8, frameon=False)
    fig.suptitle(
        f"Convergence of the Monte Carlo estimates ({len(outputs)} samples): flat at 1 means converged",
        fontsize="medium",
    )
    return _save(fig, path)


def _distribution(ax, name: str, values: np.ndarray, bins: int, *, legend: bool) -> None:
    shown = to_display(name, values)
    unit = display(name).unit
    ax.hist(shown, bins=bins, density=True, color="C0", alpha=0.75, label="histogram")
    for q, style, text in QUANTILE_LINES:
        value = float(np.quantile(shown, q))
        ax.axvline(value, color="k", lw=0.9, ls=style, label=f"{text} = {value:.4g} {unit}".rstrip())
    ax.set_xlabel(label(name), fontsize=8)
    per = f"({unit})" if any(c in unit for c in "/·") else unit
    ax.set_ylabel(f"probability density (1/{per})" if unit else "probability density", fontsize=8)
    ax.ticklabel_format(axis="x", useOffset=False)
    ax.tick_params(labelsize=7)
    ax.set_title(display(name).title, fontsize=8)
    if legend:
        # Above the axes: a histogram fills its whole width.
        ax.legend(fontsize=6, loc="lower left", bbox_to_anchor=(0.0, 1.08), ncol=2, frameon=False)


def plot_histograms(outputs: pd.DataFrame, path: str | Path, bins: int = 60) -> Path:
    """Histogram (probability density) of every output, with its 5 %, 50 % and 95 % quantiles."""
    plt = _pyplot()
    rows, cols = _grid(outputs.shape[1])
    fig, axes = plt.subplots(rows, cols, figsize=(3.4 * cols, 2.9 * rows + 0.6), squeeze=False, layout="constrained")
    for ax, name in zip(axes.flat, outputs.columns, strict=False):
        v = outputs[name].to_numpy(dtype=float)
        v = v[np.isfinite(v)]
        if v.size:
            _distribution(ax, name, v, bins, legend=False)
    for ax in list(axes.flat)[outputs.shape[1] :]:
        ax.axis("off")
    from matplotlib.lines import Line2D

    handles = [Line2D([], [], color="k", ls=style, lw=0.9) for _, style, _ in QUANTILE_LINES]
    fig.legend(
        handles, [t for _, _, t in QUANTILE_LINES], loc="outside lower center", ncol=3, fontsize=8, frameon=False
    )
    fig.suptitle(f"Distribution of each output over {len(outputs)} Monte Carlo samples", fontsize="medium")
    return _save(fig, path)


def plot_distribution(name: str, values: np.ndarray, path: str | Path, bins: int = 60) -> Path:
    """One output's distribution: histogram, the 5 %, 50 % and 95 % quantiles named with their values."""
    plt = _pyplot()
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    fig, ax = plt.subplots(figsize=(5.5, 4.0), layout="constrained")
    if v.size:
        _distribution(ax, name, v, bins, legend=True)
        shown = to_display(name, v)
        unit = display(name).unit
        ax.set_title(
            f"{display(name).title}: mean {shown.mean():.4g} {unit}, std {shown.std(ddof=1):.3g} {unit}"
            f" ({v.size} samples)",
            fontsize=8,
        )
    fig.suptitle(f"Distribution of the {display(name).title}", fontsize="medium")
    return _save(fig, path)


def plot_sobol(indices: list[SobolIndices], path: str | Path) -> Path:
    """Bars of first (solid) and total (hatched) indices per output, one bar group per method, with the
    bootstrap intervals as error bars where the method has them. A first-order estimate below 0 or above its
    total index is impossible for the exact indices and is labelled as sampling error."""
    plt = _pyplot()
    outputs = list(indices[0].outputs)
    rows, cols = _grid(len(outputs))
    fig, axes = plt.subplots(rows, cols, figsize=(3.5 * cols, 3.0 * rows + 0.8), squeeze=False, layout="constrained")
    n_inputs = len(indices[0].inputs)
    width = 0.8 / (2 * len(indices))
    x = np.arange(n_inputs)
    input_labels = [display(name).text for name in indices[0].inputs]
    for ax, out in zip(axes.flat, outputs, strict=False):
        flagged = []
        for m, idx in enumerate(indices):
            if out not in idx.outputs:
                continue
            j = idx.outputs.index(out)
            off = (2 * m) * width - 0.4 + width / 2
            first, total = idx.first[:, j], idx.total[:, j]
            err_first = err_total = None
            if idx.first_ci is not None and idx.total_ci is not None:
                err_first = np.abs(np.stack([first - idx.first_ci[0, :, j], idx.first_ci[1, :, j] - first]))
                err_total = np.abs(np.stack([total - idx.total_ci[0, :, j], idx.total_ci[1, :, j] - total]))
            kw = {"capsize": 2, "error_kw": {"lw": 0.7}}
            ax.bar(x + off, first, width, yerr=err_first, color=f"C{m}", label=f"first order, {idx.method}", **kw)
            ax.bar(
                x + off + width,
                total,
                width,
                yerr=err_total,
                color=f"C{m}",
                alpha=0.45,
                hatch="//",
                label=f"total, {idx.method}",
                **kw,
            )
            for i in range(n_inputs):
                if first[i] < -SOBOL_FLAG_MARGIN or first[i] > total[i] + SOBOL_FLAG_MARGIN:
                    flagged.append(f"{idx.method} {input_labels[i]}")
        ax.set_xticks(x, input_labels, rotation=30, fontsize=7, ha="right")
        ax.axhline(0.0, color="0.4", lw=0.6)
        low = min(-0.05, float(np.nanmin([np.nanmin(s.first) for s in indices])) - 0.05)
        highs = [float(np.nanmax(s.total_ci[1])) for s in indices if s.total_ci is not None]
        highs += [float(np.nanmax(s.first_ci[1])) for s in indices if s.first_ci is not None]
        ax.set_ylim(low, max([1.1, *[h + 0.05 for h in highs]]))
        ax.set_ylabel("Sobol index", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.set_title(display(out).symbol, fontsize=9)
        if flagged:
            ax.text(
                0.02,
                0.97,
                "S1 < 0 or S1 > ST: sampling error\n(" + ", ".join(flagged) + ")",
                transform=ax.transAxes,
                fontsize=6,
                va="top",
                color="tab:red",
            )
    for ax in list(axes.flat)[len(outputs) :]:
        ax.axis("off")
    handles, labels = axes.flat[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=min(4, len(labels)), fontsize=7, frameon=False)
    fig.suptitle(
        "Sobol indices: share of each output's variance due to each input (error bars: bootstrap intervals)",
        fontsize="medium",
    )
    return _save(fig, path)
