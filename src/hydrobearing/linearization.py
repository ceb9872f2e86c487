"""The linearized Reynolds equation about a solved pressure field: force sensitivities from the kept factor.

With r(p; q, q̇) = A(q) p − b(q, q̇) = 0 on the unknowns solved at the base state (the film region, with the
cavitated set held fixed for Reynolds cavitation), the pressure sensitivities solve
A ∂p/∂q_k = −∂r/∂q_k and A ∂p/∂q̇_k = ∂b/∂q̇_k. A is the matrix already factorized for the base solution,
so each sensitivity costs one triangular solve; ∂r/∂q_k is a central difference of the *assembly* (the
residual of the base pressure in the operator at q ± δ e_k: two vectorized assemblies, no factorization),
and ∂b/∂q̇ is exact (the squeeze term is linear in q̇). The force sensitivity is the closed-form gradient of
the force quadrature (:mod:`hydrobearing.quadrature`) applied to ∂p.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .assembly import assemble
from .pressure import PressureSolution
from .quadrature import load_force_gradient

#: Position step of the assembly difference, as a fraction of the clearance. The residual is smooth in q
#: (analytic surfaces), so the central difference error ~ δ² is far below the solver's discretization error,
#: and δ = 1e-6 F keeps rounding (~1e-16 / 1e-6 relative) negligible too.
POSITION_STEP = 1e-6


@dataclass(frozen=True, eq=False)
class ForceSensitivity:
    """∂f/∂q (2×2, N/m) and, when asked, ∂f/∂q̇ (2×2, N·s/m); column k is the derivative with respect to
    x (k = 0) or y (k = 1). ``solves`` counts triangular solves against the base factor."""

    position: np.ndarray
    velocity: np.ndarray | None
    solves: int


def _force_of_free(gradient: np.ndarray, solution: PressureSolution, dp_free: np.ndarray) -> np.ndarray:
    op = solution.operator
    full = np.zeros(op.free.shape)
    full[op.free >= 0] = dp_free
    return gradient.reshape(2, -1) @ full


def force_sensitivity(solution: PressureSolution, velocity: bool = True) -> ForceSensitivity:
    """Derivatives of the film force with respect to the rotor-centre position and (optionally) velocity."""
    bearing, grid = solution.bearing, solution.grid
    step = POSITION_STEP * bearing.clearance
    base = solution.raw_pressure
    gradient = load_force_gradient(base - solution.options.p_cav, grid, bearing.rotor_radius)
    dfdq = np.empty((2, 2))
    for k in range(2):
        shift = (step, 0.0) if k == 0 else (0.0, step)
        ops = [
            assemble(
                bearing,
                solution.position.moved(sign * shift[0], sign * shift[1]),
                solution.fluid,
                grid,
                solution.speed,
                solution.options,
            )
            for sign in (1.0, -1.0)
        ]
        dr = (ops[0].residual(base, solution.velocity) - ops[1].residual(base, solution.velocity)) / (2 * step)
        dfdq[:, k] = _force_of_free(gradient, solution, solution.solve_linear(-dr))
    solves = 2
    dfdv = None
    if velocity:
        op = solution.operator
        dfdv = np.empty((2, 2))
        for k, part in enumerate((op.rhs_squeeze_x, op.rhs_squeeze_y)):
            dfdv[:, k] = _force_of_free(gradient, solution, solution.solve_linear(part))
        solves += 2
    return ForceSensitivity(dfdq, dfdv, solves)
