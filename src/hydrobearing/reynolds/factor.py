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

Between nearby rotor states (the small displacements of the least-squares coefficients) the matrix changes by a
relative amount of the order of the displacement over the film, and an exact factor of the previous matrix is a
preconditioner that conjugate gradients (the film matrices are symmetric positive definite) turn into the new
solution in a few triangular solves instead of a factorization: :class:`IterativeFactor`. It is converged to a
relative residual of :data:`PCG_TOLERANCE` (measured: the solution then agrees with a direct solve to ~1e-15
relative), or not used (:func:`pcg` says so and the caller factorizes).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as la
import scipy.sparse as sp
from scipy.sparse.csgraph import reverse_cuthill_mckee
from scipy.sparse.linalg import splu

#: Largest border m = |G| + |R| solved through the Schur system before a new factorization pays. Building the
#: border costs m triangular solve columns; with the banded factor (:func:`factorize`) each column costs what it
#: costs alone (LAPACK's band solve is column by column) and a factorization only ~10–20 of them, so the border
#: pays for a few nodes only. Measured CPU time per cold-start sample (Reynolds, one core, 16 December, load
#: 1.9–2.1) for MAX_BORDER 8 / 16 / 32: paper's elliptical case at 128 × 32 74.0 / 80.2 / 89.3 ms (16 / 14 / 11
#: factorizations), grooved lemon bore at 64 × 16 34.5 / 35.7 / 40.9 ms, at 128 × 32 63.4 / 64.7 / 65.0 ms.
#: (With SuperLU a factorization cost ~40 columns and 32 was the best choice.)
MAX_BORDER = 8
#: Preconditioned conjugate gradients (:func:`pcg`): the relative residual ‖b − A x‖ / ‖b‖ of a converged column,
#: and the iterations allowed before a factorization pays. Measured on the paper's elliptical case at 64 × 16
#: (the factor at one state preconditioning a state displaced by δ): 2 iterations at δ = 1e-7 F, 4 at 2e-4 F,
#: 8 at 8e-3 F, 15 at 4e-2 F; a factorization there costs ~25 single-column solves. Between the iterates of
#: the equilibrium's Newton method (δ ≳ 1e-4 F, two more right-hand sides for its Jacobian) this did not pay:
#: measured 5–20 % slower per sample than a factorization per iterate, so the equilibrium does not use it.
PCG_TOLERANCE = 1e-14
PCG_MAX_ITERATIONS = 8


#: Largest n·b² (unknowns × squared half-bandwidth after reordering) factorized as a band. The film operator
#: is a 5-point stencil on a ring of n_theta planes of n_z nodes: reordered by reverse Cuthill–McKee its
#: half-bandwidth is about 2 n_z, and LAPACK's banded Cholesky (dpbtrf, O(n b²)) beats SuperLU (O(n^1.5) fill,
#: but a fixed supernodal overhead per call) on every default grid. Measured on the full film matrix, one core,
#: the ordering and the band extraction included (16 December, load 1.8–2.1): 64 × 16 1.4 vs 3.8 ms,
#: 96 × 24 5.7 vs 9.6 ms, 128 × 32 12.2 vs 17.4 ms, 192 × 48 30 vs 62 ms, 256 × 64 45 vs 70 ms; beyond this
#: size (n·b² 2.4e8 at 256 × 64) the band's O(n b²) is left to SuperLU, whose fill grows more slowly.
MAX_BAND_WORK = 3e8


@dataclass(frozen=True, eq=False)
class BandedCholesky:
    """Cholesky factor of a symmetric positive definite matrix in band storage, after a bandwidth-reducing
    reordering: ``solve`` is ``SuperLU.solve``'s contract (rhs (n,) or (n, k))."""

    factor: np.ndarray  # (b + 1, n) lower band of L, LAPACK layout
    order: np.ndarray  # the reordering: row k of the band system is unknown order[k]

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        rhs = np.asarray(rhs, float)
        x = la.cho_solve_banded((self.factor, True), rhs[self.order], check_finite=False)
        out = np.empty_like(x)
        out[self.order] = x
        return out


