"""The linearized Reynolds equation about a solved pressure field: force sensitivities from the kept factor.

With r(p; q, q̇) = A(q) p − b(q, q̇) = 0 on the unknowns solved at the base state (the solution's ``active``
set, which the cavitation strategy chooses: every unknown for Gumbel, the film region with the cavitated set
held fixed for Reynolds), the pressure sensitivities solve
A ∂p/∂q_k = −∂r/∂q_k and A ∂p/∂q̇_k = ∂b/∂q̇_k. A is the matrix already factorized for the base solution,
so each sensitivity costs one triangular solve. The operator depends on q only through the rotor surface
R_θ, so ∂r/∂q_k = Σ (∂r/∂coefficients)(∂coefficients/∂R_θ)(∂R_θ/∂q_k): ∂R_θ/∂q_k is analytic
(:func:`~hydrobearing.geometry.rotor.rotor_surface_gradient`), so is the coefficient derivative in R_θ of the
film functions (:func:`~hydrobearing.reynolds.film.reynolds_coefficients_derivative`, one evaluation shared by
both directions), and the residual is linear in the coefficients
(:func:`~hydrobearing.reynolds.assembly.stencil_residual`) — no assembly of a sparse matrix, no factorization.
∂b/∂q̇ is exact (the squeeze term is linear in q̇). The force sensitivity is the closed-form
gradient of the force quadrature (:mod:`hydrobearing.reynolds.quadrature`) applied to ∂p.

With Reynolds cavitation the held set ends on the nodes, and so does the discrete force's own derivative
(``discrete=True``, what the equilibrium's Newton step needs). The physical derivative — K and C — holds ∂p = 0
on the rupture line inside the cell instead (:mod:`hydrobearing.reynolds.rupture`): second order, at the price
of one factorization of the film matrix with that boundary.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..geometry.rotor import rotor_surface_gradient
from . import kernels
from .assembly import FaceCoefficients, face_coefficient_derivatives, stencil_residual
from .pressure import PressureSolution
from .rupture import corrected_force_gradient, subcell_factor


@dataclass(frozen=True, eq=False)
class ForceSensitivity:
    """∂f/∂q (2×2, N/m) and, when asked, ∂f/∂q̇ (2×2, N·s/m); column k is the derivative with respect to
    x (k = 0) or y (k = 1). ``solves`` counts triangular solve columns against the base factor (one per column
    for an exact factor, more for an iterative one); ``factorizations`` is 0 unless an iterative factor had to
    fall back to one."""

    position: np.ndarray
    velocity: np.ndarray | None
    solves: int
    factorizations: int = 0


def _forces_of_free(gradient: np.ndarray, solution: PressureSolution, dp_free: np.ndarray) -> np.ndarray:
    """Forces (2, k) of k perturbations given on the unknowns (n_free, k)."""
    free = solution.operator.free
    full = np.zeros((free.size, dp_free.shape[1]))
    full[free >= 0] = dp_free
    return gradient.reshape(2, -1) @ full


def _along(per_surface: FaceCoefficients, dt: np.ndarray, dz: np.ndarray) -> FaceCoefficients:
    """Coefficient derivative along a rotor-state direction whose ∂R_θ is dt at θ-faces, dz at z-faces."""
    return FaceCoefficients(per_surface.g_theta * dt, per_surface.g_z * dz, per_surface.c0 * dt, dt)


def _position_residuals(solution: PressureSolution, per_surface: FaceCoefficients) -> list[np.ndarray]:
    """[−∂r/∂x, −∂r/∂y] on the unknowns, the pressure held: the residual of the coefficient derivatives along
    each direction (:func:`stencil_residual` is linear in the coefficients), both directions stacked at once."""
    problem, pos = solution.problem, solution.state
    bearing, grid = problem.bearing, problem.grid
    t_grad = rotor_surface_gradient(
        grid.theta_half[:, None], grid.z[None, :], pos, bearing.rotor_radius, bearing.length
    )
    z_grad = rotor_surface_gradient(
        grid.theta[:, None], grid.z_half[None, :], pos, bearing.rotor_radius, bearing.length
    )
    unknown = solution.operator.free >= 0
    dt, dz = np.empty((2, *grid.shape)), np.empty((2, *per_surface.g_z.shape))
    dt[0], dt[1], dz[0], dz[1] = t_grad[0], t_grad[1], z_grad[0], z_grad[1]
    derivative = _along(per_surface, dt, dz)
    residuals = stencil_residual(derivative, solution.raw_pressure, grid, solution.velocity).reshape(2, -1)
    return [-residuals[0, unknown], -residuals[1, unknown]]


def force_sensitivity(solution: PressureSolution, velocity: bool = True, *, discrete: bool = False) -> ForceSensitivity:
    """Derivatives of the film force with respect to the rotor-centre position and (optionally) velocity.

    ``discrete``: the exact derivative of the discrete force (the cavitated set held on its nodes, no new
    factorization) instead of the physical one with the rupture line inside the cells (Reynolds cavitation; one
    factorization). The two are the same for a model without a free boundary (Gumbel).
    """
    problem, state = solution.problem, solution.state
    bearing, grid, pos = problem.bearing, problem.grid, state
    op = solution.operator
    per_surface = op.face_derivatives
    if per_surface is None:
        per_surface = face_coefficient_derivatives(problem, state, solution.speed)
    base = solution.raw_pressure
    gradient = solution.force_gradient()[1]
    if kernels.ENABLED:  # the same arithmetic, compiled (kernels.py)
        st, sz = problem.stator["theta_face"], problem.stator["z_face"]
        pat = problem.pattern
        residuals = kernels.position_residuals(
            base,
            per_surface.g_theta,
            per_surface.g_z,
            per_surface.c0,
            (st.cos_theta, st.sin_theta, st.dz),
            (sz.cos_theta, sz.sin_theta, sz.dz),
            (pos.x, pos.y, pos.tilt_x, pos.tilt_y, *solution.velocity),
            bearing.rotor_radius,
            pat.j,
            pat.i,
            pat.west,
            grid.dtheta,
        )
        columns = [residuals[:, 0], residuals[:, 1]]
    else:
        columns = _position_residuals(solution, per_surface)
    if velocity:
        columns += [op.rhs_squeeze_x, op.rhs_squeeze_y]
    rhs = np.column_stack(columns)
    segments = None if discrete else problem.cavitation_model.rupture_segments(solution)
    if segments is None or segments.size == 0:
        # All right-hand sides in one block solve: one pass through the factor (or one block CG) instead of 2–4.
        dp, solves, factorizations = solution.solve_linear_counted(rhs)
    else:
        active = np.asarray(solution.active)
        dp = np.zeros(rhs.shape)
        dp[active] = subcell_factor(solution, segments).solve(rhs[active])
        solves, factorizations = rhs.shape[1], 1
        gradient = corrected_force_gradient(gradient, grid, segments, bearing.rotor_radius)
    df = _forces_of_free(gradient, solution, dp)
    dfdq = df[:, :2]
    dfdv = df[:, 2:] if velocity else None
    return ForceSensitivity(dfdq, dfdv, solves, factorizations)
