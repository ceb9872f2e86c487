"""Film coefficients: against a high-precision evaluation of the printed closed forms, and their limits."""

from __future__ import annotations

import mpmath
import numpy as np
import pytest

from hydrobearing.errors import InvalidParameterError
from hydrobearing.geometry.rotor import RotorState
from hydrobearing.reynolds import film
from hydrobearing.reynolds.assembly import face_coefficient_derivatives, face_coefficients
from hydrobearing.studies.sweep import paper_case

# The double evaluation starts from the same two floats r_o, r_i as the 60-digit reference, so the only
# errors are its own roundings: h = r_o - r_i is exact, u = h / (r_o + r_i) is rounded twice, and C1, C2
# ~ u^3 then carry ~3 times that plus the series / Horner roundings, a few 1e-16 (measured max 1e-15).
# 1e-12 leaves three decades of margin and is still 1e4 times tighter than the printed formulas in
# double precision manage at h/R = 1e-4 (see test_printed_formulas_fail_in_double_precision).
REL_TOL = 1e-12
# 60 digits: the printed C1 cancels ~2 log10(R/h) + 1 digits (15 at h/R = 1e-7), leaving > 40 correct.
MP_DIGITS = 60
RADII = (0.015, 0.05, 0.2, 1.3)  # m, the paper's bearings and a large one (scale invariance is not assumed)
H_OVER_R = np.logspace(-1, -7, 25)
MU, SPEED = 0.05449, 3.7  # Pa s, m/s


def _printed_formulas(r_o, r_i, mu, surface_speed):
    """C1, C2, C0 exactly as docs/conventions.md prints them, with mpmath numbers (or floats)."""
    m = mpmath if isinstance(r_o, mpmath.mpf) else np
    half = mpmath.mpf(1) / 2 if m is mpmath else 0.5
    lo, li, lr = m.log(r_o), m.log(r_i), m.log(r_o / r_i)
    kappa = (r_o**2 * (lo - half) - r_i**2 * (li - half)) / (r_i**2 - r_o**2)
    c1 = (r_o**2 * lo - r_i**2 * li + (r_o**2 - r_i**2) * (kappa - 1) - 2 * r_o**2 * (lo + kappa - half) * lr) / (
        4 * mu
    )
    c2 = (
        -(r_i**2)
        / (8 * mu)
        * (
            r_o**2
            - r_i**2
            - (r_o**4 - r_i**4) / (2 * r_i**2)
            + (r_o**2 - r_i**2) / (r_i**2 * lr) * (r_o**2 * lr - (r_o**2 - r_i**2) / 2)
        )
    )
    c0 = -surface_speed * r_i * (lr * (1 + r_i**2 / (r_o**2 - r_i**2)) - half)
    return c1, c2, c0


def _reference(r_o: float, r_i: float, mu: float, surface_speed: float) -> np.ndarray:
    with mpmath.workdps(MP_DIGITS):
        args = (mpmath.mpf(r_o), mpmath.mpf(r_i), mpmath.mpf(mu), mpmath.mpf(surface_speed))
        return np.array([float(c) for c in _printed_formulas(*args)])


def _curved(r_o, r_i, model="curved"):
    c1, c2 = film.film_coefficients(r_o, r_i, MU, model=model)
    return np.array([c1, c2, film.couette_coefficient(r_o, r_i, SPEED, model=model)])


@pytest.mark.parametrize("r_i", RADII)
def test_curved_matches_high_precision_printed_formulas(r_i):
    r_o = r_i * (1.0 + H_OVER_R)
    got = _curved(r_o, r_i)
    ref = np.array([_reference(ro, r_i, MU, SPEED) for ro in r_o]).T
    rel = np.abs(got / ref - 1.0)
    assert rel.max() < REL_TOL, f"max relative error {rel.max():.2e}"


def test_curved_matches_for_a_thick_film():
    # Beyond the series range (h/R > 1.33) the closed forms of D and E are used.
    r_i = 0.05
    r_o = r_i * np.array([1.5, 2.0, 2.5, 3.0])
    ref = np.array([_reference(ro, r_i, MU, SPEED) for ro in r_o]).T
    assert np.abs(_curved(r_o, r_i) / ref - 1.0).max() < REL_TOL


# The printed formulas in double precision: terms of size R^2 ln R cancel into C1 ~ h^3 / R, so the
# relative error is ~1e-16 (R/h)^3: ~1e-4 at h/R = 1e-4 (7e-4 observed for R = 0.2 m) and far larger than
# C1 itself at 1e-6 (40 observed). The bounds sit an order of magnitude below that, so the test states
# the failure, not its exact size.
NAIVE_ERROR_AT_1E4 = 1e-5
NAIVE_ERROR_AT_1E6 = 0.5


