"""The one-term Galerkin film (dynamics/galerkin_film.py), against what is independent of it.

- The short-bearing limit: Ocvirk's closed forms (dynamics/analytic.py, Friswell et al. section 5.5).
- The two-dimensional finite-difference solver (case.solve_case) on plain, short and worn elliptical bores.
- Central differences of the film force for the implicit derivatives (sharp and smoothed complementarity).
- Reynolds' squeeze operator is symmetric: C̄_xy = C̄_yx for the sharp film.
- Grid convergence of the film's own discretization, with its fitted order.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from film_solver import bore, solver
from hydrobearing.dynamics import analytic, galerkin_film
from hydrobearing.errors import InvalidParameterError
from hydrobearing.surrogates.short_bearing import bore_deviation


def sommerfeld_of(eps: float, ld: float) -> float:
    """S of the short bearing whose equilibrium is at ε (R = 1, F = 1, μ ω = 1)."""
    length = 2.0 * ld
    load = analytic.short_bearing_load(eps, radius=1.0, clearance=1.0, length=length, viscosity=1.0, speed=1.0)
    return length / (math.pi * load)


@pytest.mark.parametrize(("eps", "k_tol", "c_tol"), [(0.3, 0.005, 0.005), (0.6, 0.002, 0.002), (0.85, 0.01, 0.03)])
def test_short_bearing_limit_is_ocvirk(eps, k_tol, c_tol):
    """At L/D = 0.02 the sharp film's equilibrium is Ocvirk's closed form (the one Galerkin term is exact as
    L/D → 0), and its K F / W, C F ω / W are within the stated share of the largest entry. Measured on the
    1° nodes: 0.34 / 0.37 %, 0.11 / 0.10 %, 0.64 / 1.85 % (K / C); on 2° nodes 1.6 / 1.8 %, 1.0 / 1.2 %,
    1.6 / 4.1 %: the derivatives at a fixed active set miss the boundary nodes' switching, an error that falls
    with the node spacing."""
    ld = 0.02
    eq = galerkin_film.equilibrium(bore(), np.array([ld]), np.array([sommerfeld_of(eps, ld)]), smoothing=None)
    assert eq.converged.all()
    assert eq.eccentricity_ratio[0] == pytest.approx(eps, abs=5e-4)
    assert eq.attitude_angle_deg[0] == pytest.approx(math.degrees(analytic.short_bearing_attitude(eps)), abs=0.02)
    k, c = analytic.short_bearing_coefficients(eq.eccentricity_ratio[0], load=1.0, clearance=1.0, speed=1.0)
    assert np.abs(eq.stiffness[0] - k.ravel()).max() < k_tol * np.abs(k).max()
    assert np.abs(eq.damping[0] - c.ravel()).max() < c_tol * np.abs(c).max()


def test_smoothing_is_a_regularization_of_the_reynolds_condition():
    """The smoothed complementarity moves the answer most where the film slopes are small against its width:
    at L/D 1, S 0.3 (ε ≈ 0.36) by less than 0.001 in ε and 1 % in K, C (measured 7e-5, 0.57 %, 0.62 %); on the
    short bearing at light load
    (L/D 0.02, ε 0.3) by 0.014 in ε and 13 % in K (measured) — the surrogate learns the solver's answer
    minus the smoothed film's, so the film need not be exact, only smooth and close."""
    sharp = galerkin_film.equilibrium(bore(), np.array([1.0]), np.array([0.3]), smoothing=None)
    smooth = galerkin_film.equilibrium(bore(), np.array([1.0]), np.array([0.3]))
    assert abs(sharp.eccentricity_ratio[0] - smooth.eccentricity_ratio[0]) < 1e-3
    assert np.abs(sharp.stiffness - smooth.stiffness).max() < 1e-2 * np.abs(sharp.stiffness).max()
    assert np.abs(sharp.damping - smooth.damping).max() < 1e-2 * np.abs(sharp.damping).max()
    s = np.array([sommerfeld_of(0.3, 0.02)])
    sharp = galerkin_film.equilibrium(bore(), np.array([0.02]), s, smoothing=None)
    smooth = galerkin_film.equilibrium(bore(), np.array([0.02]), s)
    assert 0.005 < sharp.eccentricity_ratio[0] - smooth.eccentricity_ratio[0] < 0.03


