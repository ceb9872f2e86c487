"""The pressure field for one rotor position: assemble, factorize once, solve (and keep the factor).

:func:`solve_pressure` returns a :class:`PressureSolution` that carries the assembled operator and the sparse
LU of the system it finally solved, so the linearized problems of the dynamic coefficients and of the
equilibrium Newton step solve against it without a new factorization.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..geometry.bearing import Bearing
from ..geometry.rotor import RotorPosition
from .assembly import FilmOperator, assemble
from .cavitation import factorize, solve_complementarity
from .fluid import Fluid
from .grid import Grid
from .options import ModelOptions


@dataclass(frozen=True, eq=False)
class PressureSolution:
    """Pressure field and what produced it.

    pressure : (n_theta, n_z) Pa — the physical field (Gumbel: clipped at p_cav; Reynolds: the LCP solution)
    raw_pressure : (n_theta, n_z) Pa — the linear solution before clipping (equal to ``pressure`` for Reynolds)
    film_thickness : (n_theta, n_z) m
    active : (n_free,) bool — unknowns solved by ``factor`` (all of them for Gumbel, the film region for
        Reynolds); the others sit at p_cav
    factor : SuperLU of ``operator.matrix[active][:, active]``
    iterations : cavitation iterations (0 for Gumbel); factorizations, solves : work counts
    residual : complementarity residual (0 for Gumbel); converged, message : outcome
    """

    bearing: Bearing
    position: RotorPosition
    fluid: Fluid
    grid: Grid
    speed: float
    velocity: tuple[float, float]
    options: ModelOptions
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
        """Solve the final system for a new right-hand side over all unknowns; returns a (n_free,) vector that is
        zero outside ``active``. One triangular solve, no factorization."""
        out = np.zeros(self.operator.n_free)
        out[self.active] = self.factor.solve(np.asarray(rhs_free)[self.active])
        return out


def solve_pressure(
    bearing: Bearing,
    position: RotorPosition,
    fluid: Fluid,
    grid: Grid,
    speed: float,
    options: ModelOptions = ModelOptions(),
    velocity: tuple[float, float] = (0.0, 0.0),
    initial_cavitated: np.ndarray | None = None,
) -> PressureSolution:
    """Solve the Reynolds equation for the rotor at ``position`` (m), spinning at ``speed`` ω (rad/s), with the
    centre moving at ``velocity`` (ẋ, ẏ) m/s. ``initial_cavitated`` (Reynolds cavitation only) starts the
    active-set iteration from a nearby solution's cavitated set, ``~solution.active``.

    Raises :class:`~hydrobearing.errors.ContactError` if the rotor touches the stator.
    """
    op = assemble(bearing, position, fluid, grid, float(speed), options)
    rhs = op.rhs(velocity)
    if options.cavitation == "gumbel":
        lu = factorize(op.matrix)
        p_free = lu.solve(rhs)
        raw = op.expand(p_free)
        unknown = (op.free >= 0).reshape(grid.shape)
        pressure = np.where(unknown, np.maximum(raw, options.p_cav), raw)
        active = np.ones(op.n_free, bool)
        stats = dict(
            iterations=0,
            factorizations=1,
            solves=1,
            residual=0.0,
            converged=True,
            message="linear solve (Gumbel cavitation applied to the integrated pressure)",
        )
    else:
        lcp = solve_complementarity(
            op.matrix,
            rhs,
            options.p_cav,
            tolerance=options.tolerance,
            max_iterations=options.max_iterations,
            initial_cavitated=initial_cavitated,
        )
        lu, active = lcp.factor, lcp.film
        pressure = raw = op.expand(lcp.pressure)
        stats = dict(
            iterations=lcp.iterations,
            factorizations=lcp.factorizations,
            solves=lcp.factorizations,
            residual=lcp.residual,
            converged=lcp.converged,
            message=lcp.message,
        )
    for a in (pressure, raw, active):
        a.setflags(write=False)
    return PressureSolution(
        bearing=bearing,
        position=position,
        fluid=fluid,
        grid=grid,
        speed=float(speed),
        velocity=(float(velocity[0]), float(velocity[1])),
        options=options,
        operator=op,
        pressure=pressure,
        raw_pressure=raw,
        active=active,
        factor=lu,
        **stats,
    )