def test_printed_formulas_fail_in_double_precision():
    r_i = 0.2
    errors = {}
    for t in (1e-4, 1e-6):
        r_o = r_i * (1.0 + t)
        naive = np.array(_printed_formulas(r_o, r_i, MU, SPEED)[:2])
        ref = _reference(r_o, r_i, MU, SPEED)[:2]
        errors[t] = np.abs(naive / ref - 1.0).max()
        assert np.abs(_curved(r_o, r_i)[:2] / ref - 1.0).max() < REL_TOL
    assert errors[1e-4] > NAIVE_ERROR_AT_1E4
    assert errors[1e-6] > NAIVE_ERROR_AT_1E6


# curved / classical - 1 = a h/R + O((h/R)^2): the fitted log-log slope over h/R = 1e-2 .. 1e-6 is 1 up to
# the O(h/R) correction of the first decade (~0.4 %).
SLOPE_TOL = 0.02


@pytest.mark.parametrize("index", [0, 1, 2], ids=["C1", "C2", "C0"])
def test_thin_film_limit_is_first_order(index):
    r_i = 0.05
    t = np.logspace(-2, -6, 9)
    r_o = r_i * (1.0 + t)
    deviation = np.abs(_curved(r_o, r_i)[index] / _curved(r_o, r_i, "classical")[index] - 1.0)
    slope = np.polyfit(np.log(t), np.log(deviation), 1)[0]
    assert abs(slope - 1.0) < SLOPE_TOL


def test_classical_model_formulas():
    r_o, r_i = 0.0501, 0.05
    h = r_o - r_i
    c1, c2 = film.film_coefficients(r_o, r_i, MU, model="classical")
    c0 = film.couette_coefficient(r_o, r_i, SPEED, model="classical")
    np.testing.assert_allclose([c1, c2, c0], [-(h**3) / (12 * MU * r_i), -r_i * h**3 / (12 * MU), -SPEED * h / 2])


def test_coefficients_are_negative():
    r_i = 0.05
    r_o = r_i * (1.0 + np.logspace(-1, -7, 7))
    c1, c2, c0 = _curved(r_o, r_i)
    assert np.all(c1 < 0) and np.all(c2 < 0) and np.all(c0 < 0)


# Series and closed forms of D and E are both accurate to a few 1e-16 near the switch at u = 0.4, so
# the coefficients are continuous there to that level: relative jump between neighbouring floats.
CONTINUITY_TOL = 1e-14


def test_continuous_across_series_threshold():
    r_i = 0.05
    u_switch = film._SERIES_U_MAX
    # r_o such that u = (r_o - r_i) / (r_o + r_i) brackets the switch, a few ulps each side.
    r_o_switch = r_i * (1.0 + u_switch) / (1.0 - u_switch)
    r_o = r_o_switch + np.arange(-4, 5) * np.spacing(r_o_switch)
    u = (r_o - r_i) / (r_o + r_i)
    assert np.any(u < u_switch) and np.any(u >= u_switch)
    values = _curved(r_o, r_i)
    jumps = np.abs(np.diff(values, axis=1) / values[:, 1:])
    assert jumps.max() < CONTINUITY_TOL
    ref = np.array([_reference(ro, r_i, MU, SPEED) for ro in r_o]).T
    assert np.abs(values / ref - 1.0).max() < REL_TOL


def test_zero_film_gives_zero_coefficients():
    c1, c2, c0 = _curved(0.05, 0.05)
    assert c1 == 0.0 and c2 == 0.0 and c0 == 0.0


# Central differences in theta and in time: O(step^2) truncation of sin/cos, ~1e-10 relative.
SQUEEZE_TOL = 1e-8


def test_squeeze_sign_matches_film_thickness_rate():
    r_i, c = 0.05, 1e-4
    position, velocity = np.array([3e-5, -2e-5]), (0.7e-3, -1.3e-3)
    theta = np.linspace(0.0, 2.0 * np.pi, 37)

    def thickness(th, t):
        x, y = position + t * np.asarray(velocity)
        return c - x * np.cos(th) - y * np.sin(th)

    dt, dth = 1e-3, 1e-5
    dh_dt = (thickness(theta, dt) - thickness(theta, -dt)) / (2 * dt)
    d_dtheta = (
        film.squeeze_coefficient(theta + dth, r_i, velocity) - film.squeeze_coefficient(theta - dth, r_i, velocity)
    ) / (2 * dth)
    np.testing.assert_allclose(d_dtheta, -r_i * dh_dt, rtol=0, atol=SQUEEZE_TOL * r_i * np.hypot(*velocity))


def test_squeeze_formula():
    theta = np.array([0.0, np.pi / 2, np.pi, 3 * np.pi / 2])
    got = film.squeeze_coefficient(theta, 0.05, (2.0, 3.0))
    np.testing.assert_allclose(got, 0.05 * np.array([-3.0, 2.0, 3.0, -2.0]), atol=1e-15)


