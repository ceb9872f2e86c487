"""Direct solves on a subset of the unknowns, reusing one sparse factorization across nearby subsets.

The Reynolds cavitation solve (:mod:`hydrobearing.reynolds.cavitation`) needs A_FF x = r for a sequence of film
sets F that, after the first, differ by a few nodes. A :class:`FilmFactor` keeps the SuperLU factor of one base
set F0 and solves on F exactly through the bordered system

    [[A_00, A_0G, E_R], [A_G0, A_GG, 0], [E_Rᵀ, 0, 0]] [x_0; x_G; λ] = [r_0; r_G; 0],

where G = F \\ F0 are the added nodes, R = F0 \\ F the removed ones (E_R their unit columns, so x_R = 0) and λ
the multipliers. Eliminating x_0 = A_00⁻¹ (r_0 − B y) with B = [A_0G, E_R], y = [x_G; λ] leaves the dense
(m × m) Schur system (Bᵀ A_00⁻¹ B − diag(A_GG, 0)) y = Bᵀ A_00⁻¹ r_0 − [r_G; 0], m = |G| + |R|
(the capacitance-matrix method; Hager, SIAM Review 31, 1989). Building it costs m triangular solves, done at
once as one multi-column solve; each right-hand side then costs one triangular solve and O(n m) dense work.
The result is the exact solution of the new system to rounding — nothing is iterated or relaxed.

A is symmetric (the finite-volume operator), which the elimination uses (A_G0 = A_0Gᵀ).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as la
import scipy.sparse as sp
from scipy.sparse.linalg import splu

#: Largest border m = |G| + |R| solved through the Schur system before a new factorization pays. Measured at
#: 128 × 32 (3,840 unknowns): a SuperLU factorization of the film system costs as much as ~40 single-column
#: triangular solves, and a 32-column solve plus the dense m × m work stays below half of that.
MAX_BORDER = 32


def factorize(matrix: sp.spmatrix):
    """Sparse LU of a film matrix.

    The operator is symmetric with a dominant diagonal, so SuperLU's symmetric mode (diagonal pivots, an
    ordering of A + Aᵀ) applies: measured at 96×24 it fills 3× less than COLAMD and factorizes 30 % faster.
    """
    return splu(sp.csc_matrix(matrix), permc_spec="MMD_AT_PLUS_A", options={"SymmetricMode": True})


@dataclass(frozen=True, eq=False)
class FilmFactor:
    """A solver for A_FF x = r on the film set ``film`` of a symmetric matrix A (n × n).

    matrix : the matrix A (sparse; a bordered factor is built only on the same object); film : (n,) bool;
    base : indices of the factorized set F0; lu : SuperLU of A[F0][:, F0]; added : indices of G; removed :
    positions of R within ``base``; border : A_0G, dense (n0 × |G|); z : A_00⁻¹ [A_0G, E_R] (n0 × m); schur :
    LU of the m × m Schur matrix (None when m = 0); factorizations : sparse factorizations made to build it
    (0 when it reused a base); solves : triangular solve columns spent building it.
    """

    matrix: sp.spmatrix
    film: np.ndarray
    base: np.ndarray
    lu: object
    added: np.ndarray
    removed: np.ndarray
    border: np.ndarray | None
    z: np.ndarray | None
    schur: tuple | None
    factorizations: int
    solves: int

    @property
    def n(self) -> int:
        return self.film.size

    @property
    def border_size(self) -> int:
        return int(self.added.size + self.removed.size)

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        """x with A_FF x_F = rhs_F and x = 0 outside the film set; ``rhs`` is (n,) or (n, k) over all unknowns
        (k right-hand sides solved at once)."""
        rhs = np.asarray(rhs, float)
        u = self.lu.solve(rhs[self.base])
        out = np.zeros(rhs.shape)
        if self.schur is None:
            out[self.base] = u
            return out
        g = self.added.size
        t = np.concatenate([self.border.T @ u - rhs[self.added], u[self.removed]])
        y = la.lu_solve(self.schur, t, check_finite=False)
        x0 = u - self.z @ y
        x0[self.removed] = 0.0  # the constraint x_R = 0 holds to rounding; make it exact
        out[self.base] = x0
        out[self.added] = y[:g]
        return out


def factor_film(matrix: sp.spmatrix, film: np.ndarray, previous: FilmFactor | None = None) -> FilmFactor:
    """A :class:`FilmFactor` of ``matrix`` (symmetric; CSR is fastest to slice) on ``film`` (n,) bool.

    With ``previous`` (a factor of the same matrix object) whose base differs from ``film`` by at most
    :data:`MAX_BORDER` nodes, its factorization is reused through the bordered system; otherwise ``film`` is
    factorized.
    """
    film = np.asarray(film, bool)
    if previous is not None and previous.matrix is matrix:
        in_base = np.zeros(film.size, bool)
        in_base[previous.base] = True
        added = np.flatnonzero(film & ~in_base)
        removed_nodes = np.flatnonzero(in_base & ~film)
        if added.size + removed_nodes.size <= MAX_BORDER:
            return _bordered(matrix, film, previous, added, removed_nodes)
    base = np.flatnonzero(film)
    # The whole set (Gumbel, the unconstrained start) needs no slicing: sparse fancy indexing costs more than the
    # factorization of a small grid.
    lu = factorize(matrix if base.size == film.size else matrix.tocsr()[base][:, base])
    empty = np.zeros(0, np.int64)
    return FilmFactor(matrix, film, base, lu, empty, empty, None, None, None, factorizations=1, solves=0)


def _bordered(
    matrix: sp.csr_matrix, film: np.ndarray, previous: FilmFactor, added: np.ndarray, removed_nodes: np.ndarray
) -> FilmFactor:
    base, lu = previous.base, previous.lu
    n0 = base.size
    removed = np.searchsorted(base, removed_nodes)
    g, k = added.size, removed.size
    if g + k == 0:
        return FilmFactor(matrix, film, base, lu, added, removed, None, None, None, factorizations=0, solves=0)
    # The added nodes' rows, dense (g ≤ MAX_BORDER rows): A_0G = rows[:, base]ᵀ by symmetry, A_GG = rows[:, added].
    # Slicing rows of a CSR matrix is cheap; slicing its columns is not.
    rows = matrix.tocsr()[added].toarray() if g else np.zeros((0, film.size))
    b = np.zeros((n0, g + k))
    b[:, :g] = rows[:, base].T
    b[removed, g + np.arange(k)] = 1.0
    z = lu.solve(b)
    if z.ndim == 1:
        z = z[:, None]
    schur = b.T @ z
    schur[:g, :g] -= rows[:, added]
    factor = la.lu_factor(schur, check_finite=False)
    border = np.ascontiguousarray(b[:, :g])
    return FilmFactor(matrix, film, base, lu, added, removed, border, z, factor, factorizations=0, solves=g + k)
