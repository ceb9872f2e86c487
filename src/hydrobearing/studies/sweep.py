"""Parameter studies on top of one case: speed sweeps, the whirl threshold, and the seed paper's section 7.

:func:`speed_sweep` solves the equilibrium, K and C and Lund's stability at each speed of a case and returns
a :class:`SweepTable` (a dict of numpy columns; pandas is not needed). :func:`threshold_speed` interpolates
where the rotor mass per bearing W / g crosses the critical mass. :func:`paper_studies` reproduces the
paper's three studies (elliptical preload, wear depth, and the cylindrical / elliptical / worn comparison
against speed) as CSV files and figures, with the reference cases of docs/conventions.md.

Radial and tangential force components follow :class:`hydrobearing.reynolds.loads.FilmLoads`: radial along the line
of centres, positive from the stator centre towards the rotor centre (a film pushing the rotor back has a
negative radial component); tangential across it, positive in the direction of rotation.
"""

from __future__ import annotations

import csv
import dataclasses
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .._checks import check_choice, check_positive
from ..case import Case, CaseResult, load_case
from ..dynamics.coefficients import DEFAULT_AMPLITUDE, dynamic_coefficients
from ..dynamics.equilibrium import find_equilibrium
from ..dynamics.stability import GRAVITY
from ..dynamics.sweep_table import DAMPING_NAMES, SCALAR_COLUMNS, STIFFNESS_NAMES, SweepTable, csv_cell
from ..errors import HydrobearingError, InvalidParameterError
from ..geometry import Bearing, make_profile
from ..geometry.rotor import RotorState
from ..reynolds.cavitation import CAVITATION_MODELS, DEFAULT_CAVITATION
from ..reynolds.grid import Grid
from ..reynolds.loads import film_loads
from ..reynolds.options import COEFFICIENT_METHODS

#: The columns a sweep row takes from the case result's row (CaseResult.to_row).
_ROW_KEYS = tuple(k for k in SCALAR_COLUMNS if k not in ("speed", "stable", "converged")) + tuple(
    f"{n}{bar}" for bar in ("", "_bar") for n in (*STIFFNESS_NAMES, *DAMPING_NAMES)
)


def _as_case(case: Case | str | Path | Mapping[str, Any]) -> Case:
    case = case if isinstance(case, Case) else load_case(case)
    if case.load is None:
        raise InvalidParameterError("case must give [operation] load for a sweep (a fixed position has no equilibrium)")
    return case


def _solve_point(
    case: Case, initial: RotorState | None, method: str, amplitude: float
) -> tuple[dict[str, float], RotorState, Any]:
    """Equilibrium, K, C and stability of one case; returns the row, the equilibrium state (for a warm start; it
    carries the case's tilt) and the pressure solution."""
    eq = find_equilibrium(case.problem, case.speed, case.load, case.load_angle, initial=initial, tilt=case.tilt)
    if not eq.converged:
        raise HydrobearingError(f"equilibrium did not converge: {eq.message}")
    kc = dynamic_coefficients(eq.solution, method, amplitude=amplitude)
    full = CaseResult(case, eq.solution, film_loads(eq.solution), eq, kc).to_row()
    row = {"speed": case.speed, **{k: full[k] for k in _ROW_KEYS}, "converged": True}
    return row, eq.solution.state, eq.solution


