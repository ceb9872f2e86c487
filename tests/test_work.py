"""Work counts of the solver (factorizations, triangular solves), the exactness of the reused factorizations,
and cases that must solve at the user's grid although a coarser start grid cannot represent them.

No timings here (those are in benchmarks/sample.py); counts are deterministic.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.sparse as sp

from hydrobearing.case import solve_case
from hydrobearing.dynamics.coefficients import dynamic_coefficients
from hydrobearing.dynamics.equilibrium import coarse_problem, find_equilibrium
from hydrobearing.reynolds.assembly import assemble
from hydrobearing.reynolds.cavitation import CAVITATION_MODELS, solve_complementarity
from hydrobearing.reynolds.factor import MAX_BORDER, factor_film, factorize
from hydrobearing.reynolds.loads import film_force
from hydrobearing.reynolds.pressure import solve_pressure
from hydrobearing.studies.sweep import ELLIPTICAL_OPERATION, paper_case

#: A bordered solve is exact: it differs from a fresh factorization only by rounding — the film matrix's
#: condition number (~1e4–1e5 here) times 1e-16, plus the Schur elimination's. Measured: 1.8e-11 on a random
#: 60 % film set with a random right-hand side, below 1e-13 on the physical warm start.
EXACT_TOL = 1e-10
#: Sparse factorizations of one cold-start sample (equilibrium + K + C, perturbation) on the paper's elliptical
#: case at each model's default grid. Counted (deterministic): Gumbel 6 (one per pressure solve; K and C reuse
#: the last); Reynolds 16 at 128 × 32 — 6 on the 32 × 8 start grid, 10 on the fine grid — against 27 before the
#: active-set iterations reused their factorization. (It was 12 with a border of up to 32 nodes; with the
#: banded factor a factorization costs less than a 16-node border, and the sample is 17 % faster at 16.)
#: Reynolds' K and C add one: the film matrix with the rupture line inside the cells (reynolds/rupture.py).
FACTORIZATION_BUDGET = {"gumbel": 6, "reynolds": 17}
#: Factorizations of K and C themselves: none for Gumbel (the equilibrium's factor), one for Reynolds.
COEFFICIENT_FACTORIZATIONS = {"gumbel": 0, "reynolds": 1}
#: Newton tolerance of the equilibrium (|f + W| / W), and what a re-solve at the returned position reproduces.
BALANCE_TOL = 1e-8


def _elliptical(cavitation: str, grid=None):
    return paper_case("elliptical", preload=0.4, grid=grid, cavitation=cavitation, **ELLIPTICAL_OPERATION)


@pytest.mark.parametrize("cavitation", CAVITATION_MODELS)
def test_a_sample_stays_within_its_factorization_budget(cavitation):
    case = _elliptical(cavitation)
    assert case.grid.shape == CAVITATION_MODELS[cavitation].default_grid
    eq = find_equilibrium(case.problem, case.speed, case.load)
    kc = dynamic_coefficients(eq.solution)
    assert eq.converged
    assert kc.factorizations == COEFFICIENT_FACTORIZATIONS[cavitation]
    assert eq.factorizations + kc.factorizations <= FACTORIZATION_BUDGET[cavitation]


def test_warm_started_active_set_reuses_one_factorization_exactly():
    """A nearby state: the active set moves by a few nodes over several iterations, all on one factorization,
    and the field is the cold solve's to rounding."""
    case = _elliptical("reynolds", grid=(96, 24))
    base = solve_case(case).solution
    moved = base.state.moved(2e-3 * case.bearing.clearance, -1e-3 * case.bearing.clearance)
    warm = solve_pressure(case.problem, moved, case.speed, start=base)
    cold = solve_pressure(case.problem, moved, case.speed)
    assert warm.converged and cold.converged
    assert warm.iterations >= 2  # the set did change
    assert warm.factorizations == 1
    assert np.array_equal(warm.active, cold.active)
    scale = np.abs(cold.pressure).max()
    assert np.abs(warm.pressure - cold.pressure).max() < EXACT_TOL * scale


