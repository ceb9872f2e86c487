"""Reynolds (Swift–Stieber) cavitation as a linear complementarity problem.

Find p with p ≥ p_cav, w = A p − b ≥ 0 and (p − p_cav)·w = 0: the discrete obstacle problem whose solution
has p = p_cav and zero pressure gradient at the film rupture boundary. A is the symmetric M-matrix of
:mod:`hydrobearing.reynolds.assembly`, for which the primal–dual active-set method (Hintermüller, Ito & Kunisch, SIAM
J. Optim. 13, 2003; a semismooth Newton method) converges monotonically in a finite number of steps, each
one sparse factorization of the film (non-cavitated) sub-system. It is exact at convergence: nothing is
relaxed, so the stated tolerance only absorbs rounding. Projected SOR would need thousands of sweeps in
Python; scipy has no LCP solver.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import splu


def factorize(matrix: sp.spmatrix):
    """Sparse LU of a film matrix.

    The operator is symmetric with a dominant diagonal, so SuperLU's symmetric mode (diagonal pivots, an
    ordering of A + Aᵀ) applies: measured at 96×24 it fills 3× less than COLAMD and factorizes 30 % faster.
    """
    return splu(sp.csc_matrix(matrix), permc_spec="MMD_AT_PLUS_A", options={"SymmetricMode": True})


@dataclass(frozen=True, eq=False)
class ComplementaritySolution:
    """Result of :func:`solve_complementarity` (arrays over the unknowns of the operator)."""

    pressure: np.ndarray  # (n,) Pa
    film: np.ndarray  # (n,) bool, True where p > p_cav (the unknowns of the final factor)
    factor: object  # SuperLU of the film sub-system matrix[film][:, film]
    iterations: int
    factorizations: int
    residual: float
    converged: bool
    message: str


def solve_complementarity(
    matrix: sp.csc_matrix,
    rhs: np.ndarray,
    lower: float,
    *,
    tolerance: float = 1e-10,
    max_iterations: int = 100,
    initial_cavitated: np.ndarray | None = None,
) -> ComplementaritySolution:
    """Solve the LCP p ≥ lower, A p − b ≥ 0, complementary, by the primal–dual active-set method.

    ``initial_cavitated`` is a starting cavitated set (n,) bool — e.g. that of a nearby solution; by default
    the set where the unconstrained solution (one extra factorization) is below ``lower``. ``residual`` is
    max(violation of p ≥ lower, violation of w ≥ 0) scaled by max|p − lower| and max|b|.
    """
    n = matrix.shape[0]
    factorizations = 0
    matrix = sp.csc_matrix(matrix)
    if initial_cavitated is None:
        lu = factorize(matrix)
        factorizations += 1
        p = lu.solve(rhs)
        cavitated = p < lower
        if not cavitated.any():
            return ComplementaritySolution(p, np.ones(n, bool), lu, 0, factorizations, 0.0, True, "no cavitation")
        p_scale = max(float(np.max(np.abs(p - lower))), 1e-300)
    else:
        cavitated = np.asarray(initial_cavitated, bool).copy()
        p_scale = None
    w_scale = max(float(np.max(np.abs(rhs))), 1e-300)

    csr = matrix.tocsr()
    lu = None
    residual = np.inf
    for iteration in range(1, max_iterations + 1):
        film = ~cavitated
        idx = np.flatnonzero(film)
        sub = csr[idx][:, idx]
        b = rhs[idx] - csr[idx][:, np.flatnonzero(cavitated)] @ np.full(int(cavitated.sum()), lower)
        lu = factorize(sub)
        factorizations += 1
        p = np.full(n, lower)
        p[idx] = lu.solve(b)
        w = csr @ p - rhs
        if p_scale is None:
            p_scale = max(float(np.max(np.abs(p - lower))), 1e-300)
        violation_p = np.maximum(0.0, lower - p[film]).max(initial=0.0) / p_scale
        violation_w = np.maximum(0.0, -w[cavitated]).max(initial=0.0) / w_scale
        residual = max(violation_p, violation_w)
        new_cavitated = (cavitated & (w > tolerance * w_scale)) | (film & (p < lower - tolerance * p_scale))
        if np.array_equal(new_cavitated, cavitated):
            return ComplementaritySolution(
                # A stable active set satisfies both inequalities to within the tolerance by construction.
                p,
                film,
                lu,
                iteration,
                factorizations,
                residual,
                bool(residual <= tolerance),
                f"active set converged in {iteration} iterations",
            )
        cavitated = new_cavitated
    # ``film`` is the set the last factor was made for (``cavitated`` already holds the next iterate's).
    return ComplementaritySolution(
        p,
        film,
        lu,
        max_iterations,
        factorizations,
        residual,
        False,
        f"active set not converged after {max_iterations} iterations (residual {residual:.3g})",
    )