@pytest.mark.parametrize("model", film.FILM_MODELS)
def test_broadcasting(model):
    r_i = 0.05 + 1e-5 * np.arange(4)[None, :]  # (1, 4)
    r_o = 0.0501 + 1e-6 * np.arange(3)[:, None]  # (3, 1)
    mu = np.full((2, 1, 1), MU)  # (2, 1, 1)
    c1, c2 = film.film_coefficients(r_o, r_i, mu, model=model)
    c0 = film.couette_coefficient(r_o, r_i, SPEED, model=model)
    assert c1.shape == c2.shape == (2, 3, 4)
    assert c0.shape == (3, 4)
    assert film.film_thickness(r_o, r_i).shape == (3, 4)
    assert film.squeeze_coefficient(np.zeros((3, 1)), r_i, (1.0, 0.0)).shape == (3, 4)
    # Element-wise: each entry equals the scalar evaluation.
    c1_scalar, _ = film.film_coefficients(float(r_o[2, 0]), float(r_i[0, 3]), MU, model=model)
    assert c1[1, 2, 3] == pytest.approx(float(c1_scalar), rel=1e-15)
    assert np.shape(film.film_coefficients(0.0501, 0.05, MU, model=model)[0]) == ()


def test_film_thickness():
    np.testing.assert_array_equal(film.film_thickness([0.0501, 0.0502], 0.05), [0.0501 - 0.05, 0.0502 - 0.05])


def test_invalid_model_raises():
    with pytest.raises(InvalidParameterError, match="model"):
        film.film_coefficients(0.0501, 0.05, MU, model="thin")
    with pytest.raises(InvalidParameterError, match="model"):
        film.couette_coefficient(0.0501, 0.05, SPEED, model="Curved")


# ---- the analytic derivative in the rotor surface (used by the linearized problems) ----
DERIVATIVE_H_OVER_R = (1e-1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 0.9, 2.0)  # 0.9 and 2.0: beyond the series range of D and E


def _exact_derivative(r_o: float, r_i: float) -> np.ndarray:
    """d(C0, C1, C2)/dr_i of the printed formulas, 60 digits (r_o, r_i the same floats as the double evaluation)."""
    with mpmath.workdps(60):
        ro, mu, u = mpmath.mpf(r_o), mpmath.mpf(MU), mpmath.mpf(SPEED)

        def part(k):
            return mpmath.diff(lambda x: _printed_formulas(ro, x, mu, u)[k], mpmath.mpf(r_i))

        c1, c2, c0 = (part(k) for k in range(3))
        return np.array([float(c0), float(c1), float(c2)])


@pytest.mark.parametrize("r_i", (0.015, 0.2))
def test_curved_derivative_matches_high_precision(r_i):
    """Analytic ∂C/∂r_i equals the 60-digit derivative of the printed formulas to a few units in the last place,
    from thick films to h/R = 1e-6 (the series and the closed-form branches of D and E)."""
    for t in DERIVATIVE_H_OVER_R:
        r_o = r_i * (1.0 + t)
        got = np.array(film.reynolds_coefficients_derivative(r_o, r_i, MU, SPEED))
        ref = _exact_derivative(r_o, r_i)
        assert np.abs(got / ref - 1.0).max() < 1e-12, (t, got, ref)


@pytest.mark.parametrize("model", film.FILM_MODELS)
def test_derivative_matches_central_difference(model):
    """Both models: the analytic derivative against a central difference of reynolds_coefficients in r_i
    (step 1e-6 h: truncation ~1e-12, rounding ~1e-16 R / δ relative)."""
    r_i = 0.015
    h = r_i * np.array([3e-3, 6e-3, 1.2e-2])
    r_o = r_i + h
    step = 1e-6 * h
    plus = np.array(film.reynolds_coefficients(r_o, r_i + step, MU, SPEED, model))
    minus = np.array(film.reynolds_coefficients(r_o, r_i - step, MU, SPEED, model))
    fd = (plus - minus) / (2 * step)
    got = np.array(film.reynolds_coefficients_derivative(r_o, np.full_like(r_o, r_i), MU, SPEED, model))
    assert np.abs(got / fd - 1.0).max() < 1e-6


@pytest.mark.parametrize("cavitation", ("gumbel", "reynolds"))
def test_face_derivatives_match_shifted_faces(cavitation):
    """face_coefficient_derivatives (per unit ΔR_θ) against a central difference of face_coefficients with the
    rotor surface shifted by ±δ at every face, on the paper's elliptical case."""
    case = paper_case("elliptical", preload=0.4, cavitation=cavitation)
    problem, state = case.problem, RotorState(20e-6, -25e-6)
    grid = problem.grid
    delta = 1e-5 * problem.bearing.clearance
    shift = (np.full(grid.shape, delta), np.full((grid.n_theta, grid.n_z - 1), delta))
    plus = face_coefficients(problem, state, case.speed, rotor_shift=shift)
    minus = face_coefficients(problem, state, case.speed, rotor_shift=(-shift[0], -shift[1]))
    got = face_coefficient_derivatives(problem, state, case.speed)
    for name in ("g_theta", "g_z", "c0"):
        fd = (getattr(plus, name) - getattr(minus, name)) / (2 * delta)
        a = getattr(got, name)
        assert np.abs(a - fd).max() <= 1e-7 * np.abs(fd).max(), name
