"""Figures of one pressure solution: the field over (θ, z), p(θ) and h(θ) at mid-length, the outlines.

Every function takes a :class:`~hydrobearing.case.CaseResult` or a
:class:`~hydrobearing.reynolds.pressure.PressureSolution` and a path, saves a PNG there (parent folders are
created) and returns the path as a :class:`~pathlib.Path`. Figures are built on a bare
:class:`matplotlib.figure.Figure` with the Agg canvas, so nothing touches pyplot's global state or needs
a display. Angles are shown in degrees (θ counter-clockwise from +x, docs/conventions.md), pressures in MPa,
films in µm, z in mm.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ..errors import InvalidParameterError
from ..geometry.rotor import rotor_surface
from ..reynolds.pressure import PressureSolution

#: Resolution of the saved figures, dots per inch.
DPI = 120
#: In the outline figure the nominal clearance is drawn as this fraction of the rotor radius, so that a
#: clearance of a thousandth of the radius, its preload lobes and its wear become visible.
OUTLINE_CLEARANCE_FRACTION = 0.2
#: Angular samples of the outline curves (the surfaces are analytic: no grid needed).
OUTLINE_SAMPLES = 1441

#: File names written by :func:`save_field_figures`, in order.
FIELD_FIGURES = (
    "pressure_map.png",
    "pressure_surface.png",
    "midplane_pressure.png",
    "film_thickness.png",
    "outlines.png",
)


def _unpack(result: Any) -> tuple[PressureSolution, str]:
    """The pressure solution inside ``result`` and a title (the case name when there is one)."""
    solution = getattr(result, "solution", result)
    if not isinstance(solution, PressureSolution):
        raise InvalidParameterError(f"result must be a CaseResult or a PressureSolution; got {type(result).__name__}")
    case = getattr(result, "case", None)
    name = getattr(case, "name", "") if case is not None else ""
    return solution, name


def _figure(size: tuple[float, float] = (7.0, 4.5)) -> Figure:
    fig = Figure(figsize=size, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _save(fig: Figure, path: str | Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=DPI)
    return path


def _title(fig: Figure, what: str, name: str) -> None:
    # The case name goes on its own line: names of the shipped examples are longer than a figure is wide.
    fig.suptitle(f"{name}\n{what}" if name else what, fontsize="medium")


def _midplane(field: np.ndarray, z: np.ndarray) -> np.ndarray:
    """``field`` (n_theta, n_z) linearly interpolated to z = L/2 (an even n_z has no node there)."""
    half = 0.5 * z[-1]
    i = int(np.clip(np.searchsorted(z, half) - 1, 0, z.size - 2))
    s = (half - z[i]) / (z[i + 1] - z[i])
    return (1.0 - s) * field[:, i] + s * field[:, i + 1]


def _closed(theta: np.ndarray, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Append θ = 360° (periodic) so that curves and maps span the whole turn."""
    return np.append(np.degrees(theta), 360.0), np.concatenate([values, values[:1]], axis=0)


def pressure_map(result: Any, path: str | Path) -> Path:
    """Filled contour map of the pressure p(θ, z), MPa, with the largest pressure marked."""
    sol, name = _unpack(result)
    theta_deg, p = _closed(sol.theta, sol.pressure / 1e6)
    z_mm = sol.z * 1e3
    fig = _figure()
    ax = fig.add_subplot()
    levels = np.linspace(p.min(), p.max(), 31) if p.max() > p.min() else 31
    cs = ax.contourf(theta_deg, z_mm, p.T, levels=levels, cmap="viridis")
    fig.colorbar(cs, ax=ax, label="pressure p (MPa)")
    j, i = np.unravel_index(int(np.argmax(sol.pressure)), sol.pressure.shape)
    ax.plot(np.degrees(sol.theta[j]), z_mm[i], "r+", markersize=12, label=f"p_max = {sol.pressure[j, i] / 1e6:.4g} MPa")
    ax.set_xlabel("θ (deg, counter-clockwise from +x)")
    ax.set_ylabel("z (mm)")
    ax.set_xlim(0.0, 360.0)
    ax.set_xticks(np.arange(0, 361, 45))
    ax.legend(loc="upper right", fontsize="small")
    _title(fig, "pressure field", name)
    return _save(fig, path)


