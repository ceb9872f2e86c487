"""Work reuse: a nearby factor preconditioning a pressure solve (the least-squares coefficients), the exact
factor kept for the perturbation coefficients, the counts, and a sample (equilibrium + K + C) against the
implementation before this work."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hydrobearing.dynamics.coefficients import dynamic_coefficients
from hydrobearing.dynamics.equilibrium import find_equilibrium
from hydrobearing.geometry import Bearing, Elliptical, Groove
from hydrobearing.reynolds.factor import FilmFactor, IterativeFactor
from hydrobearing.reynolds.fluid import Fluid
from hydrobearing.reynolds.grid import Grid
from hydrobearing.reynolds.linearization import force_sensitivity
from hydrobearing.reynolds.loads import film_force
from hydrobearing.reynolds.options import ModelOptions
from hydrobearing.reynolds.pressure import solve_pressure
from hydrobearing.reynolds.problem import FilmProblem
from hydrobearing.studies.sweep import ELLIPTICAL_OPERATION, paper_case

CAVITATION = ("gumbel", "reynolds")
#: A preconditioned solve is converged to a relative residual of 1e-14: its field agrees with the direct solve
#: to ~1e-15 of its largest value (measured), its force and sensitivities to ~1e-13.
REUSE_TOL = 1e-11
#: K, C, ε and φ against the values of the implementation before this reuse (main at 2219aba: central
#: differences of the film functions, bisected start, a factorization per Newton iterate). Both are converged
#: to |f + W| / W ≤ 1e-10; the Newton path differs, so the equilibria differ by ~1e-10 of the clearance.
BEFORE_TOL = 1e-8
#: Largest change of a K or C term (against its matrix's largest entry) from the node-based to the sub-cell
#: rupture line at 128 × 32: the node-based line's O(Δθ) error (0.2–0.6 % on the paper's cases, measured).
SUBCELL_MOVE = 1e-2
BEFORE = {
    # ε, φ (rad), K (N/m) xx, xy, yx, yy, C (N s/m) xx, xy, yx, yy
    ("gumbel", (64, 16)): (
        0.3253910755655529,
        1.5727582319621825,
        1220026.8054393162,
        6329092.232507711,
        -4583806.077466831,
        5381068.872576982,
        41132.2382972908,
        6939.915970992364,
        3670.836503630663,
        45924.521052312506,
    ),
    ("reynolds", (128, 32)): (
        0.28645098264024954,
        1.4733225421886205,
        1503806.1556373257,
        4781355.7708108835,
        -4347327.854580204,
        6323788.59193893,
        27722.146290188437,
        8629.61883754088,
        8667.687676451693,
        45736.69828801693,
    ),
}


def _case(cavitation, grid=None):
    return paper_case("elliptical", preload=0.4, cavitation=cavitation, grid=grid, **ELLIPTICAL_OPERATION)


@pytest.mark.parametrize("cavitation", CAVITATION)
@pytest.mark.parametrize("step", [1e-6, 1e-4])
def test_reused_factor_solves_the_new_system(cavitation, step):
    """A pressure solve preconditioned with a nearby factor: no factorization, and the same field, force and
    sensitivities as a direct solve of the new system."""
    case = _case(cavitation)
    problem, speed = case.problem, case.speed
    base = find_equilibrium(problem, speed, case.load).solution
    state = base.state.moved(step * problem.bearing.clearance, -0.5 * step * problem.bearing.clearance)
    direct = solve_pressure(problem, state, speed, start=base)
    reused = solve_pressure(problem, state, speed, start=base, reuse_factor=True)
    assert isinstance(reused.factor, IterativeFactor) and isinstance(direct.factor, FilmFactor)
    assert reused.factorizations == 0 and reused.solves > 1
    assert np.array_equal(reused.active, direct.active)
    scale = np.abs(direct.pressure).max()
    assert np.abs(reused.pressure - direct.pressure).max() <= REUSE_TOL * scale
    f_d, f_r = film_force(direct), film_force(reused)
    assert np.abs(f_r - f_d).max() <= REUSE_TOL * np.abs(f_d).max()
    # The node-based linearization solves against the kept (here iterative) factor; the sub-cell one of K and C
    # (Reynolds) factorizes its own matrix, from the same field, so it agrees too.
    s_d, s_r = force_sensitivity(direct, discrete=True), force_sensitivity(reused, discrete=True)
    for a, b in ((s_r.position, s_d.position), (s_r.velocity, s_d.velocity)):
        assert np.abs(a - b).max() <= REUSE_TOL * np.abs(b).max()
    assert s_d.solves == 4 and s_r.solves > 4 and s_r.factorizations == 0
    k_d, k_r = force_sensitivity(direct), force_sensitivity(reused)
    for a, b in ((k_r.position, k_d.position), (k_r.velocity, k_d.velocity)):
        assert np.abs(a - b).max() <= REUSE_TOL * np.abs(b).max()


def test_reuse_needs_the_same_problem():
    """A start from another problem (here another grid) passes its cavitated set on, never its factor."""
    case = _case("reynolds")
    coarse = case.problem.on_grid(Grid(64, 16, case.bearing.length))
    start = find_equilibrium(coarse, case.speed, case.load).solution
    s = solve_pressure(case.problem, start.state, case.speed, start=start, reuse_factor=True)
    assert isinstance(s.factor, FilmFactor) and s.factorizations >= 1


def test_a_coarse_cavitated_set_maps_its_cavitated_planes_onto_the_fine_grid():
    """The nested-iteration start hands the coarse cavitated set to the fine grid node by nearest node; the rows
    next to the ends take the nearest *interior* coarse row (the coarse end rows are prescribed, not film), so a
    θ-plane cavitated across the coarse film is cavitated across the fine one and the fine film set is still cut
    open by a whole plane (its band factorization starts from the cut, reynolds/factor.py)."""
    case = _case("reynolds", grid=(128, 32))
    coarse = case.problem.on_grid(Grid(32, 8, case.bearing.length))
    start = find_equilibrium(coarse, case.speed, case.load).solution
    n_t, n_z = coarse.grid.n_theta, coarse.grid.n_z
    coarse_cav = ~np.asarray(start.active).reshape(n_t, n_z - 2)
    whole = coarse_cav.all(axis=1)
    assert whole.any()  # the case has cavitated planes on the coarse grid
    fine_cav = case.problem.cavitation_model.warm_start(start, case.problem).reshape(128, 30)
    fine_whole = fine_cav.all(axis=1)
    nearest = np.rint(case.problem.grid.theta / coarse.grid.dtheta).astype(int) % n_t
    assert np.array_equal(fine_whole, whole[nearest])


@pytest.mark.parametrize("cavitation", CAVITATION)
def test_equilibrium_ends_on_the_factor_its_coefficients_need(cavitation):
    """Gumbel: the equilibrium's solution carries an exact factorization, so K and C cost four triangular solves
    and no factorization. Reynolds: K and C factorize their own matrix (the rupture line within the cell), so the
    last Newton step's solve is preconditioned with the previous factor instead of factorized — the same field
    to 1e-11, one factorization fewer — and K and C cost one. The counts add up over the Newton iterates."""
    case = _case(cavitation)
    eq = find_equilibrium(case.problem, case.speed, case.load)
    kc = dynamic_coefficients(eq.solution)
    if cavitation == "reynolds":
        assert eq.converged and isinstance(eq.solution.factor, IterativeFactor)
        assert (kc.pressure_solves, kc.factorizations, kc.linear_solves) == (0, 1, 4)
        direct = solve_pressure(case.problem, eq.solution.state, case.speed, start=eq.solution)
        scale = np.abs(direct.pressure).max()
        assert np.abs(eq.solution.pressure - direct.pressure).max() <= REUSE_TOL * scale
        fresh = dynamic_coefficients(direct)
        for a, b in ((kc.stiffness, fresh.stiffness), (kc.damping, fresh.damping)):
            assert np.abs(a - b).max() <= REUSE_TOL * np.abs(b).max()
    else:
        assert eq.converged and isinstance(eq.solution.factor, FilmFactor)
        assert (kc.pressure_solves, kc.factorizations, kc.linear_solves) == (0, 0, 4)
    assert eq.factorizations <= eq.pressure_solves * (3 if cavitation == "reynolds" else 1)
    assert eq.linear_solves >= eq.pressure_solves + 2 * eq.iterations


@pytest.mark.parametrize(("cavitation", "grid"), list(BEFORE))
def test_sample_equals_the_implementation_before(cavitation, grid):
    """A cold-start sample (ε, φ, K, C) on the paper's elliptical case at each model's default grid matches the
    values of the previous implementation to 1e-8 relative, term by term. With Reynolds cavitation K and C now
    hold the rupture line inside the cells (tests/test_rupture.py); the node-based linearization they had is
    still the exact derivative of the discrete force and is what is pinned, and the sub-cell K and C differ from
    it by the O(Δθ) error that moved (measured 0.38 % of the matrix's largest entry here)."""
    case = _case(cavitation, grid)
    eq = find_equilibrium(case.problem, case.speed, case.load)
    sens = force_sensitivity(eq.solution, discrete=True)
    got = np.concatenate([[eq.eccentricity_ratio, eq.attitude_angle], -sens.position.ravel(), -sens.velocity.ravel()])
    ref = np.array(BEFORE[(cavitation, grid)])
    assert np.abs(got / ref - 1.0).max() < BEFORE_TOL
    kc = dynamic_coefficients(eq.solution)
    for new, node in ((kc.stiffness, -sens.position), (kc.damping, -sens.velocity)):
        moved = np.abs(new - node).max() / np.abs(node).max()
        if cavitation == "gumbel":
            assert moved == 0.0
        else:
            assert 1e-4 < moved < SUBCELL_MOVE


def test_grooved_bore_sample_reuses_and_ends_exact():
    """The grooved lemon bore (Reynolds, groove edges within the cell) at 96 x 24 (nested-iteration start):
    converged, K and C equal to those of a fresh direct solve at the same state."""
    gap = math.radians(12.0)
    bearing = Bearing(Elliptical(0.015, 90e-6, 0.4), 0.02, (Groove(0.0, gap), Groove(math.pi, gap)))
    problem = FilmProblem(bearing, Fluid(0.05449, 870.0), Grid(96, 24, 0.02), ModelOptions(cavitation="reynolds"))
    eq = find_equilibrium(problem, 261.8, 100.0)
    assert eq.converged
    kc = dynamic_coefficients(eq.solution)
    fresh = dynamic_coefficients(solve_pressure(problem, eq.solution.state, 261.8, start=eq.solution))
    for a, b in ((kc.stiffness, fresh.stiffness), (kc.damping, fresh.damping)):
        assert np.abs(a - b).max() <= REUSE_TOL * np.abs(b).max()


def test_principal_submatrix_and_symmetric_csr_equal_scipy():
    """The masked principal submatrix and the conversion-free CSR equal scipy's fancy indexing and tocsr on the
    grooved operator (groove edges scale some couplings, which must stay symmetric)."""
    from hydrobearing.geometry.rotor import RotorState
    from hydrobearing.reynolds.assembly import assemble
    from hydrobearing.reynolds.factor import principal_submatrix, symmetric_csr

    gap = math.radians(12.0)
    bearing = Bearing(Elliptical(0.015, 90e-6, 0.4), 0.02, (Groove(0.0, gap), Groove(math.pi, gap)))
    problem = FilmProblem(bearing, Fluid(0.05449, 870.0), Grid(64, 16, 0.02), ModelOptions(cavitation="reynolds"))
    matrix = assemble(problem, RotorState(2e-5, -1e-6), 261.8).matrix
    assert abs(matrix - matrix.T).max() == 0.0
    assert (symmetric_csr(matrix) != matrix.tocsr()).nnz == 0
    keep = np.random.default_rng(3).random(matrix.shape[0]) < 0.6
    sub = principal_submatrix(matrix, keep)
    assert sub.format == "csc" and (sub != matrix.tocsr()[keep][:, keep]).nnz == 0


@pytest.mark.parametrize("cavitation", CAVITATION)
def test_least_squares_reuses_the_base_factor(cavitation):
    """The least-squares method's 32 solves reuse the base factor (no factorization) and give the K and C of
    direct solves to 1e-10."""
    from hydrobearing.dynamics import coefficients

    sol = find_equilibrium(_case(cavitation).problem, _case(cavitation).speed, _case(cavitation).load).solution
    reused = dynamic_coefficients(sol, "least-squares")
    assert (reused.pressure_solves, reused.factorizations) == (32, 0)
    plain = coefficients.solve_pressure

    def direct(*args, **kwargs):
        kwargs["reuse_factor"] = False
        return plain(*args, **kwargs)

    coefficients.solve_pressure = direct
    try:
        ref = dynamic_coefficients(sol, "least-squares")
    finally:
        coefficients.solve_pressure = plain
    assert ref.factorizations == 32
    for a, b in ((reused.stiffness, ref.stiffness), (reused.damping, ref.damping)):
        assert np.abs(a - b).max() <= 1e-10 * np.abs(b).max()