@pytest.mark.parametrize(
    ("ld", "s", "m", "wear", "angle", "k_tol", "c_tol"),
    [
        (1.0, 0.3, 0.0, 0.0, 0.0, 0.01, 0.01),  # measured 0.30 %, 0.25 %
        (0.25, 0.1, 0.0, 0.0, 0.0, 0.015, 0.03),  # heavy load, short: 0.65 %, 1.96 %
        (0.5, 0.3, 0.5, 0.3, 20.0, 0.01, 0.01),  # elliptical, worn: 0.40 %, 0.27 %
        (1.0, 2.0, 0.3, 0.4, -10.0, 0.025, 0.025),  # light load, deep wear: 1.29 %, 1.30 %
    ],
)
def test_close_to_the_two_dimensional_solver(ld, s, m, wear, angle, k_tol, c_tol):
    """The film (smoothed, as the surrogate uses it) against the finite-difference solver on 128 × 32: ε within
    0.002, φ within 0.5°, each K and C term within the stated share of its matrix's largest entry (about twice
    what was measured, in the comments)."""
    eps, phi, k, c = solver(ld, s, m, wear, angle)
    eq = galerkin_film.equilibrium(bore(m, wear, angle), np.array([ld]), np.array([s]))
    assert eq.converged.all()
    assert eq.eccentricity_ratio[0] == pytest.approx(eps, abs=2e-3)
    assert eq.attitude_angle_deg[0] == pytest.approx(phi, abs=0.5)
    assert np.abs(eq.stiffness[0] - k).max() < k_tol * np.abs(k).max()
    assert np.abs(eq.damping[0] - c).max() < c_tol * np.abs(c).max()


@pytest.mark.parametrize(
    ("ld", "s", "m", "wear", "angle", "tol"),
    [
        (0.667, 0.3, 0.0, 0.0, 10.0, 0.015),  # measured on 96 x 24: K 0.4 %, C 0.7 %
        (0.667, 3.4, 0.18, 0.46, 10.0, 0.015),  # light load, deep wear: 0.5 %, 0.4 %
        (0.667, 1.0, 0.4, 0.2, 10.0, 0.04),  # 2.0 %, 1.3 %
    ],
)
def test_gumbel_film_is_close_to_the_gumbel_solver(ld, s, m, wear, angle, tol):
    """With Gumbel cavitation (the full film, its negative pressure dropped) the film follows the solver's
    ``gumbel`` model, on the main job's bearing geometry (L/D 0.667, wear at 10°): ε within 0.005, φ within
    1°, K and C within the stated share of the matrix maximum; the Reynolds film would miss it by 6–42 %."""
    eps, phi, k, c = solver(ld, s, m, wear, angle, "gumbel")
    eq = galerkin_film.equilibrium(bore(m, wear, angle), np.array([ld]), np.array([s]), cavitation="gumbel")
    assert eq.converged.all()
    assert eq.eccentricity_ratio[0] == pytest.approx(eps, abs=5e-3)
    assert eq.attitude_angle_deg[0] == pytest.approx(phi, abs=1.0)
    assert np.abs(eq.stiffness[0] - k).max() < tol * np.abs(k).max()
    assert np.abs(eq.damping[0] - c).max() < tol * np.abs(c).max()