def pressure_surface(result: Any, path: str | Path) -> Path:
    """3-D surface of the pressure p(θ, z), MPa."""
    sol, name = _unpack(result)
    theta_deg, p = _closed(sol.theta, sol.pressure / 1e6)
    t, z = np.meshgrid(theta_deg, sol.z * 1e3, indexing="ij")
    fig = _figure((7.0, 5.5))
    ax = fig.add_subplot(projection="3d")
    ax.plot_surface(t, z, p, cmap="viridis", linewidth=0, antialiased=True, rstride=1, cstride=1)
    ax.set_xlabel("θ (deg)")
    ax.set_ylabel("z (mm)")
    ax.set_zlabel("p (MPa)")
    ax.set_xticks(np.arange(0, 361, 90))
    ax.view_init(elev=30.0, azim=-60.0)
    _title(fig, "pressure surface", name)
    return _save(fig, path)


def midplane_pressure(result: Any, path: str | Path) -> Path:
    """Pressure at mid-length p(θ, L/2), MPa; where the cavitation model clips the linear solution (Gumbel) also
    the unclipped solution."""
    sol, name = _unpack(result)
    theta_deg, p = _closed(sol.theta, _midplane(sol.pressure, sol.z) / 1e6)
    fig = _figure()
    ax = fig.add_subplot()
    ax.plot(theta_deg, p, "C0-", label=f"p ({sol.options.cavitation} cavitation)")
    if sol.problem.cavitation_model.clips_solution:
        _, raw = _closed(sol.theta, _midplane(sol.raw_pressure, sol.z) / 1e6)
        ax.plot(theta_deg, raw, "C0:", label="linear solution before clipping")
    ax.axhline(sol.options.p_cav / 1e6, color="0.5", linewidth=0.8, label="p_cav")
    ax.set_xlabel("θ (deg, counter-clockwise from +x)")
    ax.set_ylabel("p at z = L/2 (MPa)")
    ax.set_xlim(0.0, 360.0)
    ax.set_xticks(np.arange(0, 361, 45))
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small")
    _title(fig, "mid-plane pressure", name)
    return _save(fig, path)


def film_thickness_profile(result: Any, path: str | Path) -> Path:
    """Film thickness h(θ), µm, at mid-length and, when it varies along z (tilt, taper), at both ends."""
    sol, name = _unpack(result)
    h = sol.film_thickness
    fig = _figure()
    ax = fig.add_subplot()
    theta_deg, mid = _closed(sol.theta, _midplane(h, sol.z) * 1e6)
    ax.plot(theta_deg, mid, "C1-", label="z = L/2")
    if np.ptp(h, axis=1).max() > 1e-9 * h.max():
        for i, style, label in ((0, "C2--", "z = 0"), (-1, "C3-.", "z = L")):
            ax.plot(*_closed(sol.theta, h[:, i] * 1e6), style, label=label)
    ax.axhline(sol.bearing.clearance * 1e6, color="0.5", linewidth=0.8, label="nominal clearance F")
    j, i = np.unravel_index(int(np.argmin(h)), h.shape)
    ax.plot(np.degrees(sol.theta[j]), h[j, i] * 1e6, "kv", label=f"h_min = {h[j, i] * 1e6:.4g} µm")
    ax.set_xlabel("θ (deg, counter-clockwise from +x)")
    ax.set_ylabel("film thickness h (µm)")
    ax.set_xlim(0.0, 360.0)
    ax.set_ylim(bottom=0.0)
    ax.set_xticks(np.arange(0, 361, 45))
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small")
    _title(fig, "film thickness", name)
    return _save(fig, path)


