"""The film factorization: a banded Cholesky after reverse Cuthill–McKee where it is cheaper, SuperLU otherwise.

Both must give the same solution (the matrix is symmetric positive definite), on the whole film (Gumbel) and on
a film subset (Reynolds), for one and several right-hand sides; the band must be the ring's (about 2 n_z), and a
matrix the band cannot take (not positive definite, or a band too wide) must go to SuperLU.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.sparse.linalg import splu

from hydrobearing.geometry import RotorState
from hydrobearing.reynolds import factor
from hydrobearing.reynolds.assembly import assemble
from hydrobearing.reynolds.factor import BandedCholesky, factorize, principal_submatrix
from hydrobearing.studies.sweep import ELLIPTICAL_OPERATION, paper_case

#: Both factorizations solve the same SPD system; they differ by rounding times the condition number
#: (~1e4–1e5 for these film matrices). Measured: below 1e-13 relative.
SAME_TOL = 1e-11


def _matrix(grid=(64, 16)) -> sp.csc_matrix:
    case = paper_case("elliptical", preload=0.4, grid=grid, cavitation="gumbel", **ELLIPTICAL_OPERATION)
    return assemble(case.problem, RotorState(2.9e-5, 0.0), case.speed).matrix


def _superlu(matrix):
    return splu(sp.csc_matrix(matrix), permc_spec="MMD_AT_PLUS_A", options={"SymmetricMode": True})


@pytest.mark.parametrize("grid", [(64, 16), (128, 32)])
def test_banded_factor_solves_like_superlu(grid):
    matrix = _matrix(grid)
    lu = factorize(matrix)
    assert isinstance(lu, BandedCholesky)
    # The band of a ring of n_theta planes of n_z − 2 unknowns, reordered: about twice a plane.
    assert lu.factor.shape[0] - 1 <= 2 * grid[1]
    rhs = np.random.default_rng(0).normal(size=(matrix.shape[0], 3))
    ref = _superlu(matrix).solve(rhs)
    got = lu.solve(rhs)
    assert np.abs(got - ref).max() <= SAME_TOL * np.abs(ref).max()
    one = lu.solve(rhs[:, 0])
    assert one.shape == (matrix.shape[0],)
    assert np.abs(one - ref[:, 0]).max() <= SAME_TOL * np.abs(ref[:, 0]).max()


def test_banded_factor_on_a_film_subset():
    """A Reynolds film set (a principal submatrix: rows and columns of cavitated nodes dropped)."""
    matrix = _matrix((96, 24))
    keep = np.random.default_rng(1).random(matrix.shape[0]) < 0.6
    sub = principal_submatrix(matrix, keep)
    lu = factorize(sub)
    assert isinstance(lu, BandedCholesky)
    rhs = np.random.default_rng(2).normal(size=sub.shape[0])
    ref = _superlu(sub).solve(rhs)
    assert np.abs(lu.solve(rhs) - ref).max() <= SAME_TOL * np.abs(ref).max()


def test_a_matrix_that_is_not_positive_definite_goes_to_superlu():
    matrix = _matrix().tolil()
    matrix[5, 5] = -matrix[5, 5]  # still nonsingular, no longer positive definite
    matrix = matrix.tocsc()
    lu = factorize(matrix)
    assert not isinstance(lu, BandedCholesky)
    rhs = np.ones(matrix.shape[0])
    assert np.abs(matrix @ lu.solve(rhs) - rhs).max() < 1e-8


def test_a_band_too_wide_goes_to_superlu(monkeypatch):
    monkeypatch.setattr(factor, "MAX_BAND_WORK", 10.0)
    assert not isinstance(factorize(_matrix()), BandedCholesky)


def test_duplicate_entries_are_summed_before_the_band():
    matrix = _matrix().tocoo()
    n = matrix.shape[0]
    # The same matrix with each diagonal entry split into two halves (a non-canonical CSC).
    diag = matrix.row == matrix.col
    rows = np.concatenate([matrix.row, matrix.row[diag]])
    cols = np.concatenate([matrix.col, matrix.col[diag]])
    data = np.concatenate([np.where(diag, matrix.data / 2, matrix.data), matrix.data[diag] / 2])
    by_column = np.lexsort((rows, cols))
    indptr = np.concatenate([[0], np.cumsum(np.bincount(cols, minlength=n))])
    split = sp.csc_matrix((data[by_column], rows[by_column], indptr), shape=(n, n))  # keeps the duplicates
    assert split.nnz > matrix.nnz
    rhs = np.random.default_rng(3).normal(size=n)
    ref = _superlu(matrix).solve(rhs)
    lu = factorize(split)
    # Summed, the diagonal is whole again and the band takes it (unsummed, half diagonals are not positive
    # definite and SuperLU would answer instead).
    assert isinstance(lu, BandedCholesky)
    assert np.abs(lu.solve(rhs) - ref).max() <= SAME_TOL * np.abs(ref).max()


def test_a_layout_is_reused_only_for_its_own_pattern(monkeypatch):
    """Two patterns of the same size forced onto one cache key (a hash collision): the second gets its own
    layout, so both factors are banded and both solve their own matrix."""
    monkeypatch.setattr(factor, "_LAYOUTS", {})
    monkeypatch.setattr(factor, "hash", lambda _: 0, raising=False)
    first = _matrix((64, 16))
    perm = np.random.default_rng(4).permutation(first.shape[0])
    second = sp.csc_matrix(first[perm][:, perm])  # same n and nnz, another pattern
    second.sort_indices()
    assert first.nnz == second.nnz and not np.array_equal(first.indices, second.indices)
    for matrix in (first, second):
        lu = factorize(matrix)
        assert isinstance(lu, BandedCholesky)
        rhs = np.random.default_rng(5).normal(size=matrix.shape[0])
        x = lu.solve(rhs)
        # Backward error of a stable factorization: measured 4e-17 of max|A| max|x|.
        assert np.abs(matrix @ x - rhs).max() <= 1e-12 * abs(matrix).max() * np.abs(x).max()


def _cavitated_arc(matrix_grid, start_deg, stop_deg):
    """A film set: every unknown outside the θ-arc [start, stop) (deg, may wrap through 0) — a Reynolds-like film
    interrupted by cavitated planes."""
    n_theta, n_z = matrix_grid
    theta = (np.arange(n_theta) * 360.0 / n_theta)[:, None] * np.ones((1, n_z - 2))
    arc = (theta - start_deg) % 360.0 < (stop_deg - start_deg) % 360.0
    return ~arc.ravel()


@pytest.mark.parametrize("arc", [(200.0, 300.0), (330.0, 40.0)])
def test_a_film_interrupted_by_cavitated_planes_is_factorized_from_the_cut(arc):
    """The film set numbered from the end of its cavitated arc (also when the film wraps through θ = 0): the band
    is the open ring's, n_z − 2, not the closed ring's 2 n_z; the solution is SuperLU's on the sub-matrix, and a
    diagonal added in the subset's numbering is the sub-matrix's diagonal changed."""
    grid = (96, 24)
    matrix = _matrix(grid)
    keep = _cavitated_arc(grid, *arc)
    lu = factor.subset_band_factor(matrix, keep)
    assert isinstance(lu, BandedCholesky)
    assert lu.factor.shape[0] - 1 == grid[1] - 2
    sub = principal_submatrix(matrix, keep)
    rhs = np.random.default_rng(3).normal(size=(sub.shape[0], 2))
    ref = _superlu(sub).solve(rhs)
    assert np.abs(lu.solve(rhs) - ref).max() <= SAME_TOL * np.abs(ref).max()
    extra = np.random.default_rng(4).random(sub.shape[0]) * sub.diagonal()
    moved = factor.subset_band_factor(matrix, keep, extra)
    ref = _superlu(sub + sp.diags(extra)).solve(rhs)
    assert np.abs(moved.solve(rhs) - ref).max() <= SAME_TOL * np.abs(ref).max()
    # factor_film takes this route for a subset, and counts one factorization
    film = factor.factor_film(factor.symmetric_csr(matrix), keep)
    assert isinstance(film.lu, BandedCholesky) and film.factorizations == 1
    full = np.zeros((matrix.shape[0], 2))
    full[keep] = rhs
    assert np.abs(film.solve(full)[keep] - _superlu(sub).solve(rhs)).max() <= SAME_TOL * np.abs(ref).max()


def test_a_film_set_without_a_cavitated_plane_is_reordered_as_before():
    """Scattered cavitated nodes leave no plane free: cut anywhere, the ring's wrap couplings stay long, so the
    direct route declines and factor_film reorders the sub-matrix (reverse Cuthill–McKee) as before."""
    matrix = _matrix((64, 16))
    keep = np.random.default_rng(1).random(matrix.shape[0]) < 0.8
    assert factor.subset_band_factor(matrix, keep) is None
    film = factor.factor_film(factor.symmetric_csr(matrix), keep)
    sub = principal_submatrix(matrix, keep)
    rhs = np.random.default_rng(2).normal(size=matrix.shape[0])
    ref = _superlu(sub).solve(rhs[keep])
    assert np.abs(film.solve(rhs)[keep] - ref).max() <= SAME_TOL * np.abs(ref).max()
    assert factor.subset_band_factor(matrix, np.ones(matrix.shape[0], bool)) is None  # the whole set: as before