def _sweep(
    cases: Sequence[Case], method: str | None, amplitude: float, rotor_mass: float | None, name: str
) -> tuple[SweepTable, list[Any]]:
    rows, messages, solutions = [], [], []
    previous: RotorState | None = None
    for case in cases:
        m = method or case.options.coefficients
        try:
            row, previous, sol = _solve_point(case, previous, m, amplitude)
            messages.append("")
        except HydrobearingError as exc:
            # One point the film cannot carry (or that touches) must not lose the rest of the sweep; the
            # row is NaN and says why. The next point starts cold.
            row, previous, sol = {"speed": case.speed, "converged": False}, None, None
            messages.append(str(exc))
        rows.append(row)
        solutions.append(sol)
    keys = list(SCALAR_COLUMNS)
    keys += [*STIFFNESS_NAMES, *DAMPING_NAMES]
    keys += [f"{n}_bar" for n in (*STIFFNESS_NAMES, *DAMPING_NAMES)]
    columns: dict[str, np.ndarray] = {}
    for k in keys:
        if k == "converged":
            columns[k] = np.array([bool(r.get(k, False)) for r in rows])
        elif k in ("pressure_solves", "factorizations"):
            columns[k] = np.array([int(r.get(k, 0)) for r in rows])
        elif k != "stable":
            columns[k] = np.array([float(r.get(k, math.nan)) for r in rows])
    w = cases[0].load
    mass = w / GRAVITY if rotor_mass is None else check_positive("rotor_mass", rotor_mass, unit="kg")
    # NaN rows (failed points) are neither stable nor unstable: report them as not stable.
    columns["stable"] = np.where(np.isnan(columns["critical_mass"]), False, mass < columns["critical_mass"])
    columns = {k: columns[k] for k in keys}
    table = SweepTable(columns, tuple(messages), float(w), cases[0].bearing.clearance, float(mass), name)
    return table, solutions


def speed_sweep(
    case: Case | str | Path | Mapping[str, Any],
    speeds: Sequence[float] | np.ndarray,
    *,
    method: str | None = None,
    amplitude: float = DEFAULT_AMPLITUDE,
    rotor_mass: float | None = None,
) -> SweepTable:
    """Equilibrium, K, C and stability of a loaded case at each of ``speeds`` (rad/s).

    Parameters
    ----------
    case : a :class:`~hydrobearing.case.Case`, a TOML path or a dict with ``[operation] load``; its speed is
        replaced by each of ``speeds``.
    speeds : (n,) rad/s, > 0. Each point starts Newton from the previous equilibrium (a warm start).
    method : ``"perturbation"`` or ``"least-squares"`` (default: the case's ``[model] coefficients``).
    amplitude : least-squares amplitude, fraction of the clearance.
    rotor_mass : rotor mass per bearing for the ``stable`` column, kg (default W / g).

    Returns
    -------
    SweepTable
        Points the film cannot carry are NaN rows with the reason in ``message``; nothing is raised for them.
    """
    base = _as_case(case)
    if method is not None:
        check_choice("method", method, COEFFICIENT_METHODS)
    speeds = np.atleast_1d(np.asarray(speeds, float))
    if speeds.size == 0:
        raise InvalidParameterError("speeds must hold at least one speed; got none")
    for s in speeds:
        check_positive("speeds", s, unit="rad/s")
    cases = [dataclasses.replace(base, speed=float(s)) for s in speeds]
    return _sweep(cases, method, amplitude, rotor_mass, base.name)[0]


def threshold_speed(table: SweepTable, rotor_mass: float | None = None) -> float | None:
    """First speed (rad/s) of the sweep at which the rotor turns unstable (Lund's criterion, m = m_crit(ω)).

    The crossing of 1 / m_crit(ω) with 1 / m (``rotor_mass`` per bearing, default the table's W / g) is
    interpolated linearly between the bracketing speeds; 1 / m_crit is 0 where no whirl exists, so the
    interpolation is well defined there too. Returns None if the rotor does not go from stable to unstable
    within the sweep (stable throughout, unstable from the first speed, or no two neighbouring valid points).
    """
    mass = table.rotor_mass if rotor_mass is None else check_positive("rotor_mass", rotor_mass, unit="kg")
    speed = table["speed"]
    with np.errstate(divide="ignore"):
        g = 1.0 / table["critical_mass"] - 1.0 / mass  # < 0 stable, > 0 unstable
    for i in range(len(speed) - 1):
        a, b = g[i], g[i + 1]
        if np.isfinite(a) and np.isfinite(b) and a < 0.0 <= b:
            return float(speed[i] + (speed[i + 1] - speed[i]) * (-a) / (b - a))
    return None


# --------------------------------------------------------------------------------------------- paper studies

