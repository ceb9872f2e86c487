"""Figures of a design chart (a ``ChartTable`` of :mod:`hydrobearing.studies.chart`, taken by its columns:
plots sit below studies, so this module does not import it): ε and φ, K̄, C̄, h_min/F and the friction
and flow groups against the Sommerfeld number on a log axis, in the style of Raimondi & Boyd and Someya.

The coefficient charts use a symmetric-log y axis: K̄ and C̄ span decades between heavy and light load,
and the cross terms change sign. An optional error band (half-widths per column, same units) is drawn
around each curve, with a legend entry that says what it is.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from .units import RPM_PER_RAD_S, display, label

__all__ = ["CHART_FIGURES", "chart_figures"]

#: File names written by :func:`chart_figures`, in order.
CHART_FIGURES = ("chart_eccentricity.png", "chart_stiffness.png", "chart_damping.png", "chart_film.png")
DPI = 120
#: Linear range of the symmetric-log coefficient axes: |K̄|, |C̄| below 1 are drawn linearly (the cross
#: terms pass through zero there), above it logarithmically.
SYMLOG_LINTHRESH = 1.0
#: ``message`` of a chart row the surrogate answered from outside its training box (drawn with a cross).
OUTSIDE_MESSAGE = "outside the training box"
_COLORS = ("tab:blue", "tab:orange", "tab:green", "tab:red")


def _figure(size: tuple[float, float]) -> Figure:
    fig = Figure(figsize=size, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _title(fig: Figure, table: Any, what: str) -> None:
    rpm = table.speed * RPM_PER_RAD_S
    head = f"{table.name}\n" if table.name else ""
    source = str(table.source)
    if source.startswith("surrogate "):
        # The model's folder name, not its whole path: the path is in the command's output.
        source = "surrogate " + Path(source.split(" ", 1)[1].rstrip("/")).name
    fig.suptitle(
        f"{head}{what}\nL/D = {table.length_to_diameter:.3g}, ω = {table.speed:.4g} rad/s ({rpm:.0f} rpm), "
        f"from the {source}",
        fontsize="medium",
    )


def _curve(ax, table: Any, name: str, color: str, band: Mapping[str, np.ndarray] | None, text: str):
    s = table["sommerfeld"]
    y = table[name]
    ax.plot(s, y, "o-", ms=2.5, lw=1.2, color=color, label=text)
    outside = np.array([m == OUTSIDE_MESSAGE for m in table.message], dtype=bool)
    if outside.any():
        ax.plot(s[outside], y[outside], "x", ms=5, color="k", zorder=3)
    if band is not None and name in band:
        half = np.asarray(band[name], float)
        ax.fill_between(s, y - half, y + half, color=color, alpha=0.2, lw=0)


def _band_legend(ax, table: Any, band_label: str | None, *, below: bool = False) -> None:
    handles, labels = ax.get_legend_handles_labels()
    if any(m == OUTSIDE_MESSAGE for m in table.message):
        from matplotlib.lines import Line2D

        handles.append(Line2D([], [], marker="x", ls="", color="k"))
        labels.append("outside the training box")
    if band_label:
        from matplotlib.patches import Patch

        handles.append(Patch(color="0.6", alpha=0.35, lw=0))
        labels.append(band_label)
    # Outside the axes: the curves fill the whole S range.
    if below:
        ax.legend(handles, labels, fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=1, frameon=False)
    else:
        ax.legend(handles, labels, fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)


def _axis(ax, ylabel: str) -> None:
    ax.set_xscale("log")
    ax.set_xlabel("Sommerfeld number S = μ ω L R³ / (π W F²)")
    ax.set_ylabel(ylabel)
    ax.grid(True, which="both", alpha=0.3)


def chart_figures(
    table: Any,
    outdir: str | Path,
    *,
    band: Mapping[str, np.ndarray] | None = None,
    band_label: str | None = None,
) -> dict[str, Path]:
    """Save the four chart figures of ``table`` in ``outdir``; returns {file name: path}.

    ``band`` maps a column to the half-width of its error band (same unit as the column); ``band_label``
    names it in the legends (e.g. "surrogate test RMSE").
    """
    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    paths: dict[str, Path] = {}
    label_of_band = band_label if band else None

    fig = _figure((10.0, 4.0 if band is None and not any(table.message) else 5.2))
    a1, a2 = fig.subplots(1, 2)
    _curve(a1, table, "eccentricity_ratio", _COLORS[0], band, "ε")
    _axis(a1, label("eccentricity_ratio"))
    a1.set_ylim(bottom=0.0)
    _curve(a2, table, "attitude_angle_deg", _COLORS[1], band, "φ")
    _axis(a2, label("attitude_angle_deg"))
    for ax in (a1, a2):
        if label_of_band or OUTSIDE_MESSAGE in table.message:
            _band_legend(ax, table, label_of_band, below=True)
    _title(fig, table, "eccentricity and attitude against S")
    paths[CHART_FIGURES[0]] = _save(fig, out / CHART_FIGURES[0])

    for file, names, what in (
        (CHART_FIGURES[1], ("kxx_bar", "kxy_bar", "kyx_bar", "kyy_bar"), "stiffness K̄ = K F / W"),
        (CHART_FIGURES[2], ("cxx_bar", "cxy_bar", "cyx_bar", "cyy_bar"), "damping C̄ = C F ω / W"),
    ):
        fig = _figure((8.0, 4.6))
        ax = fig.subplots()
        for name, color in zip(names, _COLORS, strict=True):
            _curve(ax, table, name, color, band, display(name).symbol)
        _axis(ax, what + " (symmetric log)")
        ax.set_yscale("symlog", linthresh=SYMLOG_LINTHRESH)
        ax.axhline(0.0, color="0.5", lw=0.6)
        _band_legend(ax, table, label_of_band)
        _title(fig, table, what.split(" = ")[0] + " against S")
        paths[file] = _save(fig, out / file)

    fig = _figure((12.0, 3.8))
    axes = fig.subplots(1, 3)
    for ax, name, color in zip(axes, ("min_film_bar", "friction_group", "flow_group"), _COLORS, strict=False):
        _curve(ax, table, name, color, band, label(name))
        _axis(ax, label(name))
        values = table[name]
        if name == "friction_group" and np.any(np.isfinite(values) & (values > 0)):
            ax.set_yscale("log")
        if label_of_band and name in (band or {}):
            ax.legend(fontsize=7, loc="best")
    if np.all(np.isnan(table["friction_group"])):
        axes[1].text(0.5, 0.5, "not available from this source", ha="center", va="center", transform=axes[1].transAxes)
    if np.all(np.isnan(table["flow_group"])):
        axes[2].text(0.5, 0.5, "not available from this source", ha="center", va="center", transform=axes[2].transAxes)
    _title(fig, table, "minimum film, friction and side-flow groups against S")
    paths[CHART_FIGURES[3]] = _save(fig, out / CHART_FIGURES[3])
    return paths


def _save(fig: Figure, path: Path) -> Path:
    fig.savefig(path, dpi=DPI)
    return path