@pytest.mark.parametrize("smoothing", [None, galerkin_film.SMOOTHING])
def test_derivatives_match_central_differences(smoothing):
    """On a worn elliptical bore (m 0.4, d0/F 0.3, γ 20°) off-centre: ∂f/∂(X, Y) of the implicit derivative
    against central differences of the force (the active set does not change over ± 1e-6)."""
    b = bore(0.4, 0.3, 20.0)
    ld = np.array([0.6])
    x, y = np.array([0.25]), np.array([-0.35])
    _, d_force = galerkin_film.loads(b, ld, x, y, smoothing)
    h = 1e-6
    for k, (dx, dy) in enumerate([(h, 0.0), (0.0, h)]):
        plus, _ = galerkin_film.loads(b, ld, x + dx, y + dy, smoothing)
        minus, _ = galerkin_film.loads(b, ld, x - dx, y - dy, smoothing)
        np.testing.assert_allclose(d_force[0, :, k], (plus - minus)[0] / (2 * h), rtol=1e-5, atol=1e-9)


def test_sharp_film_damping_is_symmetric():
    """Reynolds' squeeze operator is self-adjoint: C̄_xy = C̄_yx on any bore for the sharp film."""
    eq = galerkin_film.equilibrium(bore(0.5, 0.4, 25.0), np.array([0.7]), np.array([0.4]), smoothing=None)
    assert eq.damping[0, 1] == pytest.approx(eq.damping[0, 2], rel=1e-9)


@pytest.mark.parametrize(("ld", "s"), [(0.5, 0.2), (1.0, 0.5), (0.25, 0.1)])
def test_grid_convergence(monkeypatch, ld, s):
    """The sharp film's equilibrium on 90, 180 and 360 nodes: the position converges (ε within 2e-4 and φ
    within 0.05° from 180 to 360 nodes); K̄ and C̄ move by less than 5 % of the largest entry. The derivatives
    at a fixed active set converge at first order and irregularly (where the cavitation boundary falls between
    nodes): from 180 to 360 nodes at L/D 0.25, S 0.1 (ε 0.88) the damping moved 4.7 %, at the others ≤ 0.5 %;
    the surrogate learns the solver's answer minus the film's, so that error is part of what it corrects."""
    answers = []
    for strides in ((4,), (4, 2), (4, 2, 1)):
        monkeypatch.setattr(galerkin_film, "_GRIDS", tuple(galerkin_film.Grid.of(k) for k in strides))
        eq = galerkin_film.equilibrium(bore(), np.array([ld]), np.array([s]), smoothing=None)
        assert eq.converged.all()
        answers.append(eq)
    middle, fine = answers[1], answers[2]
    assert abs(middle.eccentricity_ratio[0] - fine.eccentricity_ratio[0]) < 2e-4
    assert abs(middle.attitude_angle_deg[0] - fine.attitude_angle_deg[0]) < 0.05
    for name in ("stiffness", "damping"):
        a, b = getattr(middle, name)[0], getattr(fine, name)[0]
        assert np.abs(a - b).max() < 0.05 * np.abs(b).max()


def test_converges_at_the_corners_of_the_general_box():
    """Every corner of datasets/general.toml's box (S, L/D, m, d0/F, γ; F/R 1e-3) reaches its equilibrium."""
    corners = np.array(
        np.meshgrid([0.025, 3.6], [0.23, 1.05], [0.0, 0.72], [0.0, 0.53], [-33.0, 33.0], indexing="ij")
    ).reshape(5, -1)
    s, ld, m, wear, angle = corners
    b = bore_deviation(np.full(len(s), 1e-3), m, wear, angle, galerkin_film.bore_angles())
    eq = galerkin_film.equilibrium(b, ld, s)
    assert eq.converged.all()
    assert np.all(eq.min_film > galerkin_film.MIN_FILM)
    assert np.all(np.isfinite(eq.stiffness)) and np.all(np.isfinite(eq.damping))


def test_bad_shapes_are_refused():
    with pytest.raises(InvalidParameterError, match="need bore"):
        galerkin_film.equilibrium(np.zeros((1, 10)), np.array([0.5]), np.array([0.2]))
    with pytest.raises(InvalidParameterError, match="must be > 0"):
        galerkin_film.equilibrium(bore(), np.array([0.0]), np.array([0.2]))
    with pytest.raises(InvalidParameterError, match="cavitation must be one of"):
        galerkin_film.equilibrium(bore(), np.array([0.5]), np.array([0.2]), cavitation="elrod")
