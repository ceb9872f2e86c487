"""The film with n axial Galerkin terms (dynamics/galerkin_terms.py), against what is independent of it.

- One term is the batched one-term film (dynamics/galerkin_film.py, sharp): another implementation (sparse
  solves, its own active set, central differences where that one differentiates implicitly).
- The short-bearing limit: Ocvirk's closed forms (dynamics/analytic.py), for every number of terms.
- The two-dimensional finite-difference solver: more axial terms come closer at a worn elliptical bore where
  the one-term film's pressure zones part and the real film's do not.
- Reynolds' squeeze operator is symmetric: C̄_xy = C̄_yx.
- K and C are implicit derivatives: they must be the force's central differences.
- Smoothed, one term is the batched film's smoothed answer, and four terms come closer to the solver too.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from film_solver import bore, solver, worst
from hydrobearing.dynamics import analytic, galerkin_film, galerkin_terms
from hydrobearing.errors import InvalidParameterError


@pytest.mark.parametrize(
    ("ld", "s", "m", "wear", "angle"),
    [(1.0, 0.3, 0.0, 0.0, 0.0), (0.5, 0.3, 0.5, 0.3, 20.0), (0.74, 0.18, 0.7, 0.41, 29.0)],
)
def test_one_term_is_the_batched_film(ld, s, m, wear, angle):
    b = bore(m, wear, angle)
    one = galerkin_film.equilibrium(b, np.array([ld]), np.array([s]), smoothing=None)
    ours = galerkin_terms.equilibrium(b[0], ld, s, terms=1)
    assert ours.eccentricity_ratio == pytest.approx(one.eccentricity_ratio[0], abs=1e-7)
    assert ours.attitude_angle_deg == pytest.approx(one.attitude_angle_deg[0], abs=1e-5)
    assert worst(ours.stiffness, one.stiffness[0]) < 1e-5
    assert worst(ours.damping, one.damping[0]) < 1e-5
    assert ours.min_film == pytest.approx(one.min_film[0], abs=1e-9)


@pytest.mark.parametrize(
    ("ld", "s", "m", "wear", "angle"),
    [(1.0, 0.3, 0.0, 0.0, 0.0), (0.5, 0.3, 0.5, 0.3, 20.0), (0.74, 0.18, 0.7, 0.41, 29.0)],
)
def test_one_term_smoothed_is_the_batched_smoothed_film(ld, s, m, wear, angle):
    """The scaled Fischer–Burmeister equations reduce to the one-term film's at n = 1 (another implementation:
    batched, nested grids, cyclic tridiagonal solves)."""
    b = bore(m, wear, angle)
    one = galerkin_film.equilibrium(b, np.array([ld]), np.array([s]))
    ours = galerkin_terms.equilibrium(b[0], ld, s, terms=1, smoothing=galerkin_film.SMOOTHING)
    assert ours.eccentricity_ratio == pytest.approx(one.eccentricity_ratio[0], abs=1e-8)
    assert ours.attitude_angle_deg == pytest.approx(one.attitude_angle_deg[0], abs=1e-6)
    assert worst(ours.stiffness, one.stiffness[0]) < 1e-7
    assert worst(ours.damping, one.damping[0]) < 1e-7


@pytest.mark.parametrize("smoothing", [None, galerkin_film.SMOOTHING])
def test_derivatives_are_the_force_s_central_differences(smoothing):
    """At a worn elliptical bore, three terms: ∂(force)/∂(X, Y, Ẋ/ω, Ẏ/ω) from the factorization against
    central differences of fresh films (step 1e-6: the active set stays)."""
    b, q, h = bore(0.5, 0.4, 25.0)[0], np.array([0.1, -0.4, 0.0, 0.0]), 1e-6
    _, derivative = galerkin_terms._Film(b, 0.7, 3, smoothing).loads(*q)
    for j in range(4):
        e = np.zeros(4)
        e[j] = h
        plus, _ = galerkin_terms._Film(b, 0.7, 3, smoothing).loads(*(q + e))
        minus, _ = galerkin_terms._Film(b, 0.7, 3, smoothing).loads(*(q - e))
        assert np.abs((plus - minus) / (2 * h) - derivative[:, j]).max() < 1e-6 * np.abs(derivative).max()


@pytest.mark.parametrize("smoothing", [None, galerkin_film.SMOOTHING])
def test_half_the_nodes_give_nearly_the_same_film(smoothing):
    """180 nodes against 360 (the smoothing's width in units of Δθ² a quarter, so the same in radians): a
    worn elliptical bore, three terms, within 1 % of the matrix maximum and 5e-4 in ε (measured 0.13–0.34 %
    and 1.2–1.4e-4), with fewer factorizations."""
    b = bore(0.5, 0.3, 20.0)[0]
    fine = galerkin_terms.equilibrium(b, 0.5, 0.3, terms=3, smoothing=smoothing)
    coarse = galerkin_terms.equilibrium(
        b, 0.5, 0.3, terms=3, smoothing=None if smoothing is None else smoothing / 4, stride=2
    )
    assert abs(coarse.eccentricity_ratio - fine.eccentricity_ratio) < 5e-4
    assert worst(coarse.stiffness, fine.stiffness) < 0.01
    assert worst(coarse.damping, fine.damping) < 0.01
    assert coarse.solves < fine.solves


def test_four_smoothed_terms_come_closer_to_the_solver_too():
    """The bore of the next test, smoothed as the surrogate's film is: the worst K or C term 7.55 % off the
    solver with one term, 1.74 % with four (measured); asserted: within 2.5 %, at least four times closer."""
    ld, s, m, wear, angle = 0.695, 0.975, 0.271, 0.397, -2.9
    _, _, k, c = solver(ld, s, m, wear, angle)
    b = bore(m, wear, angle)[0]
    one, four = (galerkin_terms.equilibrium(b, ld, s, terms=n, smoothing=galerkin_film.SMOOTHING) for n in (1, 4))
    e1 = max(worst(one.stiffness, k), worst(one.damping, c))
    e4 = max(worst(four.stiffness, k), worst(four.damping, c))
    assert e4 < 0.025, (e1, e4)
    assert e4 < e1 / 4, (e1, e4)


@pytest.mark.parametrize("terms", [2, 3])
def test_short_bearing_limit_is_ocvirk_with_any_number_of_terms(terms):
    """At L/D = 0.02 every term carries the same (1 − ζ²) shape, which is exact as L/D → 0: Ocvirk's ε, φ,
    K̄ and C̄ within what the one-term film meets there (tests/test_galerkin_film.py, ε = 0.6)."""
    eps, ld = 0.6, 0.02
    length = 2.0 * ld
    load = analytic.short_bearing_load(eps, radius=1.0, clearance=1.0, length=length, viscosity=1.0, speed=1.0)
    eq = galerkin_terms.equilibrium(bore()[0], ld, length / (math.pi * load), terms=terms)
    assert eq.eccentricity_ratio == pytest.approx(eps, abs=5e-4)
    assert eq.attitude_angle_deg == pytest.approx(math.degrees(analytic.short_bearing_attitude(eps)), abs=0.02)
    k, c = analytic.short_bearing_coefficients(eq.eccentricity_ratio, load=1.0, clearance=1.0, speed=1.0)
    assert worst(eq.stiffness, k.ravel()) < 0.002
    assert worst(eq.damping, c.ravel()) < 0.002


def test_more_terms_come_closer_to_the_two_dimensional_solver():
    """A worn elliptical bore (L/D 0.695, S 0.975, m 0.27, d0/F 0.40, γ −2.9°, one of the general surrogate's
    hidden points) where the one-term film is 15 % of the matrix maximum off the solver (160 × 40). Against
    the solver on 128 × 32 here (F/R 1e-3), the worst K or C term: 14.5, 7.8, 3.4 and 0.43 % with one to four
    terms (measured); asserted: four terms within 2 %, at least five times closer, ε no further off."""
    ld, s, m, wear, angle = 0.695, 0.975, 0.271, 0.397, -2.9
    eps, _, k, c = solver(ld, s, m, wear, angle)
    b = bore(m, wear, angle)[0]
    one = galerkin_terms.equilibrium(b, ld, s, terms=1)
    four = galerkin_terms.equilibrium(b, ld, s, terms=4)
    e1 = max(worst(one.stiffness, k), worst(one.damping, c))
    e4 = max(worst(four.stiffness, k), worst(four.damping, c))
    assert e4 < 0.02, (e1, e4)
    assert e4 < e1 / 5, (e1, e4)
    assert abs(four.eccentricity_ratio - eps) < abs(one.eccentricity_ratio - eps) + 1e-4


def test_damping_is_symmetric():
    eq = galerkin_terms.equilibrium(bore(0.5, 0.4, 25.0)[0], 0.7, 0.4, terms=3)
    assert eq.damping[1] == pytest.approx(eq.damping[2], abs=1e-6 * np.abs(eq.damping).max())


def test_bad_inputs_are_refused():
    with pytest.raises(InvalidParameterError, match=r"terms must be an integer in 1\.\.8"):
        galerkin_terms.axial_basis(0)
    with pytest.raises(InvalidParameterError, match="bore must be"):
        galerkin_terms.equilibrium(np.zeros(10), 0.5, 0.3)
    with pytest.raises(InvalidParameterError, match="must be > 0"):
        galerkin_terms.equilibrium(bore()[0], 0.0, 0.3)
    with pytest.raises(InvalidParameterError, match=r"stride must be one of \[1, 2, 4\]"):
        galerkin_terms.equilibrium(bore()[0], 0.5, 0.3, stride=3)
    with pytest.raises(InvalidParameterError, match=r"smoothing must be > 0"):
        galerkin_terms.equilibrium(bore()[0], 0.5, 0.3, smoothing=0.0)
    with pytest.raises(InvalidParameterError, match="leaves a film thinner"):
        galerkin_terms.equilibrium(bore()[0], 0.5, 0.3, start=(0.0, -0.99))