def test_bordered_factor_solves_the_new_film_system_exactly():
    """Remove some film nodes and add others (fewer than MAX_BORDER in all): the bordered solve equals a new
    factorization of the new film sub-matrix, and is zero outside the film set."""
    case = _elliptical("reynolds", grid=(64, 16))
    sol = solve_case(case).solution
    op = assemble(case.problem, sol.state, case.speed)
    csr = sp.csr_matrix(op.matrix)
    n = op.n_free
    rng = np.random.default_rng(3)
    first = rng.random(n) < 0.6
    base = factor_film(csr, first)
    second = first.copy()
    flip = rng.choice(n, size=MAX_BORDER, replace=False)
    second[flip] = ~second[flip]
    bordered = factor_film(csr, second, previous=base)
    assert bordered.factorizations == 0 and bordered.border_size == MAX_BORDER
    rhs = rng.standard_normal(n)
    got = bordered.solve(rhs)
    idx = np.flatnonzero(second)
    expected = factorize(csr[idx][:, idx]).solve(rhs[idx])
    assert np.all(got[~second] == 0.0)
    assert np.abs(got[idx] - expected).max() < EXACT_TOL * np.abs(expected).max()
    # One more node than the border allows: a new factorization instead.
    third = second.copy()
    extra = np.flatnonzero(~np.isin(np.arange(n), flip))[0]
    third[extra] = ~third[extra]
    assert factor_film(csr, third, previous=base).factorizations == 1


def test_complementarity_counts_are_reported():
    case = _elliptical("reynolds", grid=(64, 16))
    op = assemble(case.problem, solve_case(case).solution.state, case.speed)
    lcp = solve_complementarity(op.matrix, op.rhs(), 0.0)
    assert lcp.converged
    assert lcp.solves >= lcp.iterations + 1  # one solve per iteration, plus the unconstrained start
    assert 1 <= lcp.factorizations <= lcp.iterations + 1


GROOVE_WIDTH_DEG = 10.0


def _grooved(cavitation: str) -> dict:
    """The lemon bore of the ROSS comparison with 10° supply gaps at 0° and 180°, at 128 × 32: resolved on the
    fine grid (2.8° spacing), narrower than the 32 × 8 start grid's 11.25°."""
    return {
        "bearing": {
            "geometry": "elliptical",
            "stator_radius": 0.015,
            "clearance": 9e-5,
            "length": 0.02,
            "preload": 0.4,
            "grooves": [
                {"angle_deg": 0.0, "width_deg": GROOVE_WIDTH_DEG},
                {"angle_deg": 180.0, "width_deg": GROOVE_WIDTH_DEG},
            ],
        },
        "fluid": {"viscosity": 0.05449},
        "operation": {"speed": 261.8, "load": 100.0},
        "grid": {"n_theta": 128, "n_z": 32},
        "model": {"cavitation": cavitation},
    }


@pytest.mark.parametrize("cavitation", CAVITATION_MODELS)
def test_groove_narrower_than_the_start_grid_solves_at_the_users_grid(cavitation):
    result = solve_case(_grooved(cavitation))
    d = result.to_dict()
    assert d["converged"], d["message"]
    coarse = coarse_problem(result.case.problem)
    assert coarse is not None and coarse.grid.dtheta > math.radians(GROOVE_WIDTH_DEG)
    assert "started from a 32x8 grid" in d["message"]
    # The user's grid keeps the user's groove (not the widened start-grid one): 3–4 nodes of 2.8°.
    covered = result.case.bearing.grooves[0].covers(result.theta)
    assert 3 <= covered.sum() <= 4
    # And the answer is an equilibrium of the user's problem: a position-given solve there balances the load.
    at = solve_pressure(result.case.problem, result.solution.state, result.case.speed)
    load = result.equilibrium.load
    assert np.linalg.norm(film_force(at) + load) / np.linalg.norm(load) < BALANCE_TOL
