"""Cases: a TOML file or a dict → validated :class:`Case` → :func:`run_case` → a JSON-ready dict.

Tables and keys (SI units; angles in degrees where the key says ``_deg``)::

    [bearing]    geometry = "cylindrical" | "elliptical" | "worn", stator_radius, clearance, length,
                 preload, wear_depth, wear_angle_deg, grooves = [{angle_deg, width_deg, pressure, axial_fraction}, ...]
                 (a non-zero wear_depth adds wear to any geometry)
    [fluid]      viscosity, density
    [operation]  speed (rad/s), and either position = [x, y] (m) or load (N) + load_angle_deg (default −90,
                 downward); optional tilt = [dx/dz, dy/dz] (misalignment)
    [grid]       n_theta, n_z
    [model]      film, cavitation, p_in, p_out, p_cav, coefficients, tolerance, max_iterations

Unknown tables or keys and out-of-range values are refused before any solve.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ._checks import check_finite, check_keys
from .dynamics.coefficients import DynamicCoefficients, dynamic_coefficients
from .dynamics.equilibrium import EquilibriumResult, find_equilibrium
from .dynamics.stability import GRAVITY, kxx_minus_kxy, lund_stability
from .errors import InvalidParameterError
from .fileio import toml
from .geometry import Bearing, Groove, RotorState, make_profile
from .names import COEFFICIENTS, INPUTS, OUTPUTS
from .reynolds.cavitation import CAVITATION_MODELS, DEFAULT_CAVITATION
from .reynolds.fluid import Fluid
from .reynolds.grid import Grid
from .reynolds.loads import FilmLoads, film_loads
from .reynolds.options import ModelOptions
from .reynolds.pressure import PressureSolution, solve_pressure
from .reynolds.problem import FilmProblem
from .runtime.memory import check_grid

#: Dimensionless coefficient columns, K̄ then C̄, in the order of COEFFICIENTS.
BARS = tuple(f"{n}_bar" for n in COEFFICIENTS)

#: Default grid (θ × z) per cavitation model: each strategy's ``default_grid`` (:mod:`hydrobearing.reynolds.cavitation`
#: gives the grid study behind it).
DEFAULT_GRIDS = {name: model.default_grid for name, model in CAVITATION_MODELS.items()}
DEFAULT_N_THETA, DEFAULT_N_Z = DEFAULT_GRIDS[DEFAULT_CAVITATION]

_KEYS = {
    "bearing": {
        "geometry",
        "stator_radius",
        "clearance",
        "length",
        "preload",
        "wear_depth",
        "wear_angle_deg",
        "grooves",
    },
    "fluid": {"viscosity", "density"},
    "operation": {"speed", "position", "load", "load_angle_deg", "tilt"},
    "grid": {"n_theta", "n_z"},
    "model": {"film", "cavitation", "p_in", "p_out", "p_cav", "coefficients", "tolerance", "max_iterations"},
    "name": None,
    "description": None,
}
_GROOVE_KEYS = {"angle_deg", "width_deg", "pressure", "axial_fraction"}


@dataclass(frozen=True)
class Case:
    """A validated case: the film problem and the operating point. Exactly one of ``position`` and ``load`` is set.

    problem : bearing, fluid, grid and model (built once for the case); speed : ω, rad/s; position : the rotor
    state when it is given (tilt included); load : N, at ``load_angle`` (rad, CCW from +x; −π/2 = down);
    tilt : (dx/dz, dy/dz) of the rotor, held through the equilibrium.
    """

    problem: FilmProblem
    speed: float
    position: RotorState | None = None
    load: float | None = None
    load_angle: float = -math.pi / 2
    tilt: tuple[float, float] = (0.0, 0.0)
    name: str = ""

    @property
    def bearing(self) -> Bearing:
        return self.problem.bearing

    @property
    def fluid(self) -> Fluid:
        return self.problem.fluid

    @property
    def grid(self) -> Grid:
        return self.problem.grid

    @property
    def options(self) -> ModelOptions:
        return self.problem.options


def _table(data: Mapping[str, Any], name: str, required: bool = True) -> dict:
    return toml.table(data, name, _KEYS[name], required=required, where="case")


def _require(table: dict, where: str, key: str) -> Any:
    if key not in table:
        raise InvalidParameterError(f"[{where}] {key} is required")
    return table[key]


def _number(table: dict, key: str, default: Any = None) -> float:
    """The input ``key`` of ``table`` checked against its range in the table of names (required when
    ``default`` is None)."""
    value = table[key] if key in table else default
    if value is None:
        raise InvalidParameterError(f"[{INPUTS[key].table}] {key} is required")
    return INPUTS[key].check(value)


def _pair(value: Any, name: str) -> tuple[float, float]:
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise InvalidParameterError(f"{name} must be a pair [x, y]; got {value!r}")
    return check_finite(f"{name}[0]", value[0]), check_finite(f"{name}[1]", value[1])


def load_case(source: str | Path | Mapping[str, Any]) -> Case:
    """Parse and validate a case from a TOML path or a dict (see the module docstring)."""
    if isinstance(source, Mapping):
        return _build_case(dict(source))
    with toml.in_file(source):
        return _build_case(toml.read_toml(source, "case file"))


def _build_case(data: dict[str, Any]) -> Case:
    check_keys("case", data, _KEYS)
    b = _table(data, "bearing")
    radius = _number(b, "stator_radius")
    clearance = _number(b, "clearance")
    profile = make_profile(
        b.get("geometry", "cylindrical"),
        radius,
        clearance,
        preload=_number(b, "preload", 0.0),
        wear_depth=_number(b, "wear_depth", 0.0),
        wear_angle=math.radians(_number(b, "wear_angle_deg", 0.0)),
    )
    grooves = []
    groove_tables = b.get("grooves", [])
    if not isinstance(groove_tables, (list, tuple)):
        raise InvalidParameterError(
            f"[bearing] grooves must be a list of tables [{{angle_deg, width_deg, pressure, axial_fraction}}, ...]; "
            f"got {groove_tables!r}"
        )
    for k, g in enumerate(groove_tables):
        if not isinstance(g, Mapping):
            raise InvalidParameterError(
                f"grooves[{k}] must be a table {{angle_deg, width_deg, pressure, axial_fraction}}"
            )
        check_keys(f"grooves[{k}]", g, _GROOVE_KEYS)
        grooves.append(
            Groove(
                math.radians(check_finite(f"grooves[{k}].angle_deg", _require(g, "grooves", "angle_deg"))),
                math.radians(check_finite(f"grooves[{k}].width_deg", _require(g, "grooves", "width_deg"))),
                g.get("pressure", 0.0),
                g.get("axial_fraction", 1.0),
            )
        )
    bearing = Bearing(profile, _number(b, "length"), tuple(grooves))

    f = _table(data, "fluid")
    fluid = Fluid(_number(f, "viscosity"), _number(f, "density", 870.0))
    options = ModelOptions(**_table(data, "model", required=False))
    gtab = _table(data, "grid", required=False)
    n_theta, n_z = options.cavitation_model.default_grid
    grid = Grid(gtab.get("n_theta", n_theta), gtab.get("n_z", n_z), bearing.length)
    check_grid(grid.n_theta, grid.n_z)
    if options.p_in < options.p_cav or options.p_out < options.p_cav:
        raise InvalidParameterError(
            f"p_in and p_out must be >= p_cav ({options.p_cav:g} Pa); got {options.p_in:g}, {options.p_out:g}"
        )

    for k, g in enumerate(grooves):
        if g.pressure < options.p_cav:
            raise InvalidParameterError(
                f"grooves[{k}].pressure must be >= p_cav ({options.p_cav:g} Pa); got {g.pressure:g} Pa"
            )

    op = _table(data, "operation")
    speed = _number(op, "speed")
    tilt = _pair(op.get("tilt", [0.0, 0.0]), "tilt")
    has_pos, has_load = "position" in op, "load" in op
    if has_pos == has_load:
        raise InvalidParameterError("[operation] must give exactly one of position = [x, y] and load")
    position = load = None
    if has_pos:
        x, y = _pair(op["position"], "position")
        position = RotorState(x, y, *tilt)
    else:
        load = _number(op, "load")
    load_angle = math.radians(_number(op, "load_angle_deg", -90.0))
    _check_scales(bearing, fluid, grid, speed)
    problem = FilmProblem(bearing, fluid, grid, options)
    return Case(problem, speed, position, load, load_angle, tilt, str(data.get("name", "")))


@dataclass(frozen=True, eq=False)
class CaseResult:
    """Everything a case produced. ``to_dict`` gives the stable JSON names."""

    case: Case
    solution: PressureSolution
    loads: FilmLoads
    equilibrium: EquilibriumResult | None = None
    coefficients: DynamicCoefficients | None = None

    @property
    def pressure(self) -> np.ndarray:
        return self.solution.pressure

    @property
    def theta(self) -> np.ndarray:
        return self.solution.grid.theta

    @property
    def z(self) -> np.ndarray:
        return self.solution.grid.z

    def to_dict(self) -> dict:
        case, bearing = self.case, self.case.bearing
        pos = self.solution.position
        e = math.hypot(pos.x, pos.y)
        d: dict[str, Any] = {"name": case.name}
        d["position"] = [pos.x, pos.y]
        d["eccentricity_ratio"] = e / bearing.clearance
        d.update(self.loads.to_dict())
        d["cavitation_iterations"] = self.solution.iterations
        if self.equilibrium is None:
            d["pressure_solves"] = 1
            d["factorizations"] = self.solution.factorizations
        d["converged"] = bool(self.solution.converged)
        d["message"] = self.solution.message
        if self.equilibrium is not None and not self.equilibrium.converged:
            # No K, C or stability verdict at a point that is not an equilibrium: they would look like a result.
            d.update(self.equilibrium.to_dict())
            d["load"] = case.load
            d["message"] = not_converged_message(self.equilibrium)
            d["pressure_solves"] = self.equilibrium.pressure_solves
            d["factorizations"] = self.equilibrium.factorizations
            d["linear_solves"] = self.equilibrium.linear_solves
        elif self.equilibrium is not None:
            eq, kc = self.equilibrium, self.coefficients
            w, speed, c = case.load, case.speed, bearing.clearance
            d.update(eq.to_dict())
            d["load"] = w
            d["sommerfeld"] = sommerfeld(case)
            k_bar, c_bar = kc.dimensionless(w, c, speed)
            d["stiffness"] = kc.stiffness.tolist()
            d["damping"] = kc.damping.tolist()
            d["stiffness_dimensionless"] = k_bar.tolist()
            d["damping_dimensionless"] = c_bar.tolist()
            d["coefficients_method"] = kc.method
            stab = lund_stability(kc.stiffness, kc.damping, speed)
            m_crit = float(stab["critical_mass"])
            whirl = float(stab["whirl_ratio"])
            d["whirl_ratio"] = None if math.isnan(whirl) else whirl
            d["critical_mass"] = None if math.isinf(m_crit) else m_crit
            d["rotor_mass_per_bearing"] = w / GRAVITY
            d["stable"] = bool(w / GRAVITY < m_crit)
            d["kxx_minus_kxy"] = float(kxx_minus_kxy(kc.stiffness))
            d["pressure_solves"] = eq.pressure_solves + kc.pressure_solves
            d["factorizations"] = eq.factorizations + kc.factorizations
            d["linear_solves"] = eq.linear_solves + kc.linear_solves
        return d

    def to_row(self) -> dict[str, float]:
        """The result as one flat row of :data:`hydrobearing.names.OUTPUTS` columns (SI; the 2 × 2 matrices
        flattened row-wise, ``kxy`` = K[0, 1]); NaN where a value does not apply (no equilibrium, no whirl
        onset for ``whirl_ratio``), +inf for the critical mass of a bearing stable at any mass.
        Datasets and studies both take their rows from here."""
        loads, pos = self.loads, self.solution.position
        row: dict[str, float] = dict.fromkeys(OUTPUTS, math.nan)
        row.update(
            x=pos.x,
            y=pos.y,
            eccentricity_ratio=math.hypot(pos.x, pos.y) / self.case.bearing.clearance,
            fx=loads.force[0],
            fy=loads.force[1],
            force_radial=loads.force_radial,
            force_tangential=loads.force_tangential,
            min_film=loads.min_film,
            min_film_bar=loads.min_film / self.case.bearing.clearance,
            max_pressure=loads.max_pressure,
            friction_torque=loads.friction_torque,
            power_loss=loads.power_loss,
            side_flow=loads.side_flow,
            pressure_solves=1,
            factorizations=self.solution.factorizations,
        )
        if self.equilibrium is not None and self.coefficients is None:
            # Not converged: only the iteration's own record, no coefficient or stability column.
            eq = self.equilibrium
            row.update(
                iterations=eq.iterations,
                residual=eq.residual,
                pressure_solves=eq.pressure_solves,
                factorizations=eq.factorizations,
            )
        elif self.equilibrium is not None:
            eq, kc, case = self.equilibrium, self.coefficients, self.case
            k_bar, c_bar = kc.dimensionless(case.load, case.bearing.clearance, case.speed)
            for names, values in ((COEFFICIENTS, (kc.stiffness, kc.damping)), (BARS, (k_bar, c_bar))):
                row.update(zip(names, np.concatenate([v.ravel() for v in values]).tolist(), strict=True))
            stab = lund_stability(kc.stiffness, kc.damping, case.speed)
            row.update(
                attitude_angle_deg=math.degrees(eq.attitude_angle),
                sommerfeld=sommerfeld(case),
                whirl_ratio=float(stab["whirl_ratio"]),
                critical_mass=float(stab["critical_mass"]),
                kxx_minus_kxy=float(kxx_minus_kxy(kc.stiffness)),
                kyy_minus_kyx=float(kc.stiffness[1, 1] - kc.stiffness[1, 0]),
                iterations=eq.iterations,
                residual=eq.residual,
                pressure_solves=eq.pressure_solves + kc.pressure_solves,
                factorizations=eq.factorizations + kc.factorizations,
            )
        return row


def sommerfeld(case: Case) -> float:
    """Sommerfeld number S = μ ω L R³ / (π W F²) of a case with a load (docs/conventions.md)."""
    b = case.bearing
    return case.fluid.viscosity * case.speed * b.length * b.stator_radius**3 / (math.pi * case.load * b.clearance**2)


#: Largest magnitude a derived scale may reach: beyond it its square (a stiffness, a film term) overflows a float.
_MAX_SCALE = 1e150


def _check_scales(bearing: Bearing, fluid: Fluid, grid: Grid, speed: float) -> None:
    """Refuse a case whose scales cannot be represented in floating point, naming the keys that set them.

    The film pressure scale p* = μ ω (R / F)² and the grid steps R Δθ and L Δz enter the assembled equations
    squared; outside [1 / _MAX_SCALE, _MAX_SCALE] they overflow or vanish, and the solver would fail with a
    raw OverflowError, ZeroDivisionError or a singular factor.
    """
    radius, clearance = bearing.stator_radius, bearing.clearance
    scales = {
        "pressure scale viscosity * speed * (stator_radius / clearance)^2": (
            fluid.viscosity * speed * (radius / clearance) ** 2 if radius / clearance < _MAX_SCALE else math.inf,
            "Pa",
        ),
        "circumferential step stator_radius * 2 pi / n_theta": (radius * 2 * math.pi / grid.n_theta, "m"),
        "axial step length / n_z": (bearing.length / grid.n_z, "m"),
        "clearance": (clearance, "m"),
    }
    for what, (value, unit) in scales.items():
        if not (1.0 / _MAX_SCALE <= value <= _MAX_SCALE):
            raise InvalidParameterError(
                f"the {what} must be in [{1 / _MAX_SCALE:g}, {_MAX_SCALE:g}] {unit} to be represented in floating "
                f"point; got {value:g}"
            )


def solve_case(source: str | Path | Mapping[str, Any] | Case) -> CaseResult:
    """Solve a case: the pressure at a given position, or the equilibrium under a load with K and C."""
    case = source if isinstance(source, Case) else load_case(source)
    if case.position is not None:
        sol = solve_pressure(case.problem, case.position, case.speed)
        return CaseResult(case, sol, film_loads(sol))
    eq = find_equilibrium(case.problem, case.speed, case.load, case.load_angle, tilt=case.tilt)
    if not eq.converged:
        return CaseResult(case, eq.solution, film_loads(eq.solution), eq, None)
    kc = dynamic_coefficients(eq.solution, case.options.coefficients)
    return CaseResult(case, eq.solution, film_loads(eq.solution), eq, kc)


def not_converged_message(eq: EquilibriumResult) -> str:
    """What did not converge, and by how much: the force balance's residual, as a fraction of the load."""
    return (
        f"equilibrium not converged: the film force misses the load by |f + W| / W = {eq.residual:.3g} "
        f"after {eq.iterations} Newton iterations ({eq.message}); no K, C or stability computed"
    )


def run_case(source: str | Path | Mapping[str, Any] | Case) -> dict:
    """Solve a case and return its JSON-ready result dict (names documented in docs/solver.md)."""
    return solve_case(source).to_dict()