@dataclass(frozen=True, eq=False)
class _BandLayout:
    """Where the lower triangle of a sparsity pattern goes in band storage after reverse Cuthill–McKee."""

    indptr: np.ndarray  # the pattern it was made for (checked on every cache hit)
    indices: np.ndarray
    order: np.ndarray  # unknown of each band row
    lower: np.ndarray  # bool over the CSC entries: on or below the diagonal after reordering
    offset: np.ndarray  # band row of each kept entry (row − column after reordering)
    column: np.ndarray  # band column of each kept entry
    bandwidth: int


#: Band layouts by sparsity pattern. The Newton iterates of one equilibrium share a pattern (Gumbel: always;
#: Reynolds: once the cavitated set has settled), so the ordering and the index arithmetic, 30–40 % of a
#: banded factorization on the default grids, are done once per pattern.
_LAYOUTS: dict[tuple, _BandLayout] = {}
_MAX_LAYOUTS = 16


def _by_pattern(cache: dict, matrix: sp.spmatrix, build):
    """The entry of ``cache`` for ``matrix``'s sparsity pattern, made by ``build(matrix)`` on a miss (an object with
    ``indptr`` and ``indices`` copies of the pattern); at most :data:`_MAX_LAYOUTS` kept, the oldest dropped."""
    key = (matrix.shape[0], matrix.nnz, hash(matrix.indptr.tobytes()), hash(matrix.indices.tobytes()))
    entry = cache.get(key)
    # A hash hit is checked against the stored pattern: a collision must not reuse another pattern's entry.
    same = entry is not None and np.array_equal(entry.indptr, matrix.indptr)
    if same and np.array_equal(entry.indices, matrix.indices):
        return entry
    entry = build(matrix)
    if len(cache) >= _MAX_LAYOUTS:
        cache.pop(next(iter(cache)))
    cache[key] = entry
    return entry


def _make_layout(matrix: sp.csc_matrix) -> _BandLayout:
    n = matrix.shape[0]
    order = reverse_cuthill_mckee(matrix, symmetric_mode=True)
    rank = np.empty(n, dtype=np.int64)
    rank[order] = np.arange(n)
    col = rank[np.repeat(np.arange(n), np.diff(matrix.indptr))]
    row = rank[matrix.indices]
    lower = row >= col
    offset = row[lower] - col[lower]
    return _BandLayout(
        matrix.indptr.copy(), matrix.indices.copy(), order, lower, offset, col[lower], int(offset.max(initial=0))
    )


def _layout(matrix: sp.csc_matrix) -> _BandLayout:
    return _by_pattern(_LAYOUTS, matrix, _make_layout)


def _banded(matrix: sp.csc_matrix) -> BandedCholesky | None:
    """The banded Cholesky of ``matrix`` (CSC without duplicate entries, symmetric), or None when the band would cost
    more than SuperLU (:data:`MAX_BAND_WORK`) or the matrix is not positive definite (then SuperLU decides)."""
    n = matrix.shape[0]
    layout = _layout(matrix)
    b = layout.bandwidth
    if n * b * b > MAX_BAND_WORK:
        return None
    band = np.zeros((b + 1, n))
    band[layout.offset, layout.column] = matrix.data[layout.lower]
    return _band_cholesky(band, layout.order)


def _band_cholesky(band: np.ndarray, order: np.ndarray) -> BandedCholesky | None:
    """The :class:`BandedCholesky` of a lower band (LAPACK layout) of the system reordered by ``order``, or None
    when it is not positive definite (the caller then leaves it to SuperLU)."""
    try:
        factor = la.cholesky_banded(band, lower=True, check_finite=False)
    except la.LinAlgError:
        return None
    return BandedCholesky(factor, order)