#: The seed paper's section 7 cases (docs/conventions.md, "Reference cases"), SI.
PAPER_BASE = {"stator_radius": 0.015, "clearance": 9e-5, "length": 0.02}
ELLIPTICAL_OPERATION = {"load": 100.0, "viscosity": 0.05449, "speed": 261.8}
WORN_OPERATION = {"load": 18.9, "viscosity": 0.1044, "speed": 104.72}
WEAR_ANGLE_DEG = 10.0
PRELOADS = tuple(np.round(np.linspace(0.0, 0.8, 9), 10))
WEAR_DEPTHS = tuple(np.round(np.linspace(0.0, 50e-6, 11), 12))
COMPARISON_SPEEDS = tuple(np.linspace(50.0, 550.0, 21))
#: Speed at which the comparison's mid-plane pressures are drawn (the paper's elliptical case speed).
COMPARISON_PRESSURE_SPEED = 261.8


def paper_case(
    geometry: str = "cylindrical",
    *,
    preload: float = 0.0,
    wear_depth: float = 0.0,
    wear_angle_deg: float = WEAR_ANGLE_DEG,
    load: float = 100.0,
    viscosity: float = 0.05449,
    speed: float = 261.8,
    grid: tuple[int, int] | None = None,
    cavitation: str = DEFAULT_CAVITATION,
    coefficients: str = "perturbation",
) -> Case:
    """A case on the paper's bore (R_o = 0.015 m, F = 90 µm, L = 0.02 m); defaults: the comparison case."""
    data: dict[str, Any] = {
        "bearing": {
            "geometry": geometry,
            **PAPER_BASE,
            "preload": preload,
            "wear_depth": wear_depth,
            "wear_angle_deg": wear_angle_deg,
        },
        "fluid": {"viscosity": viscosity},
        "operation": {"speed": speed, "load": load},
        "model": {"cavitation": cavitation, "coefficients": coefficients},
    }
    if grid is not None:
        data["grid"] = {"n_theta": grid[0], "n_z": grid[1]}
    return load_case(data)


def _with_profile(case: Case, **profile: Any) -> Case:
    b = case.bearing
    shape = make_profile(radius=b.stator_radius, clearance=b.clearance, **profile)
    bearing = Bearing(shape, b.length, b.grooves)
    grid = Grid(case.grid.n_theta, case.grid.n_z, b.length)
    return dataclasses.replace(case, problem=case.problem.on_grid(grid, bearing))