def outline_radii(result: Any, samples: int = OUTLINE_SAMPLES) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Display radii of the bore and rotor outlines at mid-length, deviations exaggerated.

    A radius r is drawn at ρ = 1 + k (r − R_i) / R_i with k = OUTLINE_CLEARANCE_FRACTION · R_i / F: the rotor
    radius maps to 1 and the nominal clearance F to a ring OUTLINE_CLEARANCE_FRACTION wide, so an elliptical
    preload or a wear scar of a few micrometres shows. Positions (the rotor centre) scale by the same k / R_i.

    Returns
    -------
    theta : ndarray, (samples,), rad, over [0, 2π]
    bore, rotor : ndarray, (samples,), display radii of the stator surface and of the rotor surface
    """
    sol, _ = _unpack(result)
    bearing = sol.bearing
    radius, length = bearing.rotor_radius, bearing.length
    scale = OUTLINE_CLEARANCE_FRACTION / bearing.clearance
    theta = np.linspace(0.0, 2.0 * math.pi, samples)
    z_mid = np.full_like(theta, 0.5 * length)
    bore = 1.0 + scale * (bearing.profile.surface(theta, z_mid) - radius)
    rotor = 1.0 + scale * (rotor_surface(theta, z_mid, sol.position, radius, length) - radius)
    return theta, bore, rotor


def bearing_outlines(result: Any, path: str | Path) -> Path:
    """Bore and rotor outlines at mid-length, radial deviations exaggerated (see :func:`outline_radii`); the
    rotor centre is drawn at the same scale, grooves on the bore, the direction of rotation as an arrow."""
    sol, name = _unpack(result)
    bearing, position = sol.bearing, sol.position
    radius, clearance, length = bearing.rotor_radius, bearing.clearance, bearing.length
    scale = OUTLINE_CLEARANCE_FRACTION / clearance  # display units per metre of deviation
    theta, bore, rotor = outline_radii(sol)
    nominal = 1.0 + scale * (bearing.stator_radius - radius)
    c, s = np.cos(theta), np.sin(theta)

    fig = _figure((6.0, 6.0))
    ax = fig.add_subplot()
    ax.plot(nominal * c, nominal * s, color="0.6", linewidth=0.8, linestyle=":", label="nominal bore")
    ax.plot(bore * c, bore * s, "k-", linewidth=1.5, label="bore")
    ax.fill(rotor * c, rotor * s, color="C0", alpha=0.25)
    ax.plot(rotor * c, rotor * s, "C0-", linewidth=1.2, label="rotor")
    for k, groove in enumerate(bearing.grooves):
        arc = np.linspace(groove.angle - 0.5 * groove.width, groove.angle + 0.5 * groove.width, 60)
        r_arc = 1.0 + scale * (bearing.profile.surface(arc, np.full_like(arc, 0.5 * length)) - radius)
        ax.plot(r_arc * np.cos(arc), r_arc * np.sin(arc), "C3-", linewidth=4, label="groove" if k == 0 else None)
    ax.plot(0.0, 0.0, "k+", markersize=10)
    ax.plot(scale * position.x, scale * position.y, "C0o", markersize=4, label="rotor centre")
    # Direction of rotation (counter-clockwise, docs/conventions.md).
    ax.annotate(
        "",
        xy=(0.45 * math.cos(0.9), 0.45 * math.sin(0.9)),
        xytext=(0.45 * math.cos(0.3), 0.45 * math.sin(0.3)),
        arrowprops={"arrowstyle": "->", "connectionstyle": "arc3,rad=0.25", "color": "C0"},
    )
    ax.text(0.5 * math.cos(0.6), 0.5 * math.sin(0.6), "ω", color="C0")
    ax.set_aspect("equal")
    lim = 1.05 * max(bore.max(), rotor.max())
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_xlabel("x / R_i (deviations exaggerated)")
    ax.set_ylabel("y / R_i (deviations exaggerated)")
    ax.legend(loc="lower left", fontsize="small")
    eps = position.eccentricity / clearance
    _title(fig, f"outlines at z = L/2, radial deviations × {scale * radius:.3g}, ε = {eps:.3f}", name)
    return _save(fig, path)


def save_field_figures(result: Any, directory: str | Path) -> list[Path]:
    """Save the five field figures (names in :data:`FIELD_FIGURES`) in ``directory``; return their paths."""
    directory = Path(directory)
    makers = (pressure_map, pressure_surface, midplane_pressure, film_thickness_profile, bearing_outlines)
    return [make(result, directory / file) for make, file in zip(makers, FIELD_FIGURES, strict=True)]