def _cut_order(base: np.ndarray, n: int) -> np.ndarray:
    """Positions within ``base`` (sorted unknowns of an n-unknown ring) in the order that starts after its largest
    gap, cyclically: the natural numbering cut open where the set is interrupted longest."""
    gaps = np.diff(base)
    k = int(np.argmax(gaps)) if gaps.size else -1
    if k < 0 or base[0] + n - base[-1] >= gaps[k]:  # the wrap-around gap is the largest: the natural order
        return np.arange(base.size)
    return np.concatenate([np.arange(k + 1, base.size), np.arange(k + 1)])


@dataclass(frozen=True, eq=False)
class _RingEntries:
    """The lower triangle (row ≥ column, natural numbering) of a symmetric film matrix's CSR pattern."""

    indptr: np.ndarray  # the pattern it was made for (checked on every cache hit)
    indices: np.ndarray
    rows: np.ndarray
    columns: np.ndarray
    position: np.ndarray  # index of each entry in the CSR data
    ring_band: int  # the largest |row − column| below n/2: the ring's bandwidth without its wrap couplings


#: By sparsity pattern, as :data:`_LAYOUTS`: the Newton iterates and the K/C solves of one problem share one.
_RING_ENTRIES: dict[tuple, _RingEntries] = {}


def _make_ring_entries(csr: sp.csr_matrix) -> _RingEntries:
    n = csr.shape[0]
    rows = np.repeat(np.arange(n), np.diff(csr.indptr))
    columns = csr.indices.astype(np.int64)
    position = np.flatnonzero(rows >= columns)
    distance = rows[position] - columns[position]
    return _RingEntries(
        csr.indptr.copy(),
        csr.indices.copy(),
        rows[position],
        columns[position],
        position,
        int(distance[distance < n // 2].max(initial=0)),
    )


def subset_band_factor(matrix: sp.spmatrix, keep: np.ndarray, diagonal: np.ndarray | None = None):
    """Banded Cholesky of A[keep][:, keep] (+ ``diagonal`` added, (|keep|,), in the subset's numbering) of a
    symmetric film matrix, built straight from A's entries, or None where the cut-open ordering does not apply.

    The film matrix is a ring of θ-planes in its natural (C-order) numbering: banded with half-bandwidth about
    n_z but for the couplings between the last and the first plane. A film set with Reynolds cavitation is
    interrupted by cavitated planes; numbered from the end of its longest interruption it is banded with the
    ring's open bandwidth — about what reverse Cuthill–McKee finds (measured at 128 × 32: 30 against 31), without
    extracting the sub-matrix and reordering it. Where the set has no interruption longer than a coupling, the
    cut leaves a long coupling and None is returned: the caller reorders as before (:func:`factorize`).
    """
    n = matrix.shape[0]
    base = np.flatnonzero(keep)
    m = base.size
    if m == 0 or m == n:
        return None
    csr = matrix if sp.isspmatrix_csr(matrix) else symmetric_csr(matrix)
    ring = _by_pattern(_RING_ENTRIES, csr, _make_ring_entries)
    order = _cut_order(base, n)
    rank = np.full(n, -1, dtype=np.int64)
    rank[base[order]] = np.arange(m)
    r, c = rank[ring.rows], rank[ring.columns]
    inside = (r >= 0) & (c >= 0)
    r, c = r[inside], c[inside]
    offset = np.abs(r - c)
    b = int(offset.max(initial=0))
    if b > ring.ring_band or m * b * b > MAX_BAND_WORK:
        return None
    band = np.zeros((b + 1, m))
    band[offset, np.minimum(r, c)] = csr.data[ring.position[inside]]
    if diagonal is not None:
        band[0, rank[base]] += diagonal
    return _band_cholesky(band, order)


def factorize(matrix: sp.spmatrix):
    """Factor of a film matrix (symmetric, positive definite), an object with SuperLU's ``solve``.

    A banded Cholesky after reverse Cuthill–McKee where that is cheaper (:data:`MAX_BAND_WORK`); otherwise
    SuperLU in its symmetric mode (diagonal pivots, an ordering of A + Aᵀ): measured at 96×24 it fills 3× less
    than COLAMD and factorizes 30 % faster.
    """
    if not sp.isspmatrix_csc(matrix):  # (a CSC matrix is used as it is: a copy costs a tenth of the factor)
        matrix = sp.csc_matrix(matrix)
    if not matrix.has_canonical_format:  # the band scatter needs one entry per position
        matrix = matrix.copy()
        matrix.sum_duplicates()
    banded = _banded(matrix)
    if banded is not None:
        return banded
    return splu(matrix, permc_spec="MMD_AT_PLUS_A", options={"SymmetricMode": True})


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

    def solve_counted(self, rhs: np.ndarray) -> tuple[np.ndarray, int, int]:
        """(:meth:`solve`, triangular solve columns, factorizations): one column per right-hand side, none."""
        rhs = np.asarray(rhs, float)
        return self.solve(rhs), 1 if rhs.ndim == 1 else rhs.shape[1], 0

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        """x with A_FF x_F = rhs_F and x = 0 outside the film set; ``rhs`` is (n,) or (n, k) over all unknowns
        (k right-hand sides solved at once)."""
        rhs = np.asarray(rhs, float)
        if self.schur is None and self.base.size == rhs.shape[0]:  # the whole set (Gumbel): no gather, no scatter
            return self.lu.solve(rhs)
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


def symmetric_csr(matrix: sp.spmatrix) -> sp.csr_matrix:
    """``matrix`` (symmetric) as CSR. A CSC matrix's arrays are, read by rows, those of its transpose, which for a
    symmetric matrix is itself: no conversion is made (the assembly's matrices are symmetric to the bit)."""
    if sp.isspmatrix_csc(matrix) and matrix.has_sorted_indices:
        return sp.csr_matrix((matrix.data, matrix.indices, matrix.indptr), shape=matrix.shape)
    return sp.csr_matrix(matrix)


def principal_submatrix(matrix: sp.spmatrix, keep: np.ndarray) -> sp.csc_matrix:
    """A[keep][:, keep] of a symmetric ``matrix`` as CSC (``keep`` (n,) bool), by masking its entries: the same
    matrix as sparse fancy indexing (which costs more than a factorization on the default grids), and, being
    symmetric, its CSR arrays are its CSC arrays."""
    csr = matrix if sp.isspmatrix_csr(matrix) else symmetric_csr(matrix)
    if not csr.has_sorted_indices:
        csr = csr.sorted_indices()
    n = csr.shape[0]
    rows = np.repeat(np.arange(n), np.diff(csr.indptr))
    mask = keep[rows] & keep[csr.indices]
    index = np.cumsum(keep) - 1
    m = int(index[-1] + 1) if n else 0
    indptr = np.zeros(m + 1, dtype=csr.indptr.dtype)
    np.cumsum(np.bincount(index[rows[mask]], minlength=m), out=indptr[1:])
    return sp.csc_matrix((csr.data[mask], index[csr.indices[mask]].astype(csr.indices.dtype), indptr), shape=(m, m))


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
    if base.size == film.size:
        lu = factorize(matrix)
    else:
        lu = subset_band_factor(matrix, film) or factorize(principal_submatrix(matrix, film))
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
    csr = matrix if sp.isspmatrix_csr(matrix) else symmetric_csr(matrix)
    rows = np.zeros((g, film.size))
    for row, node in enumerate(added):  # g ≤ MAX_BORDER rows: a loop costs less than sparse fancy indexing
        start, stop = csr.indptr[node], csr.indptr[node + 1]
        rows[row, csr.indices[start:stop]] = csr.data[start:stop]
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


def pcg(
    matrix: sp.spmatrix,
    film: np.ndarray,
    precondition,
    rhs: np.ndarray,
    *,
    tolerance: float = PCG_TOLERANCE,
    max_iterations: int = PCG_MAX_ITERATIONS,
) -> tuple[np.ndarray, int, bool]:
    """Solve A_FF x_F = rhs_F (x = 0 outside ``film``) by conjugate gradients preconditioned with ``precondition``
    (r → M⁻¹ r over all unknowns, zero outside the film: a :meth:`FilmFactor.solve` of a nearby symmetric positive
    definite matrix on the same set). ``rhs`` is (n,) or (n, k); the k columns iterate together, each until its
    relative residual is below ``tolerance``. Returns (x, triangular solve columns spent, all converged)."""
    rhs = np.asarray(rhs, float)
    vector = rhs.ndim == 1
    b = rhs.reshape(rhs.shape[0], -1)
    out = None if film.all() else ~film
    if out is not None:
        b = np.where(film[:, None], b, 0.0)

    def apply(v: np.ndarray) -> np.ndarray:
        y = matrix @ v
        if out is not None:
            y[out] = 0.0
        return y

    def norms(v: np.ndarray) -> np.ndarray:
        return np.sqrt(np.einsum("ij,ij->j", v, v))

    x = np.zeros_like(b)
    r = b.copy()
    target = tolerance * norms(b)
    done = norms(r) <= target
    solves = 0
    p = None
    rz = None
    for _ in range(max_iterations):
        if done.all():
            break
        active = ~done
        if active.all():
            z = np.reshape(precondition(r), b.shape)
        else:  # converged columns stop: their step is zero from here on
            z = np.zeros_like(b)
            z[:, active] = np.reshape(precondition(r[:, active]), (b.shape[0], -1))
        solves += int(active.sum())
        rz_new = np.einsum("ij,ij->j", r, z)
        p = z if p is None else z + np.where(active, rz_new / np.where(active, rz, 1.0), 0.0) * p
        ap = apply(p)
        alpha = np.where(active, rz_new / np.where(active, np.einsum("ij,ij->j", p, ap), 1.0), 0.0)
        x += alpha * p
        r -= alpha * ap
        rz = np.where(active, rz_new, 1.0)
        done |= norms(r) <= target
    converged = bool(done.all())
    return (x[:, 0] if vector else x), solves, converged


@dataclass(frozen=True, eq=False)
class IterativeFactor:
    """A solver for A_FF x = r on ``film`` of ``matrix`` by :func:`pcg`, preconditioned with ``preconditioner`` (an
    exact :class:`FilmFactor` of a nearby matrix on the same set). ``factorizations`` is 0; ``solves`` counts the
    triangular solve columns spent building it (the preconditioner's border). A right-hand side that does not
    converge (not seen on the steps it is used for) is solved by factorizing A_FF once, counted by
    :meth:`solve_counted`."""

    matrix: sp.spmatrix
    film: np.ndarray
    preconditioner: FilmFactor
    solves: int = 0
    factorizations: int = 0
    _exact: list = field(default_factory=list, repr=False, compare=False)

    @property
    def n(self) -> int:
        return self.film.size

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        return self.solve_counted(rhs)[0]

    def solve_counted(self, rhs: np.ndarray) -> tuple[np.ndarray, int, int]:
        """(x, triangular solve columns, factorizations) for ``rhs`` (n,) or (n, k)."""
        x, solves, converged = pcg(self.matrix, self.film, self.preconditioner.solve, rhs)
        if converged:
            return x, solves, 0
        made = 0
        if not self._exact:
            self._exact.append(factor_film(self.matrix, self.film))
            made = 1
        x, more, _ = self._exact[0].solve_counted(rhs)
        return x, solves + more, made


def exact_factor(factor) -> FilmFactor:
    """The exact :class:`FilmFactor` behind ``factor`` (itself, or an :class:`IterativeFactor`'s preconditioner)."""
    return factor.preconditioner if isinstance(factor, IterativeFactor) else factor


def bordered_only(previous: FilmFactor, film: np.ndarray) -> FilmFactor | None:
    """An exact solver of ``previous.matrix`` on ``film`` that reuses ``previous``'s factorization (bordered), or
    None when the sets differ by more than :data:`MAX_BORDER` nodes (it would need a factorization)."""
    in_base = np.zeros(film.size, bool)
    in_base[previous.base] = True
    changed = int(np.count_nonzero(film != in_base))
    if changed > MAX_BORDER:
        return None
    return factor_film(previous.matrix, film, previous=previous)
