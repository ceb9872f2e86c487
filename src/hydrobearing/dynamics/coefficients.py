"""Dynamic coefficients K and C of the film about a position (docs/conventions.md, "Forces and coefficients").

f = f0 − K Δq − C Δq̇, so K_ij = −∂f_i/∂q_j and C_ij = −∂f_i/∂q̇_j. Two methods:

``"perturbation"``
    The linearized Reynolds equation (:mod:`hydrobearing.reynolds.linearization`): four triangular solves against the
    factor of the base solution — no new factorization.
``"least-squares"``
    The seed paper's harmonic perturbation: x = x0 + a sin(ω_p t) (then y), ``samples`` instants over one
    period, each a full nonlinear pressure solve with the position and the squeeze velocity of that instant;
    [Δf] is fitted to [Δq, Δq̇] with the Moore–Penrose pseudo-inverse. Over a full period of uniform samples
    the quadratic terms (sin², sin·cos, cos²) are orthogonal to sin and cos, so the fit error is O(a²)
    relative; the Reynolds model has no fluid inertia, so the coefficients do not depend on ω_p. Each solve is
    preconditioned with the factor of the base solution (:class:`~hydrobearing.reynolds.factor.IterativeFactor`),
    which at these amplitudes converges in a few triangular solves; one that does not factorizes as before.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._checks import check_choice, check_int, check_range
from ..reynolds.linearization import force_sensitivity
from ..reynolds.loads import film_force
from ..reynolds.options import COEFFICIENT_METHODS
from ..reynolds.pressure import PressureSolution, solve_pressure

#: Least-squares defaults. The discrete force is only piecewise smooth in q (nodes enter and leave the
#: cavitated region one by one), so a finite-amplitude fit measures a secant that differs from the derivative
#: by a grid-dependent amount. Worst term difference from the perturbation method at 96 × 24 (measured):
#: elliptical m = 0.4 with Reynolds cavitation 4.4 % at a = 1e-2 F, 0.57 % at 1e-3 F, 0.34 % at 1e-4 F;
#: with Gumbel 1.0 % at 1e-2 F, 0.009 % at 1e-3 F; cylindrical Reynolds 0.20 % at 1e-3 F, 0.003 % at 1e-4 F.
#: 1e-4 F keeps every paper case within 0.5 %, and the O(a²) nonlinearity and the rounding (~1e-16 R / a h)
#: are both far below that. 16 samples per period: the fit is exact for any N ≥ 3 in the linear range.
DEFAULT_AMPLITUDE = 1e-4
DEFAULT_SAMPLES = 16


@dataclass(frozen=True, eq=False)
class DynamicCoefficients:
    """Stiffness K (2×2, N/m) and damping C (2×2, N·s/m), with K̄ = K F / W and C̄ = C F ω / W.

    Index order [[xx, xy], [yx, yy]]. pressure_solves, factorizations, linear_solves count the work.
    """

    stiffness: np.ndarray
    damping: np.ndarray
    method: str
    pressure_solves: int
    factorizations: int
    linear_solves: int

    def dimensionless(self, load: float, clearance: float, speed: float) -> tuple[np.ndarray, np.ndarray]:
        """(K̄, C̄) for a load W (N), clearance F (m) and speed ω (rad/s)."""
        return self.stiffness * clearance / load, self.damping * clearance * speed / load


def dynamic_coefficients(
    solution: PressureSolution,
    method: str = "perturbation",
    *,
    amplitude: float = DEFAULT_AMPLITUDE,
    samples: int = DEFAULT_SAMPLES,
) -> DynamicCoefficients:
    """K and C about the state of ``solution`` (normally an equilibrium).

    ``amplitude`` (fraction of the clearance) and ``samples`` (per period) apply to ``"least-squares"``.
    """
    check_choice("method", method, COEFFICIENT_METHODS)
    if method == "perturbation":
        sens = force_sensitivity(solution, velocity=True)
        return DynamicCoefficients(-sens.position, -sens.velocity, method, 0, sens.factorizations, sens.solves)
    amplitude = check_range("amplitude", amplitude, 0.0, 0.2, closed="right")
    samples = check_int("samples", samples, 4)
    return _least_squares(solution, amplitude * solution.bearing.clearance, samples)


def _least_squares(solution: PressureSolution, amplitude: float, samples: int) -> DynamicCoefficients:
    f0 = film_force(solution)
    omega_p = solution.speed
    t = 2 * math.pi * np.arange(samples) / (samples * omega_p)
    dq = amplitude * np.sin(omega_p * t)
    dv = amplitude * omega_p * np.cos(omega_p * t)
    design = np.column_stack([dq, dv])
    pinv = np.linalg.pinv(design)
    stiffness, damping = np.empty((2, 2)), np.empty((2, 2))
    counts = {"pressure": 0, "factorizations": 0, "linear": 0}
    for k in range(2):
        forces = np.empty((samples, 2))
        for n in range(samples):
            shift = np.zeros(2)
            shift[k] = dq[n]
            vel = [0.0, 0.0]
            vel[k] = dv[n]
            state = solution.state.moved(*shift).with_velocity(*vel)
            # A displacement of ~1e-4 F: the base factor preconditions the solve (a few triangular solves
            # instead of a factorization; measured 2e-12 relative on K and C against direct solves).
            s = solve_pressure(solution.problem, state, solution.speed, start=solution, reuse_factor=True)
            counts["pressure"] += 1
            counts["factorizations"] += s.factorizations
            counts["linear"] += s.solves
            forces[n] = film_force(s) - f0
        fit = pinv @ forces  # rows: [∂f/∂q_k, ∂f/∂q̇_k]; columns fx, fy
        stiffness[:, k] = -fit[0]
        damping[:, k] = -fit[1]
    return DynamicCoefficients(
        stiffness, damping, "least-squares", counts["pressure"], counts["factorizations"], counts["linear"]
    )
