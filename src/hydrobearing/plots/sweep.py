"""Figures of sweeps: the equilibrium locus inside the clearance profile, ε and φ, forces and the eight
coefficients against the swept parameter (speed, preload, wear depth). PNG files, matplotlib's Agg backend.

Positions are drawn in units of the nominal clearance F (x / F, y / F); the clearance profile is the curve
R_o(θ) − R_i, the farthest the rotor centre can move along each direction θ before it touches the bore
(exact for a circle, to O(F / R) for the other bores).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np

from ..dynamics.sweep_table import DAMPING_NAMES, STIFFNESS_NAMES, SweepTable
from ..geometry import Bearing
from .units import add_rpm_axis, display

_DPI = 120
_LABELS = {
    "kxx": "$K_{xx}$",
    "kxy": "$K_{xy}$",
    "kyx": "$K_{yx}$",
    "kyy": "$K_{yy}$",
    "cxx": "$C_{xx}$",
    "cxy": "$C_{xy}$",
    "cyx": "$C_{yx}$",
    "cyy": "$C_{yy}$",
}


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")  # files only; never opens a window
    import matplotlib.pyplot as plt

    return plt


def clearance_profile(bearing: Bearing, n: int = 721) -> tuple[np.ndarray, np.ndarray]:
    """(x / F, y / F) of the clearance profile R_o(θ, 0) − R_i, closed curve of ``n`` points."""
    theta = np.linspace(0.0, 2.0 * np.pi, n)
    gap = bearing.profile.surface(theta, 0.0) - bearing.rotor_radius
    c = bearing.clearance
    return gap * np.cos(theta) / c, gap * np.sin(theta) / c


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=_DPI)
    _pyplot().close(fig)
    return path


def _locus(ax, tables: Mapping[str, SweepTable], bearings: Mapping[str, Bearing], annotate: str) -> None:
    theta = np.linspace(0, 2 * np.pi, 361)
    ax.plot(np.cos(theta), np.sin(theta), color="0.75", lw=0.8, ls=":", label="nominal clearance circle")
    for (label, table), color in zip(tables.items(), _colors(), strict=False):
        px, py = clearance_profile(bearings[label])
        ax.plot(px, py, color=color, lw=0.8, alpha=0.6)
        c = table.clearance
        ax.plot(table["x"] / c, table["y"] / c, "o-", color=color, ms=3, lw=1.2, label=label)
        ok = np.flatnonzero(np.isfinite(table["x"]))
        # The first and last points are labelled with the swept value and its unit, so the direction shows.
        column = "speed" if annotate == "ω" else annotate
        shown = display(column)
        for i0, offset in ((ok[:1], (4, -10)), (ok[-1:], (4, 4))):
            if i0.size:
                i = int(i0[0])
                value = table[next(iter(table.columns))][i] * shown.scale
                ax.annotate(
                    f"{shown.text} = {value:g} {shown.unit}".rstrip(),
                    (table["x"][i] / c, table["y"][i] / c),
                    fontsize=7,
                    color=color,
                    xytext=offset,
                    textcoords="offset points",
                )
    ax.set_aspect("equal")
    ax.axhline(0, color="0.85", lw=0.5)
    ax.axvline(0, color="0.85", lw=0.5)
    ax.set_xlabel("x / F")
    ax.set_ylabel("y / F")
    ax.set_title("equilibrium locus in the clearance profile")
    ax.legend(fontsize=7, loc="upper right")


def _colors():
    return ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown")


def _vs(ax, tables: Mapping[str, SweepTable], x: str, y: str, ylabel: str, scale: float = 1.0, style: str = "o-"):
    for (label, table), color in zip(tables.items(), _colors(), strict=False):
        ax.plot(table[x], table[y] * scale, style, color=color, ms=3, lw=1.2, label=label)
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)


def _coefficients(tables: Mapping[str, SweepTable], x: str, xlabel: str, path: Path) -> Path:
    plt = _pyplot()
    fig, axes = plt.subplots(2, 4, figsize=(13, 5.6), sharex=True)
    for ax, name in zip(axes[0], STIFFNESS_NAMES, strict=True):
        _vs(ax, tables, x, name, f"{_LABELS[name]} (MN/m)", 1e-6)
    for ax, name in zip(axes[1], DAMPING_NAMES, strict=True):
        _vs(ax, tables, x, name, f"{_LABELS[name]} (kN·s/m)", 1e-3)
        ax.set_xlabel(xlabel)
    for ax in axes.ravel():
        ax.axhline(0, color="0.6", lw=0.6)
    if x == "speed":
        for ax in axes[0]:
            add_rpm_axis(ax)
    # One legend for all eight panels, below them: inside a panel it covers the data.
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.suptitle("stiffness (top, MN/m) and damping (bottom, kN·s/m) coefficients")
    fig.tight_layout(rect=(0, 0.06, 1, 1))
    fig.legend(handles, labels, loc="lower center", ncol=min(6, len(labels)), fontsize=8, frameon=False)
    fig.savefig(path, dpi=_DPI)
    _pyplot().close(fig)
    return path


def _eccentricity(tables: Mapping[str, SweepTable], x: str, xlabel: str, path: Path) -> Path:
    plt = _pyplot()
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(9, 3.6))
    _vs(a1, tables, x, "eccentricity_ratio", "eccentricity ratio ε = e / F")
    _vs(a2, tables, x, "attitude_angle_deg", "attitude angle φ (°)")
    for ax in (a1, a2):
        ax.set_xlabel(xlabel)
        if x == "speed":
            add_rpm_axis(ax)
    a1.legend(fontsize=7, loc="best")
    fig.suptitle("eccentricity ratio and attitude angle at equilibrium", fontsize="medium")
    return _save(fig, path)


def _forces(tables: Mapping[str, SweepTable], x: str, xlabel: str, path: Path) -> Path:
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(5.5, 3.8))
    for (label, table), color in zip(tables.items(), _colors(), strict=False):
        ax.plot(table[x], -table["force_radial"], "o-", color=color, ms=3, label=f"{label}: radial N (towards centre)")
        ax.plot(table[x], table["force_tangential"], "s--", color=color, ms=3, label=f"{label}: tangential T")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("film force component (N)")
    ax.axhline(0, color="0.6", lw=0.6)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=6, loc="best")
    return _save(fig, path)


def _midplane(theta_deg: np.ndarray, curves: Mapping[str, np.ndarray], title: str, path: Path) -> Path:
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.5, 3.8))
    cmap = plt.get_cmap("viridis")
    for k, (label, p) in enumerate(curves.items()):
        if p.size == theta_deg.size:
            ax.plot(theta_deg, p * 1e-6, color=cmap(k / max(1, len(curves) - 1)), lw=1.2, label=label)
    ax.set_xlabel("θ (deg, CCW from +x)")
    ax.set_ylabel("mid-plane pressure (MPa)")
    ax.set_title(title)
    ax.set_xlim(0, 360)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    return _save(fig, path)


def sweep_figures(table: SweepTable, bearing: Bearing, outdir: str | Path, prefix: str = "sweep") -> dict[str, Path]:
    """The figures of one speed sweep: ``<prefix>_locus.png``, ``<prefix>_eccentricity.png``,
    ``<prefix>_coefficients.png``, ``<prefix>_stability.png``. Returns {name: path}."""
    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    label = table.name or "case"
    tables = {label: table}
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(5, 5))
    _locus(ax, tables, {label: bearing}, "ω")
    paths = {"locus": _save(fig, out / f"{prefix}_locus.png")}
    paths["eccentricity"] = _eccentricity(tables, "speed", "speed ω (rad/s)", out / f"{prefix}_eccentricity.png")
    paths["coefficients"] = _coefficients(tables, "speed", "speed ω (rad/s)", out / f"{prefix}_coefficients.png")
    paths["stability"] = _stability(tables, out / f"{prefix}_stability.png")
    return paths


def _stability(tables: Mapping[str, SweepTable], path: Path) -> Path:
    plt = _pyplot()
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 3.8))
    for (label, table), color in zip(tables.items(), _colors(), strict=False):
        a1.plot(
            table["speed"],
            table["kxx_minus_kxy"] * 1e-6,
            "o-",
            color=color,
            ms=3,
            label=f"{label}: $K_{{xx}}-K_{{xy}}$",
        )
        a1.plot(
            table["speed"],
            table["kyy_minus_kyx"] * 1e-6,
            "s--",
            color=color,
            ms=3,
            label=f"{label}: $K_{{yy}}-K_{{yx}}$",
        )
        m = np.where(np.isfinite(table["critical_mass"]), table["critical_mass"], np.nan)
        a2.semilogy(table["speed"], m, "o-", color=color, ms=3, label=f"{label}: $m_{{crit}}$")
        a2.axhline(table.rotor_mass, color=color, lw=0.8, ls=":")
    a1.axhline(0, color="0.6", lw=0.6)
    a1.set_ylabel("direct − cross stiffness (MN/m)")
    a2.set_ylabel("critical mass per bearing (kg); dotted: W / g")
    for ax in (a1, a2):
        ax.set_xlabel("speed ω (rad/s)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=6)
    return _save(fig, path)


def parameter_study_figures(
    table: SweepTable,
    parameter: str,
    xlabel: str,
    bearing: Bearing,
    outdir: str | Path,
    *,
    prefix: str,
    midplane: tuple[np.ndarray, Mapping[str, np.ndarray]] | None = None,
) -> dict[str, Path]:
    """Figures of a sweep over a geometric ``parameter`` (a column of ``table``): locus (in ``bearing``'s
    profile, normally the last of the sweep), ε and φ, forces, coefficients and mid-plane pressures."""
    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    tables = {table.name or prefix: table}
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(5, 5))
    _locus(ax, tables, {k: bearing for k in tables}, parameter)
    paths = {f"{prefix}_locus": _save(fig, out / f"{prefix}_locus.png")}
    paths[f"{prefix}_eccentricity"] = _eccentricity(tables, parameter, xlabel, out / f"{prefix}_eccentricity.png")
    paths[f"{prefix}_forces"] = _forces(tables, parameter, xlabel, out / f"{prefix}_forces.png")
    paths[f"{prefix}_coefficients"] = _coefficients(tables, parameter, xlabel, out / f"{prefix}_coefficients.png")
    if midplane is not None:
        paths[f"{prefix}_midplane_pressure"] = _midplane(
            midplane[0], midplane[1], f"mid-plane pressure, {table.name}", out / f"{prefix}_midplane_pressure.png"
        )
    return paths


def comparison_figures(
    tables: Mapping[str, SweepTable],
    bearings: Mapping[str, Bearing],
    outdir: str | Path,
    *,
    prefix: str = "comparison",
    midplane: tuple[np.ndarray, Mapping[str, np.ndarray]] | None = None,
    midplane_speed: float | None = None,
) -> dict[str, Path]:
    """Figures comparing speed sweeps of several bores (one colour each)."""
    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(5.5, 5.5))
    _locus(ax, tables, bearings, "ω")
    paths = {f"{prefix}_locus": _save(fig, out / f"{prefix}_locus.png")}
    xl = "speed ω (rad/s)"
    paths[f"{prefix}_eccentricity"] = _eccentricity(tables, "speed", xl, out / f"{prefix}_eccentricity.png")
    paths[f"{prefix}_forces"] = _forces(tables, "speed", xl, out / f"{prefix}_forces.png")
    paths[f"{prefix}_coefficients"] = _coefficients(tables, "speed", xl, out / f"{prefix}_coefficients.png")
    paths[f"{prefix}_stability"] = _stability(tables, out / f"{prefix}_stability.png")
    if midplane is not None:
        paths[f"{prefix}_midplane_pressure"] = _midplane(
            midplane[0],
            midplane[1],
            "mid-plane pressure" + ("" if midplane_speed is None else f" at ω = {midplane_speed:g} rad/s"),
            out / f"{prefix}_midplane_pressure.png",
        )
    return paths
