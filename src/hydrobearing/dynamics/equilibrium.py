"""The static equilibrium: the rotor position at which the film force balances the load.

Newton's method on F(q) = f(q) + W = 0 (W the load vector on the rotor), with the film stiffness
−∂f/∂q from the linearized Reynolds equation (:mod:`hydrobearing.reynolds.linearization`) as the Jacobian: one
factorization and two triangular solves per iteration, no blind finite differences of the nonlinear
problem. Steps are limited to a trust radius and backtracked until the rotor stays strictly inside the
film (h_min above a floor) and |F| decreases. The start is a closed-form estimate for a plain bearing
(short- and long-bearing load capacities combined), capped to the gap of the actual bore along its
direction, so elliptical, worn and grooved bores start inside their own film.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq

from .._checks import check_finite, check_int, check_positive, check_range
from ..errors import ContactError, InvalidParameterError, LoadCapacityError
from ..geometry.grooves import Groove
from ..geometry.rotor import RotorState
from ..reynolds.assembly import grid_surfaces
from ..reynolds.grid import Grid
from ..reynolds.linearization import force_sensitivity
from ..reynolds.loads import film_force
from ..reynolds.pressure import PressureSolution, solve_pressure
from ..reynolds.problem import FilmProblem

#: Smallest film allowed during the iteration, as a fraction of the clearance. Below it the pressure peak
#: is narrower than any practical grid resolves; a load that needs a thinner film is refused.
MIN_FILM_FRACTION = 2e-3
#: Largest Newton step, as a fraction of the clearance (a trust radius).
MAX_STEP_FRACTION = 0.25
MAX_BACKTRACKS = 12
#: The nested-iteration start: a grid 4× coarser each way (not below 32 × 8), solved to this residual. The
#: coarse answer misses the fine one by its discretization error (|f + W| / W ≈ 3e-2 at the start of the fine
#: iteration, measured on the grooved lemon bore), so converging it further than 1e-3 buys nothing: measured,
#: 1e-6 → 1e-3 saves one coarse solve and leaves the fine answer unchanged to 1e-9 relative.
COARSE_FACTOR = 4
COARSE_TOLERANCE = 1e-3
#: Default target residual |f + W| / W of the equilibrium.
TOLERANCE = 1e-10
#: Residual from which the next Newton step is expected to be the last (Newton is quadratic there: measured on
#: the paper's cases the residual goes 3e-4 → 3e-8 → 3e-14). Where K and C factorize their own matrix
#: (``coefficients_refactorize``: Reynolds cavitation), that step's pressure solve is preconditioned with the
#: current factor (conjugate gradients, a few triangular solves, exact to 1e-14) instead of factorized: the
#: factorization would serve nothing after it.
LAST_STEP_RESIDUAL = 1e-6
#: Weight of the bore's gap along the load (against the clearance F) in the clearance of the plain-bearing start
#: (:func:`initial_guess`).
START_GAP_WEIGHT = 0.7


def _coarse(grid: Grid, ratio: float) -> Grid | None:
    """The start grid, or None when the fine grid has fewer than ``ratio`` times its nodes (the cavitation model's
    :attr:`~hydrobearing.reynolds.cavitation.CavitationModel.coarse_start_ratio`: a coarse equilibrium has a fixed
    per-call overhead and pays only where it saves enough fine work)."""
    n_theta, n_z = max(32, grid.n_theta // COARSE_FACTOR), max(8, grid.n_z // COARSE_FACTOR)
    if n_theta * n_z * ratio > grid.n_theta * grid.n_z:
        return None
    return Grid(n_theta, n_z, grid.length)


def coarse_problem(problem: FilmProblem) -> FilmProblem | None:
    """The problem on the nested-iteration start grid, or None when there is none.

    A groove narrower than the coarse spacing cannot be represented there although the user's grid resolves it:
    on the coarse grid it is widened to one coarse spacing (about its centre) — the coarse answer is only a
    start, which the fine Newton iteration corrects. Where even that cannot be represented (widened grooves
    that would overlap, an axial extent below one coarse plane) there is no coarse start.
    """
    grid = _coarse(problem.grid, problem.cavitation_model.coarse_start_ratio)
    if grid is None:
        return None
    bearing = problem.bearing
    if bearing.grooves:
        # 1e-9 above the spacing: the groove check allows a relative 1e-9 below it, so this always passes.
        floor = grid.dtheta * (1.0 + 1e-9)
        grooves = tuple(
            g if g.width >= floor else Groove(g.angle, min(floor, math.pi * (1 - 1e-12)), g.pressure, g.axial_fraction)
            for g in bearing.grooves
        )
        bearing = dataclasses.replace(bearing, grooves=grooves)
    try:
        return problem.on_grid(grid, bearing)
    except InvalidParameterError:
        return None


@dataclass(frozen=True, eq=False)
class EquilibriumResult:
    """Equilibrium position and the solution there.

    position : (2,) rotor centre (x, y), m; solution : the pressure solution at it (its exact factor is reused
    by the dynamic coefficients, except where they factorize their own matrix — Reynolds cavitation, see
    :data:`LAST_STEP_RESIDUAL`; ``solution.state`` is the whole equilibrium state, tilt included);
    residual : |f + W| / W; iterations : Newton iterations; pressure_solves, factorizations, linear_solves :
    work counts; converged, message : outcome.
    """

    position: np.ndarray
    solution: PressureSolution
    load: np.ndarray  # (2,) load vector on the rotor, N
    converged: bool
    residual: float
    iterations: int
    pressure_solves: int
    factorizations: int
    linear_solves: int
    message: str
    history: tuple[float, ...] = field(default=())

    @property
    def eccentricity(self) -> float:
        return float(np.hypot(*self.position))

    @property
    def eccentricity_ratio(self) -> float:
        return self.eccentricity / self.solution.bearing.clearance

    @property
    def attitude_angle(self) -> float:
        """Angle from the load line to the line of centres, positive in the direction of rotation, rad."""
        load_dir = self.load / np.linalg.norm(self.load)
        x, y = self.position
        # Rotation from the load direction to the centre direction (CCW positive = direction of rotation).
        return math.atan2(load_dir[0] * y - load_dir[1] * x, load_dir[0] * x + load_dir[1] * y)

    def to_dict(self) -> dict:
        return {
            "position": [float(v) for v in self.position],
            "eccentricity_ratio": self.eccentricity_ratio,
            "attitude_angle_deg": math.degrees(self.attitude_angle),
            "converged": bool(self.converged),
            "residual": float(self.residual),
            "iterations": int(self.iterations),
            "pressure_solves": int(self.pressure_solves),
            "factorizations": int(self.factorizations),
            "linear_solves": int(self.linear_solves),
            "message": self.message,
        }


def load_vector(load: float, load_angle: float = -math.pi / 2) -> np.ndarray:
    """Load on the rotor, (2,) N, of magnitude ``load`` (N) at ``load_angle`` (rad, CCW from +x; −π/2 = down)."""
    return load * np.array([math.cos(load_angle), math.sin(load_angle)])


def _film_at(problem: FilmProblem, state: RotorState) -> float:
    r_o, r_i = grid_surfaces(problem, state, "node")
    return float(np.min(r_o - r_i))


def _max_eccentricity_along(problem: FilmProblem, tilted: RotorState, direction: np.ndarray) -> float:
    """Largest centre offset e (m, at most 3F) along the unit ``direction`` for which the film exceeds the floor
    (``MIN_FILM_FRACTION`` of the clearance) at every node, for the tilt of ``tilted`` (geometry only).

    In closed form: at a node with stator radius r_o along n = (cos θ, sin θ), the film exceeds the floor while
    the point w = (r_o − floor) n − tilt (z − L/2) lies outside the rotor disc, |w − e d| > R_i, a quadratic in e:
    e² − 2 (w·d) e + |w|² − R_i² > 0. Its first positive root e₁ = γ / (β + √(β² − γ)), β = w·d, γ = |w|² − R_i²
    (written without cancellation), bounds e; a node with no positive root never limits it, one with γ ≤ 0 is
    below the floor already at e = 0 (then 0 is returned). Worn bores let the rotor past the clearance circle,
    hence the cap of 3F.
    """
    bearing = problem.bearing
    floor = MIN_FILM_FRACTION * bearing.clearance
    hi = 3.0 * bearing.clearance
    st = problem.stator["node"]
    r = st.radius - floor
    wx = r * st.cos_theta - tilted.tilt_x * st.dz
    wy = r * st.sin_theta - tilted.tilt_y * st.dz
    gamma = wx * wx + wy * wy - bearing.rotor_radius**2
    if gamma.min() <= 0.0:
        return 0.0
    beta = wx * direction[0] + wy * direction[1]
    disc = beta * beta - gamma
    reached = (beta > 0.0) & (disc >= 0.0)
    if not reached.any():
        return hi
    roots = gamma[reached] / (beta[reached] + np.sqrt(disc[reached]))
    return float(min(hi, roots.min()))


def initial_guess(
    problem: FilmProblem, speed: float, load: np.ndarray, tilt: tuple[float, float] = (0.0, 0.0)
) -> RotorState:
    """Plain-bearing estimate of the equilibrium (a state with ``tilt``), capped inside the actual bore.

    The load capacity is taken as the harmonic combination 1/W = 1/W_short + 1/W_long of the Ocvirk and the
    half-Sommerfeld long-bearing capacities (each exact in its limit), solved for ε; the attitude angle is the
    short-bearing one. Only a start: Newton corrects it.
    """
    bearing = problem.bearing
    tilted = RotorState(0.0, 0.0, *tilt)
    radius, length = bearing.rotor_radius, bearing.length
    mu, w = problem.fluid.viscosity, float(np.linalg.norm(load))
    load_dir = load / w
    # The clearance that matters is near the gap along the load: (1 − m) F for an elliptical bore, more than F
    # for a worn one (measured on the paper's elliptical case, m = 0.4, this saved 2–3 Newton iterations over
    # F itself). The film that carries the load spans the loaded arc, where the gap rises from that value
    # towards F, so the start takes a blend: measured on 200 samples of datasets/demo.toml (m 0–0.7, wear
    # 0–0.55 F, Gumbel 64 × 16), 5.30 pressure solves per equilibrium with the load-line gap alone, 4.83 with
    # this blend (0.6: 4.95, 0.8: 4.93); on 100 samples of datasets/general.toml (Reynolds 128 × 32, from the
    # coarse grid) 8.17 and 7.96. None failed either way; the answers are the same (Newton converges to 1e-10).
    gap = _max_eccentricity_along(problem, tilted, load_dir)
    blend = START_GAP_WEIGHT * gap + (1.0 - START_GAP_WEIGHT) * bearing.clearance
    c = min(max(blend, 0.05 * bearing.clearance), 3 * bearing.clearance)

    def capacity(eps: float) -> float:
        short = (
            mu
            * speed
            * radius
            * length**3
            * eps
            / (4 * c**2 * (1 - eps**2) ** 2)
            * math.sqrt(math.pi**2 * (1 - eps**2) + 16 * eps**2)
        )
        k = mu * speed * radius**3 * length / c**2
        radial = 12 * k * eps**2 / ((2 + eps**2) * (1 - eps**2))
        tangential = 6 * math.pi * k * eps / ((2 + eps**2) * math.sqrt(1 - eps**2))
        long = math.hypot(radial, tangential)
        return 1.0 / (1.0 / short + 1.0 / long)

    eps_min, eps_max = 1e-9, 0.95
    if capacity(eps_max) < w:
        eps = eps_max
    elif capacity(eps_min) >= w:  # a load so light (or a speed so high) that the rotor sits at the centre
        eps = eps_min
    else:
        eps = brentq(lambda e: capacity(e) - w, eps_min, eps_max)
    phi = math.atan2(math.pi * math.sqrt(1 - eps**2), 4 * eps)
    # Rotate the load direction by φ in the direction of rotation (CCW).
    direction = np.array(
        [
            math.cos(phi) * load_dir[0] - math.sin(phi) * load_dir[1],
            math.sin(phi) * load_dir[0] + math.cos(phi) * load_dir[1],
        ]
    )
    e_cap = 0.8 * _max_eccentricity_along(problem, tilted, direction)
    e = min(eps * c, e_cap)
    return tilted.at(*(e * direction))


def find_equilibrium(
    problem: FilmProblem,
    speed: float,
    load: float,
    load_angle: float = -math.pi / 2,
    *,
    initial: RotorState | None = None,
    tilt: tuple[float, float] | None = None,
    tolerance: float = TOLERANCE,
    max_iterations: int = 50,
) -> EquilibriumResult:
    """Rotor position where the film force balances ``load`` (N) acting at ``load_angle`` (rad) on the rotor.

    Parameters
    ----------
    problem : the :class:`~hydrobearing.reynolds.problem.FilmProblem` (bearing, fluid, grid, model)
    speed : rotor speed ω, rad/s (> 0)
    initial : starting state (default: :func:`initial_guess`); its tilt is the rotor's tilt, held fixed while
        the centre moves; its velocity is ignored (an equilibrium is static)
    tilt : (dx/dz, dy/dz) of the rotor when there is no ``initial`` state (default aligned); given with
        ``initial`` it must equal that state's tilt
    tolerance : target residual |f + W| / W (default :data:`TOLERANCE`)

    Raises
    ------
    LoadCapacityError
        when the film cannot carry the load: the iteration reaches the smallest film allowed
        (``MIN_FILM_FRACTION`` of the clearance) with the film force still short of the load.
    """
    speed = check_positive("speed", speed, unit="rad/s")
    w = check_positive("load", load, unit="N")
    load_angle = check_finite("load_angle", load_angle)
    tolerance = check_range("tolerance", tolerance, 0.0, 1e-2, closed="neither")
    max_iterations = check_int("max_iterations", max_iterations, 1)
    if tilt is not None:
        tilt = (check_finite("tilt[0]", tilt[0]), check_finite("tilt[1]", tilt[1]))
        if initial is not None and initial.tilt != tilt:
            raise InvalidParameterError(
                f"tilt must equal the initial state's tilt {initial.tilt} when both are given; got {tilt}"
            )
    load_vec = load_vector(w, load_angle)
    c = problem.bearing.clearance
    floor = MIN_FILM_FRACTION * c
    counts = {"pressure": 0, "factorizations": 0, "linear": 0}
    start_message = ""
    start_solution: PressureSolution | None = None
    if initial is not None:
        q = initial.with_velocity(0.0, 0.0)
    else:
        start_problem = coarse_problem(problem)
        # The start only needs the bore's gap to a fraction of F: scan it on the coarse grid when there is one.
        q = initial_guess(start_problem or problem, speed, load_vec, tilt or (0.0, 0.0))
        if start_problem is not None:
            # Nested iteration: the equilibrium on a grid 4× coarser each way costs ~1/16 of a fine iteration per
            # step and lands within a few % of the fine one, where Newton is already quadratic — measured on the
            # paper's cases, 3 fine iterations instead of 5.
            try:
                coarse = find_equilibrium(
                    start_problem,
                    speed,
                    w,
                    load_angle,
                    initial=q,
                    tolerance=COARSE_TOLERANCE,
                    max_iterations=max_iterations,
                )
            except (LoadCapacityError, ContactError):
                coarse = None
            if coarse is not None:
                counts = {
                    "pressure": coarse.pressure_solves,
                    "factorizations": coarse.factorizations,
                    "linear": coarse.linear_solves,
                }
                if coarse.converged and _film_at(problem, q.at(*coarse.position)) > floor:
                    q = q.at(*coarse.position)
                    start_solution = coarse.solution  # its cavitated set starts the first fine solve
                    grid = start_problem.grid
                    start_message = f" (started from a {grid.n_theta}x{grid.n_z} grid)"

    def solve(state: RotorState, previous: PressureSolution | None, reuse: bool = False) -> PressureSolution:
        s = solve_pressure(problem, state, speed, start=previous, reuse_factor=reuse)
        counts["pressure"] += 1
        counts["factorizations"] += s.factorizations
        counts["linear"] += s.solves
        return s

    sol = solve(q, start_solution)
    residual_vec = film_force(sol) + load_vec
    residual = float(np.linalg.norm(residual_vec) / w)
    history = [residual]
    smallest_film = float(sol.film_thickness.min())
    message = ""
    converged = residual <= tolerance and sol.converged
    iteration = 0
    while not converged and iteration < max_iterations:
        iteration += 1
        sens = force_sensitivity(sol, velocity=False, discrete=True)
        counts["linear"] += sens.solves
        counts["factorizations"] += sens.factorizations
        stiffness = -sens.position
        try:
            step = np.linalg.solve(stiffness, residual_vec)
        except np.linalg.LinAlgError:
            step = residual_vec / max(np.abs(np.diag(stiffness)).max(), 1e-300)
        length = float(np.linalg.norm(step))
        if length > MAX_STEP_FRACTION * c:
            step *= MAX_STEP_FRACTION * c / length
        current_film = float(sol.film_thickness.min())
        if current_film < 2 * floor and _film_at(problem, sol.state.moved(*step)) <= floor:
            raise LoadCapacityError(
                f"load must be one the film can carry at speed {speed:g} rad/s; got {w:g} N: the smallest "
                f"film reached was {smallest_film:.4g} m ({smallest_film / c:.3g} of the clearance) with the "
                f"film force still {residual:.3g} W short of the load"
            )
        last = problem.cavitation_model.coefficients_refactorize and residual <= LAST_STEP_RESIDUAL
        accepted = False
        for _ in range(MAX_BACKTRACKS):
            trial = sol.state.moved(*step)
            if _film_at(problem, trial) <= floor:
                step *= 0.5
                continue
            try:
                trial_sol = solve(trial, sol, reuse=last)
            except ContactError:
                step *= 0.5
                continue
            trial_vec = film_force(trial_sol) + load_vec
            trial_res = float(np.linalg.norm(trial_vec) / w)
            if trial_res < residual and trial_sol.converged:
                sol, residual_vec, residual = trial_sol, trial_vec, trial_res
                accepted = True
                break
            step *= 0.5
        smallest_film = min(smallest_film, float(sol.film_thickness.min()))
        history.append(residual)
        if not accepted:
            message = f"line search failed at residual {residual:.3g}"
            break
        converged = residual <= tolerance and sol.converged
    if not sol.converged:
        converged = False
        message = f"pressure solve not converged: {sol.message}"
    if converged:
        message = f"converged in {iteration} Newton iterations{start_message}"
    elif not message:
        message = f"not converged after {max_iterations} iterations (residual {residual:.3g})"
    return EquilibriumResult(
        position=np.array([sol.state.x, sol.state.y]),
        solution=sol,
        load=load_vec,
        converged=bool(converged),
        residual=residual,
        iterations=iteration,
        pressure_solves=counts["pressure"],
        factorizations=counts["factorizations"],
        linear_solves=counts["linear"],
        message=message,
        history=tuple(history),
    )