def _midplane(solution: Any) -> np.ndarray:
    if solution is None:
        return np.full(0, np.nan)
    p = solution.pressure
    return np.asarray(p[:, p.shape[1] // 2])


def _write_columns(path: Path, columns: Mapping[str, np.ndarray]) -> Path:
    names = list(columns)
    with path.open("w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(names)
        for row in zip(*(columns[k] for k in names), strict=True):
            writer.writerow([csv_cell(v) for v in row])
    return path


def paper_studies(
    outdir: str | Path,
    *,
    grid: tuple[int, int] | None = None,
    cavitation: str = DEFAULT_CAVITATION,
    method: str = "perturbation",
    figures: bool = True,
) -> dict[str, Path]:
    """The seed paper's section 7 in one call: CSV tables and PNG figures under ``outdir``.

    1. ``preload``: elliptical bore, m = 0 … 0.8 (:data:`PRELOADS`), the paper's elliptical case
       (W = 100 N, μ = 0.05449 Pa·s, ω = 261.8 rad/s).
    2. ``wear``: worn bore, d0 = 0 … 50 µm (:data:`WEAR_DEPTHS`) at γ = 10°, the paper's worn case
       (W = 18.9 N, μ = 0.1044 Pa·s, ω = 104.72 rad/s, F = 90 µm — the paper's printed 9 µm is a typo).
    3. ``comparison``: cylindrical, elliptical (m = 0.4) and worn (d0 = 50 µm, γ = 10°) bores against speed,
       50 … 550 rad/s, W = 100 N, μ = 0.05449 Pa·s.

    Each study writes ``<study>.csv`` (one row per point, the :class:`SweepTable` columns plus the study's
    parameter) and a mid-plane pressure table ``<study>_midplane_pressure.csv``; with ``figures`` also the
    PNGs of :mod:`hydrobearing.plots.sweep`. Returns {file name: path} of everything written.
    """
    check_choice("cavitation", cavitation, CAVITATION_MODELS)
    check_choice("method", method, COEFFICIENT_METHODS)
    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    written: dict[str, Path] = {}
    common = {"grid": grid, "cavitation": cavitation, "coefficients": method}

    # 1. preload sweep
    ell = paper_case("elliptical", **ELLIPTICAL_OPERATION, **common)
    preload_cases = [_with_profile(ell, geometry="elliptical", preload=m) for m in PRELOADS]
    preload, sols = _sweep(preload_cases, method, DEFAULT_AMPLITUDE, None, "elliptical preload")
    preload = preload.with_column("preload", PRELOADS)
    written["preload"] = preload.to_csv(out / "preload.csv")
    mid_preload = {f"m={m:g}": _midplane(s) for m, s in zip(PRELOADS, sols, strict=True)}

    # 2. wear sweep
    worn = paper_case("worn", wear_angle_deg=WEAR_ANGLE_DEG, **WORN_OPERATION, **common)
    wear_cases = [
        _with_profile(worn, geometry="worn", wear_depth=d, wear_angle=math.radians(WEAR_ANGLE_DEG)) for d in WEAR_DEPTHS
    ]
    wear, sols = _sweep(wear_cases, method, DEFAULT_AMPLITUDE, None, "worn bore, gamma = 10 deg")
    wear = wear.with_column("wear_depth", WEAR_DEPTHS)
    written["wear"] = wear.to_csv(out / "wear.csv")
    mid_wear = {f"d0={d * 1e6:g}um": _midplane(s) for d, s in zip(WEAR_DEPTHS, sols, strict=True)}

    # 3. comparison against speed
    bores = {
        "cylindrical": paper_case("cylindrical", **common),
        "elliptical": paper_case("elliptical", preload=0.4, **common),
        "worn": paper_case("worn", wear_depth=50e-6, wear_angle_deg=WEAR_ANGLE_DEG, **common),
    }
    comparison: dict[str, SweepTable] = {}
    mid_comparison: dict[str, np.ndarray] = {}
    for label, case in bores.items():
        comparison[label] = speed_sweep(case, COMPARISON_SPEEDS, method=method)
        written[f"comparison_{label}"] = comparison[label].to_csv(out / f"comparison_{label}.csv")
        at = dataclasses.replace(case, speed=COMPARISON_PRESSURE_SPEED)
        try:
            mid_comparison[label] = _midplane(_solve_point(at, None, method, DEFAULT_AMPLITUDE)[2])
        except HydrobearingError:
            mid_comparison[label] = _midplane(None)

    theta_deg = np.degrees(np.asarray(ell.grid.theta))
    for key, mids in (
        ("preload_midplane_pressure", mid_preload),
        ("wear_midplane_pressure", mid_wear),
        ("comparison_midplane_pressure", mid_comparison),
    ):
        cols = {"theta_deg": theta_deg}
        cols.update({k: (v if v.size else np.full(theta_deg.shape, np.nan)) for k, v in mids.items()})
        written[key] = _write_columns(out / f"{key}.csv", cols)

    if figures:
        from ..plots import sweep as sweep_plots

        written.update(
            sweep_plots.parameter_study_figures(
                preload,
                "preload",
                "preload m",
                preload_cases[-1].bearing,
                out,
                prefix="preload",
                midplane=(theta_deg, mid_preload),
            )
        )
        written.update(
            sweep_plots.parameter_study_figures(
                wear.with_column("wear_depth_um", np.array(WEAR_DEPTHS) * 1e6),
                "wear_depth_um",
                "wear depth d0 (µm)",
                wear_cases[-1].bearing,
                out,
                prefix="wear",
                midplane=(theta_deg, mid_wear),
            )
        )
        written.update(
            sweep_plots.comparison_figures(
                comparison,
                {k: c.bearing for k, c in bores.items()},
                out,
                prefix="comparison",
                midplane=(theta_deg, mid_comparison),
                midplane_speed=COMPARISON_PRESSURE_SPEED,
            )
        )
    return {p.name: p for p in written.values()}
