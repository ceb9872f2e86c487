"""The pressure field for one rotor state: assemble, factorize once, solve (and keep the factor).

:func:`solve_pressure` returns a :class:`PressureSolution` that carries the assembled operator and the sparse
LU of the system it finally solved, so the linearized problems of the dynamic coefficients and of the
equilibrium Newton step solve against it without a new factorization.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..geometry.bearing import Bearing
from ..geometry.rotor import RotorState
from .assembly import FilmOperator, assemble
from .fluid import Fluid
from .grid import Grid
from .options import ModelOptions
from .problem import FilmProblem
from .quadrature import load_force_and_gradient


@dataclass(frozen=True, eq=False)
class PressureSolution:
    """Pressure field and what produced it.

    problem : the :class:`~hydrobearing.reynolds.problem.FilmProblem`; state : the rotor state (position, tilt,
    velocity); speed : ω, rad/s
    pressure : (n_theta, n_z) Pa — the physical field (Gumbel: clipped at p_cav; Reynolds: the LCP solution)
    raw_pressure : (n_theta, n_z) Pa — the linear solution before clipping (equal to ``pressure`` for Reynolds)
    film_thickness : (n_theta, n_z) m
    active : (n_free,) bool — unknowns solved by ``factor`` (all of them for Gumbel, the film region for
        Reynolds); the others sit at p_cav. The linearized problems solve on this set.
    factor : a :class:`~hydrobearing.reynolds.factor.FilmFactor` solving ``operator.matrix[active][:, active]``
    iterations : cavitation iterations (0 for Gumbel); factorizations : sparse factorizations; solves :
        triangular solve columns
    residual : complementarity residual (0 for Gumbel); converged, message : outcome
    """

    problem: FilmProblem
    state: RotorState
    speed: float
    operator: FilmOperator
    pressure: np.ndarray
    raw_pressure: np.ndarray
    active: np.ndarray
    factor: object
    iterations: int
    factorizations: int
    solves: int
    residual: float
    converged: bool
    message: str
    #: Derived once on demand (the film force and its gradient in the nodal pressures, see :meth:`force_gradient`).
    _derived: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def force_gradient(self) -> tuple[np.ndarray, np.ndarray]:
        """(film force (2,) N, its gradient ∂f/∂p (2, n_theta, n_z) N/Pa) of the load-carrying pressure, evaluated
        once per solution: the force of a Newton trial and the gradient of its linearization share one quadrature."""
        if "force" not in self._derived:
            op = self.operator
            force, gradient = load_force_and_gradient(
                self.raw_pressure - self.options.p_cav,
                self.grid,
                self.bearing.rotor_radius,
                op.theta_edge,
                op.prescribed,
            )
            for a in (force, gradient):
                a.setflags(write=False)
            self._derived["force"] = (force, gradient)
        return self._derived["force"]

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

    @property
    def position(self) -> RotorState:
        """The rotor state (the name of the position-and-tilt field before velocity joined it)."""
        return self.state

    @property
    def velocity(self) -> tuple[float, float]:
        """Rotor-centre velocity (ẋ, ẏ), m/s."""
        return self.state.velocity

    @property
    def film_thickness(self) -> np.ndarray:
        return self.operator.film_thickness

    @property
    def theta(self) -> np.ndarray:
        return self.grid.theta

    @property
    def z(self) -> np.ndarray:
        return self.grid.z

    def solve_linear(self, rhs_free: np.ndarray) -> np.ndarray:
        """Solve the final system for new right-hand sides over all unknowns, (n_free,) or (n_free, k); the
        result is zero outside ``active``. No factorization: one (block) pass through the kept factor (or, for an
        iterative factor, a few)."""
        return self.factor.solve(rhs_free)

    def solve_linear_counted(self, rhs_free: np.ndarray) -> tuple[np.ndarray, int, int]:
        """(:meth:`solve_linear`, triangular solve columns, factorizations) — the work it took."""
        return self.factor.solve_counted(rhs_free)


def solve_pressure(
    problem: FilmProblem,
    state: RotorState,
    speed: float,
    *,
    start: PressureSolution | None = None,
    reuse_factor: bool = False,
) -> PressureSolution:
    """Solve the Reynolds equation of ``problem`` for the rotor in ``state`` (position m, tilt, velocity m/s),
    spinning at ``speed`` ω (rad/s). ``start``, a solution of the same problem nearby, warm-starts the cavitation
    solve (what it passes on is the cavitation strategy's choice). With ``reuse_factor`` and a ``start`` of the same
    problem, the start's factor may precondition an iterative solve instead of a new factorization (for small
    steps, such as the displacements of the least-squares coefficients; the solution's ``factor`` is then an
    :class:`~hydrobearing.reynolds.factor.IterativeFactor` and its linearized solves iterate too).

    Raises :class:`~hydrobearing.errors.ContactError` if the rotor touches the stator.
    """
    speed = float(speed)
    op = assemble(problem, state, speed)
    model, options = problem.cavitation_model, problem.options
    warm = None if start is None else model.warm_start(start, problem)
    reuse = start.factor if reuse_factor and start is not None and start.problem is problem else None
    result = model.solve(
        op.matrix,
        op.rhs(state.velocity),
        options.p_cav,
        tolerance=options.tolerance,
        max_iterations=options.max_iterations,
        start=warm,
        reuse=reuse,
    )
    raw, pressure = op.expand(result.raw_pressure), op.expand(result.pressure)
    for a in (pressure, raw):
        a.setflags(write=False)
    return PressureSolution(
        problem=problem,
        state=state,
        speed=speed,
        operator=op,
        pressure=pressure,
        raw_pressure=raw,
        active=result.active,
        factor=result.factor,
        iterations=result.iterations,
        factorizations=result.factorizations,
        solves=result.solves,
        residual=result.residual,
        converged=result.converged,
        message=result.message,
    )
