"""Cavitation: one strategy per model, and the registry that maps the ``[model] cavitation`` string to it.

Every model-specific decision lives here; the rest of the package asks the strategy (``problem.cavitation_model``)
and never tests the model's name:

- :meth:`~CavitationModel.solve` — the pressure on the unknowns from the assembled operator;
- :meth:`~CavitationModel.warm_start` — what a nearby solution passes on to the next solve;
- :attr:`~CavitationModel.default_grid` — the grid a case gets when it names none;
- the linearized problems — :meth:`~CavitationModel.solve` returns the set of unknowns (``active``) that the
  kept factor solves; the linearized problems of the coefficients and of the Newton step solve on that set and
  hold the rest at p_cav (zero perturbation);
- :meth:`~CavitationModel.rupture_segments` — where the linearized problem of K and C places the film's free
  boundary inside the cells (:mod:`hydrobearing.reynolds.rupture`); None where the model has no free boundary;
- :attr:`~CavitationModel.clips_solution` — whether the physical field is the linear solution clipped at
  p_cav (the figures then also draw the unclipped solution).

Models:

``"gumbel"`` (:class:`GumbelCavitation`, half-Sommerfeld)
    One linear solve over the whole film; the field is clipped at p_cav where it is integrated. The linearized
    problems use every unknown.
``"reynolds"`` (:class:`ReynoldsCavitation`, Swift–Stieber)
    Find p with p ≥ p_cav, w = A p − b ≥ 0 and (p − p_cav)·w = 0: the discrete obstacle problem whose solution
    has p = p_cav and zero pressure gradient at the film rupture boundary. A is the symmetric M-matrix of
    :mod:`hydrobearing.reynolds.assembly`, for which the primal–dual active-set method (Hintermüller, Ito &
    Kunisch, SIAM J. Optim. 13, 2003; a semismooth Newton method) converges monotonically in a finite number
    of steps, each one sparse solve of the film (non-cavitated) sub-system. It is exact at convergence:
    nothing is relaxed, so the stated tolerance only absorbs rounding. Projected SOR would need thousands of
    sweeps in Python; scipy has no LCP solver. The linearized problems hold the cavitated set fixed; those of K
    and C move the rupture line into the cells, where the complementarity multiplier puts it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from .._checks import check_choice
from .factor import FilmFactor, IterativeFactor, bordered_only, exact_factor, factor_film, pcg, symmetric_csr
from .rupture import RuptureSegments, rupture_segments


@dataclass(frozen=True, eq=False)
class ComplementaritySolution:
    """Result of :func:`solve_complementarity` (arrays over the unknowns of the operator)."""

    pressure: np.ndarray  # (n,) Pa
    film: np.ndarray  # (n,) bool, True where p > p_cav (the unknowns of the final factor)
    factor: FilmFactor  # solves the film sub-system matrix[film][:, film]
    iterations: int
    factorizations: int
    solves: int  # triangular solve columns, including those that built bordered factors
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
    reuse: object | None = None,
) -> ComplementaritySolution:
    """Solve the LCP p ≥ lower, A p − b ≥ 0, complementary, by the primal–dual active-set method.

    ``initial_cavitated`` is a starting cavitated set (n,) bool — e.g. that of a nearby solution; by default
    the set where the unconstrained solution (one extra factorization) is below ``lower``. ``residual`` is
    max(violation of p ≥ lower, violation of w ≥ 0) scaled by max|p − lower| and max|b|.

    Each iteration solves the film system for q = p − lower (A_FF q_F = b_F − lower (A 1)_F, q = 0 on the
    cavitated set). After the first, successive sets differ by a few nodes, and the factorization of an
    earlier set is reused exactly through a bordered system (:mod:`hydrobearing.reynolds.factor`).

    ``reuse`` (with ``initial_cavitated``) is the factor of a nearby solve (another matrix of the same pattern):
    while the film set stays within a border of its factorized set, each iteration's film system is solved by
    conjugate gradients preconditioned with it (:class:`~hydrobearing.reynolds.factor.IterativeFactor`) instead of
    a new factorization; when that does not converge in a few solves the iteration factorizes as without it.
    """
    n = matrix.shape[0]
    csr = symmetric_csr(matrix)
    shifted = rhs - lower * (csr @ np.ones(n))
    factorizations = solves = 0
    factor = None
    if initial_cavitated is None:
        factor = factor_film(matrix, np.ones(n, bool))
        factorizations += 1
        q = factor.solve(shifted)
        solves += 1
        cavitated = q < 0.0
        if not cavitated.any():
            return ComplementaritySolution(
                q + lower, np.ones(n, bool), factor, 0, factorizations, solves, 0.0, True, "no cavitation"
            )
        p_scale = max(float(np.max(np.abs(q))), 1e-300)
    else:
        cavitated = np.asarray(initial_cavitated, bool).copy()
        p_scale = None
    w_scale = max(float(np.max(np.abs(rhs))), 1e-300)

    base = exact_factor(reuse) if (reuse is not None and initial_cavitated is not None) else None
    residual = np.inf
    for iteration in range(1, max_iterations + 1):
        film = ~cavitated
        q = None
        if base is not None:
            pre = bordered_only(base, film)
            if pre is not None:
                x, spent, ok = pcg(csr, film, pre.solve, shifted)
                solves += pre.solves + spent
                if ok:
                    factor, q = IterativeFactor(csr, film, pre, solves=pre.solves), x
            if q is None:
                base = None  # the set or the matrix moved too far: factorize from here on
        if q is None:
            factor = factor_film(csr, film, previous=factor if isinstance(factor, FilmFactor) else None)
            factorizations += factor.factorizations
            solves += factor.solves + 1
            q = factor.solve(shifted)
        p = q + lower
        w = csr @ p - rhs
        if p_scale is None:
            p_scale = max(float(np.max(np.abs(q))), 1e-300)
        violation_p = np.maximum(0.0, -q[film]).max(initial=0.0) / p_scale
        violation_w = np.maximum(0.0, -w[cavitated]).max(initial=0.0) / w_scale
        residual = max(violation_p, violation_w)
        new_cavitated = (cavitated & (w > tolerance * w_scale)) | (film & (q < -tolerance * p_scale))
        if np.array_equal(new_cavitated, cavitated):
            return ComplementaritySolution(
                # A stable active set satisfies both inequalities to within the tolerance by construction.
                p,
                film,
                factor,
                iteration,
                factorizations,
                solves,
                residual,
                bool(residual <= tolerance),
                f"active set converged in {iteration} iterations",
            )
        cavitated = new_cavitated
    # ``film`` is the set the last factor was made for (``cavitated`` already holds the next iterate's).
    return ComplementaritySolution(
        p,
        film,
        factor,
        max_iterations,
        factorizations,
        solves,
        residual,
        False,
        f"active set not converged after {max_iterations} iterations (residual {residual:.3g})",
    )


@dataclass(frozen=True, eq=False)
class CavitationSolve:
    """What a strategy's solve returns (arrays over the unknowns of the operator, read-only).

    raw_pressure : (n,) Pa — the linear solution (Gumbel) or the LCP solution (Reynolds)
    pressure : (n,) Pa — the physical field on the unknowns (Gumbel: clipped at p_cav)
    active : (n,) bool — unknowns solved by ``factor``; the linearized problems solve on them
    factor : a :class:`~hydrobearing.reynolds.factor.FilmFactor` solving ``matrix[active][:, active]``
    iterations, factorizations : work counts; solves : triangular solve columns; residual, converged, message :
    outcome
    """

    raw_pressure: np.ndarray
    pressure: np.ndarray
    active: np.ndarray
    factor: object
    iterations: int
    factorizations: int
    solves: int
    residual: float
    converged: bool
    message: str


class CavitationModel:
    """Interface of a cavitation strategy (stateless; one shared instance per model in :data:`CAVITATION_MODELS`).

    name : the ``[model] cavitation`` string; default_grid : (n_theta, n_z) for a case that names no grid;
    clips_solution : True when the physical field is the linear solution clipped at p_cav;
    coefficients_refactorize : see below.
    """

    name: str = ""
    default_grid: tuple[int, int] = (0, 0)
    clips_solution: bool = False
    #: True when K and C factorize a matrix of their own (the rupture line within the cell) instead of solving
    #: against the equilibrium's final factor, which then need not be exact.
    coefficients_refactorize: bool = False
    #: The equilibrium starts from one on a grid 4× coarser each way when the user's grid has at least this many
    #: times its nodes (:func:`~hydrobearing.dynamics.equilibrium.coarse_problem`). Measured per cold-start sample
    #: (one core, 16 December, load 0.3–1.3): Gumbel, elliptical m = 0.4, loses at 4× (64 × 16: 73 vs 68 ms) and
    #: at 6.25× (80 × 20: 49.3 vs 46.8 ms), pays from 8× (grooved lemon bore, 96 × 24: 125 vs 193 ms).
    coarse_start_ratio: float = 8.0

    def solve(
        self,
        matrix: sp.csc_matrix,
        rhs: np.ndarray,
        p_cav: float,
        *,
        tolerance: float,
        max_iterations: int,
        start: object | None = None,
        reuse: object | None = None,
    ) -> CavitationSolve:
        """Pressure on the unknowns of ``matrix`` p = ``rhs`` under this model; ``start`` is what
        :meth:`warm_start` returned for a nearby solution (None: a cold start); ``reuse``, the factor of a nearby
        solution of the same problem, may precondition an iterative solve instead of a new factorization (the
        result's ``factor`` is then an :class:`~hydrobearing.reynolds.factor.IterativeFactor`)."""
        raise NotImplementedError

    def warm_start(self, solution: object, problem: object) -> object | None:
        """What ``solution`` (a :class:`~hydrobearing.reynolds.pressure.PressureSolution`, possibly on another
        grid of the same bearing) hands to the next solve of ``problem`` nearby; None when nothing helps."""
        return None

    def rupture_segments(self, solution: object) -> RuptureSegments | None:
        """The θ-segments of ``solution`` whose free boundary the linearized problem of K and C places inside the
        cell (:mod:`hydrobearing.reynolds.rupture`); None when the model's linearization has no free boundary."""
        return None


def _frozen(solve: CavitationSolve) -> CavitationSolve:
    for a in (solve.raw_pressure, solve.pressure, solve.active):
        a.setflags(write=False)
    return solve


class GumbelCavitation(CavitationModel):
    """Half-Sommerfeld: solve over the whole film, clip at p_cav where integrated (the seed paper's model)."""

    name = "gumbel"
    #: From the grid study in docs/equilibrium-coefficients.md (benchmarks/sample.py): the coarsest grid at
    #: which ε, φ and every coefficient (each against the largest entry of its matrix) are within 1 % of the grid
    #: four times finer in each direction, on the paper's three cases.
    default_grid = (64, 16)
    clips_solution = True

    def solve(self, matrix, rhs, p_cav, *, tolerance, max_iterations, start=None, reuse=None):
        film = np.ones(matrix.shape[0], bool)
        spent, factorizations, raw = 0, 0, None
        if reuse is not None:
            base = exact_factor(reuse)
            if base.film.all() and base.border_size == 0:
                x, spent, ok = pcg(matrix, film, base.solve, rhs)
                if ok:
                    factor, raw = IterativeFactor(matrix, film, base), x
        if raw is None:
            factor = factor_film(matrix, film)
            factorizations, spent = 1, spent + 1
            raw = factor.solve(rhs)
        return _frozen(
            CavitationSolve(
                raw_pressure=raw,
                pressure=np.maximum(raw, p_cav),
                active=film,
                factor=factor,
                iterations=0,
                factorizations=factorizations,
                solves=spent,
                residual=0.0,
                converged=True,
                message="linear solve (Gumbel cavitation applied to the integrated pressure)",
            )
        )


class ReynoldsCavitation(CavitationModel):
    """Swift–Stieber: the linear complementarity problem, solved by the primal–dual active-set method."""

    name = "reynolds"
    coefficients_refactorize = True
    #: The coarse start also hands over its cavitated set, so it pays earlier: at 6.25× (80 × 20) 54.5 vs 68.8 ms
    #: on the grooved lemon bore and 58.6 vs 68.7 ms on the elliptical case; at 4× (64 × 16) it loses, 49.1 vs
    #: 46.9 and 53.5 vs 52.0 ms.
    coarse_start_ratio = 6.0
    #: From the same grid study and the general surrogate's hidden points (docs/equilibrium-coefficients.md): with
    #: K and C's rupture line within the cell the paper's cases pass from 80 × 20, but over the general domain a
    #: thin film (ε ≈ 0.94) is 14 % off at 96 × 24 and within 1.9 % at 128 × 32.
    default_grid = (128, 32)
    clips_solution = False

    def solve(self, matrix, rhs, p_cav, *, tolerance, max_iterations, start=None, reuse=None):
        lcp = solve_complementarity(
            matrix,
            rhs,
            p_cav,
            tolerance=tolerance,
            max_iterations=max_iterations,
            initial_cavitated=start,
            reuse=reuse,
        )
        return _frozen(
            CavitationSolve(
                raw_pressure=lcp.pressure,
                pressure=lcp.pressure,
                active=lcp.film,
                factor=lcp.factor,
                iterations=lcp.iterations,
                factorizations=lcp.factorizations,
                solves=lcp.solves,
                residual=lcp.residual,
                converged=lcp.converged,
                message=lcp.message,
            )
        )

    def rupture_segments(self, solution):
        return rupture_segments(solution)

    def warm_start(self, solution, problem):
        # The cavitated set of a nearby solution: near an equilibrium or a small perturbation it differs by a
        # few nodes, so the active-set iteration converges in one or two steps instead of three to five, and
        # those steps reuse the first factorization (a bordered solve).
        old = solution.problem
        if old is problem or old == problem:
            return ~np.asarray(solution.active)
        # Another grid (the nested-iteration start): the nearest node's state, which misses the rupture line by
        # at most a coarse cell — the active-set iteration moves it from there. Axially the nearest *interior*
        # node: the coarse end rows are prescribed, and read as film they would put film nodes into every
        # cavitated plane, which the film factorization's cut ordering needs whole (factor.subset_band_factor).
        cavitated = np.zeros(old.grid.size, bool)
        cavitated[old.pattern.free >= 0] = ~np.asarray(solution.active)
        cavitated = cavitated.reshape(old.grid.shape)
        grid = problem.grid
        j = np.rint(grid.theta / old.grid.dtheta).astype(int) % old.grid.n_theta
        i = np.clip(np.rint(grid.z / old.grid.dz).astype(int), 1, old.grid.n_z - 2)
        return cavitated[j][:, i].ravel()[problem.pattern.free >= 0]


#: The registry: ``[model] cavitation`` string → strategy. A new model is one class and one entry here.
CAVITATION_MODELS: dict[str, CavitationModel] = {m.name: m for m in (GumbelCavitation(), ReynoldsCavitation())}
#: The seed paper's model, the default of :class:`~hydrobearing.reynolds.options.ModelOptions`.
DEFAULT_CAVITATION = GumbelCavitation.name


def cavitation_model(name: str) -> CavitationModel:
    """The strategy registered under ``name``; refuses an unknown name with the list of valid ones."""
    return CAVITATION_MODELS[check_choice("cavitation", name, CAVITATION_MODELS)]
