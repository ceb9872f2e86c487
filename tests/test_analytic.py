"""Closed-form bearing references: literature values, integration of the pressure, frame and signs."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import integrate

from hydrobearing.dynamics import analytic as an
from hydrobearing.errors import ContactError, InvalidParameterError, LoadCapacityError

# Friswell et al., Dynamics of Rotating Machines, example 5.5.1 (docs/conventions.md).
FRISWELL = {
    "radius": 0.05,
    "clearance": 1e-4,
    "length": 0.03,
    "viscosity": 0.1,
    "speed": 1500.0 * 2.0 * math.pi / 60.0,
}
FRISWELL_LOAD = 525.0
FRISWELL_EPS = 0.2663
FRISWELL_ATTITUDE_DEG = 70.6
FRISWELL_K = np.array([[12.81, 16.39], [-25.06, 8.815]])  # MN/m
FRISWELL_C = np.array([[232.9, -81.92], [-81.92, 294.9]])  # kN s/m

# Quadrature tolerances: dblquad / quad are asked for 1e-11 relative; at eps = 0.9 the peaked
# integrand leaves ~1e-9 (observed 7e-10 at eps = 0.95).
QUAD_TOL = 1e-8
# Central differences with step 1e-5 c (position) and 1e-5 c omega (velocity): truncation
# ~(1e-5)^2 times the third derivative, ~1e-9 of K and C, round-off ~1e-16 W / (1e-5 c) ~ 1e-11 of K.
FD_TOL = 1e-7
FD_STEP = 1e-5
# Frame checks that should hold to round-off of a 256-node Gauss-Legendre sum.
ROUND_OFF = 1e-12


def _printed(value: float, digits: int) -> float:
    """Round to the number of significant digits printed in the reference."""
    return float(f"{value:.{digits}g}")


def _position(eps: float, angle: float, clearance: float = FRISWELL["clearance"]) -> np.ndarray:
    return eps * clearance * np.array([math.cos(angle), math.sin(angle)])


def _short_forces(position, velocity=(0.0, 0.0), cavitation="gumbel"):
    return an.short_bearing_forces(position, velocity, cavitation=cavitation, **FRISWELL)


# --- Friswell example 5.5.1 -------------------------------------------------------------------------


def test_friswell_example_equilibrium():
    eq = an.short_bearing_equilibrium(FRISWELL_LOAD, **FRISWELL)
    assert _printed(eq["eccentricity_ratio"], 4) == FRISWELL_EPS
    assert _printed(math.degrees(eq["attitude_angle"]), 3) == FRISWELL_ATTITUDE_DEG


def test_friswell_example_coefficients():
    eq = an.short_bearing_equilibrium(FRISWELL_LOAD, **FRISWELL)
    k, c = an.short_bearing_coefficients(
        eq["eccentricity_ratio"], FRISWELL_LOAD, FRISWELL["clearance"], FRISWELL["speed"]
    )
    k_printed = np.vectorize(_printed)(k / 1e6, 4)
    c_printed = np.vectorize(_printed)(c / 1e3, 4)
    np.testing.assert_array_equal(k_printed, FRISWELL_K)
    np.testing.assert_array_equal(c_printed, FRISWELL_C)


# --- frame and signs ------------------------------------------------------------------------------------


@pytest.mark.parametrize("load", [5.0, 525.0, 5e3, 5e4])
def test_equilibrium_in_fourth_quadrant_and_balances_load(load):
    eq = an.short_bearing_equilibrium(load, **FRISWELL)
    x, y = eq["position"]
    assert x > 0 and y < 0
    assert math.atan2(x, -y) == pytest.approx(eq["attitude_angle"], rel=ROUND_OFF)
    assert math.hypot(x, y) == pytest.approx(eq["eccentricity_ratio"] * FRISWELL["clearance"], rel=ROUND_OFF)
    # The integrated film force on the rotor balances a downward load: (0, +W).
    force = _short_forces(eq["position"])
    np.testing.assert_allclose(force, [0.0, load], rtol=0, atol=ROUND_OFF * load)


@pytest.mark.parametrize("eps", [0.1, 0.2663, 0.5, 0.8])
def test_coefficients_equal_finite_differences_of_the_force(eps):
    """K = -df/dq and C = -df/dq_dot from the closed forms and from differencing the integrated force."""
    load = an.short_bearing_load(eps, **FRISWELL)
    eq = an.short_bearing_equilibrium(load, **FRISWELL)
    q0 = eq["position"]
    c, omega = FRISWELL["clearance"], FRISWELL["speed"]
    k_fd, c_fd = np.empty((2, 2)), np.empty((2, 2))
    for j in range(2):
        dq = np.zeros(2)
        dq[j] = FD_STEP * c
        k_fd[:, j] = -(_short_forces(q0 + dq) - _short_forces(q0 - dq)) / (2 * dq[j])
        dv = dq * omega
        c_fd[:, j] = -(_short_forces(q0, dv) - _short_forces(q0, -dv)) / (2 * dv[j])
    k, damping = an.short_bearing_coefficients(eq["eccentricity_ratio"], load, c, omega)
    assert np.abs(k_fd - k).max() < FD_TOL * np.abs(k).max()
    assert np.abs(c_fd - damping).max() < FD_TOL * np.abs(damping).max()
    # The sign pattern of a plain bearing (docs/conventions.md, Friswell section 5.5).
    assert k[0, 0] > 0 and k[1, 1] > 0 and k[1, 0] < 0
    # K_xy = pi a h0 (pi^2 (1 - eps^2)^2 - 16 eps^4) / (eps s) changes sign at eps^2 = pi / (pi + 4).
    assert np.sign(k[0, 1]) == np.sign(math.pi * (1 - eps**2) - 4 * eps**2)
    assert damping[0, 0] > 0 and damping[1, 1] > 0 and damping[0, 1] < 0


def test_force_turns_with_the_rotor_position():
    eps, turn = 0.6, 0.83
    f0 = _short_forces(_position(eps, -1.2))
    f1 = _short_forces(_position(eps, -1.2 + turn))
    rotation = np.array([[math.cos(turn), -math.sin(turn)], [math.sin(turn), math.cos(turn)]])
    np.testing.assert_allclose(f1, rotation @ f0, rtol=0, atol=ROUND_OFF * np.linalg.norm(f0))


def test_centred_rotor_at_rest_carries_nothing():
    np.testing.assert_array_equal(_short_forces((0.0, 0.0)), [0.0, 0.0])


# --- the pressure and its integrals ---------------------------------------------------------------------

# Second differences with relative steps 1e-3: truncation ~1e-6 of the terms, round-off ~1e-10.
PDE_TOL = 1e-5


def test_short_bearing_pressure_solves_its_reynolds_equation():
    c, length, mu, omega = (FRISWELL[k] for k in ("clearance", "length", "viscosity", "speed"))
    position, velocity = np.array([3e-5, -4e-5]), np.array([2e-3, 1e-3])
    theta = np.linspace(0.1, 6.2, 13)[:, None]
    z = np.linspace(0.1, 0.9, 5)[None, :] * length

    def p(th, zz):
        return an.short_bearing_pressure(th, zz, position, velocity, c, length, mu, omega)

    def h(th, t=0.0):
        x, y = position + t * velocity
        return c - x * np.cos(th) - y * np.sin(th)

    dz, dth, dt = 1e-3 * length, 1e-3, 1e-3 * c / np.linalg.norm(velocity)
    p_zz = (p(theta, z + dz) - 2 * p(theta, z) + p(theta, z - dz)) / dz**2
    h_theta = (h(theta + dth) - h(theta - dth)) / (2 * dth)
    h_t = (h(theta, dt) - h(theta, -dt)) / (2 * dt)
    lhs = h(theta) ** 3 / (12 * mu) * p_zz
    rhs = (0.5 * omega * h_theta + h_t) * np.ones_like(z)
    np.testing.assert_allclose(lhs, rhs, rtol=0, atol=PDE_TOL * np.abs(rhs).max())
    assert np.abs(p(theta, length)).max() <= ROUND_OFF * np.abs(p(theta, z)).max()
    assert np.abs(p(theta, 0.0)).max() <= ROUND_OFF * np.abs(p(theta, z)).max()


def _integrated_short_force(position, velocity=(0.0, 0.0), clip=True):
    r, c, length, mu, omega = (FRISWELL[k] for k in ("radius", "clearance", "length", "viscosity", "speed"))

    def integrand(z, theta, component):
        p = float(an.short_bearing_pressure(theta, z, position, velocity, c, length, mu, omega))
        if clip:
            p = max(p, 0.0)
        return -p * r * (math.cos(theta) if component == 0 else math.sin(theta))

    # The clipped integrand has kinks in theta: a raised subdivision limit lets quad resolve them. A
    # component that vanishes (f_x at equilibrium) needs an absolute tolerance, on the natural force scale.
    force_scale = mu * omega * r * length**3 / c**2
    inner = {"epsabs": 1e-12 * force_scale, "epsrel": 1e-11, "limit": 200}
    outer = {"epsabs": 1e-11 * force_scale, "epsrel": 1e-11, "limit": 200}
    return np.array(
        [
            integrate.nquad(integrand, [(0.0, length), (0.0, 2 * math.pi)], args=(k,), opts=[inner, outer])[0]
            for k in range(2)
        ]
    )


@pytest.mark.parametrize("eps", [0.2663, 0.7, 0.9])
def test_load_formula_equals_integrated_pressure(eps):
    eq = an.short_bearing_equilibrium(an.short_bearing_load(eps, **FRISWELL), **FRISWELL)
    force = _integrated_short_force(eq["position"])
    load = an.short_bearing_load(eps, **FRISWELL)
    np.testing.assert_allclose(force, [0.0, load], rtol=0, atol=QUAD_TOL * load)


def test_short_bearing_forces_equal_integrated_pressure_with_squeeze():
    position, velocity = _position(0.5, 2.0), (-3e-3, 5e-3)
    for cavitation, clip in (("gumbel", True), ("none", False)):
        expected = _integrated_short_force(position, velocity, clip=clip)
        got = _short_forces(position, velocity, cavitation=cavitation)
        np.testing.assert_allclose(got, expected, rtol=0, atol=QUAD_TOL * np.linalg.norm(expected))


def test_full_film_short_bearing_force_is_tangential():
    """Uncavitated short bearing: no radial force, tangential pi mu omega R L^3 eps / (2 c^2 s^3)."""
    eps, angle = 0.4, -0.7
    r, c, length, mu, omega = (FRISWELL[k] for k in ("radius", "clearance", "length", "viscosity", "speed"))
    force = _short_forces(_position(eps, angle), cavitation="none")
    n = np.array([math.cos(angle), math.sin(angle)])
    t = np.array([-n[1], n[0]])
    tangential = math.pi * mu * omega * r * length**3 * eps / (2 * c**2 * (1 - eps**2) ** 1.5)
    assert abs(force @ n) < ROUND_OFF * tangential
    assert force @ t == pytest.approx(tangential, rel=ROUND_OFF)


def test_attitude_angle_formula():
    for eps in (0.05, 0.3, 0.9):
        phi = an.short_bearing_attitude(eps)
        assert math.tan(phi) == pytest.approx(math.pi * math.sqrt(1 - eps**2) / (4 * eps), rel=ROUND_OFF)
    assert an.short_bearing_attitude(0.0) == pytest.approx(math.pi / 2)


# --- long bearing ---------------------------------------------------------------------------------------

LONG = {"radius": 0.015, "clearance": 9e-5, "length": 0.02, "viscosity": 0.05449, "speed": 261.8}


def _sommerfeld_pressure(theta, eps, angle):
    """Half-Sommerfeld pressure in the project frame: psi from the thickest film (at angle + pi)."""
    r, c, mu, omega = (LONG[k] for k in ("radius", "clearance", "viscosity", "speed"))
    psi = theta - angle - math.pi
    p = (
        6
        * mu
        * omega
        * r**2
        / c**2
        * eps
        * math.sin(psi)
        * (2 + eps * math.cos(psi))
        / ((2 + eps**2) * (1 + eps * math.cos(psi)) ** 2)
    )
    return max(p, 0.0)


def test_sommerfeld_pressure_solves_the_long_bearing_reynolds_equation():
    """The reference pressure itself: d/dtheta(h^3 dp/dtheta) = 6 mu omega R^2 dh/dtheta.

    With h = c - e cos(theta - angle), the film of a rotor displaced towards ``angle``.
    """
    eps, angle = 0.6, -0.9
    r, c, mu, omega = (LONG[k] for k in ("radius", "clearance", "viscosity", "speed"))

    def h(theta):
        return c - eps * c * np.cos(theta - angle)

    # Inside the positive half (psi in (0, pi)), away from the clip.
    theta = angle + math.pi + np.linspace(0.3, 2.8, 9)
    d = 1e-4

    def flux(th):
        return (
            h(th) ** 3
            * (_sommerfeld_pressure(th + d / 2, eps, angle) - _sommerfeld_pressure(th - d / 2, eps, angle))
            / d
        )

    lhs = np.array([(flux(th + d / 2) - flux(th - d / 2)) / d for th in theta])
    rhs = 6 * mu * omega * r**2 * (h(theta + d) - h(theta - d)) / (2 * d)
    np.testing.assert_allclose(lhs, rhs, rtol=0, atol=PDE_TOL * np.abs(rhs).max())


@pytest.mark.parametrize(("eps", "angle"), [(0.2, -1.0), (0.6, 0.4), (0.9, 2.5)])
def test_long_bearing_forces_equal_integrated_pressure(eps, angle):
    r, length = LONG["radius"], LONG["length"]
    expected = np.array(
        [
            -r
            * length
            * integrate.quad(
                lambda th, f=f: _sommerfeld_pressure(th, eps, angle) * f(th),
                angle,
                angle + 2 * math.pi,
                points=[angle + math.pi],
                epsabs=0,
                epsrel=1e-12,
                limit=200,
            )[0]
            for f in (math.cos, math.sin)
        ]
    )
    got = an.long_bearing_forces(_position(eps, angle, LONG["clearance"]), **LONG)
    np.testing.assert_allclose(got, expected, rtol=0, atol=QUAD_TOL * np.linalg.norm(expected))
    # Its classical components along (towards the centre) and across (with rotation) the line of centres.
    mu, omega, c = LONG["viscosity"], LONG["speed"], LONG["clearance"]
    n = np.array([math.cos(angle), math.sin(angle)])
    t = np.array([-n[1], n[0]])
    radial = 12 * mu * omega * r**3 * length * eps**2 / (c**2 * (2 + eps**2) * (1 - eps**2))
    tangential = 6 * math.pi * mu * omega * r**3 * length * eps / (c**2 * (2 + eps**2) * math.sqrt(1 - eps**2))
    assert -(expected @ n) == pytest.approx(radial, rel=QUAD_TOL)
    assert expected @ t == pytest.approx(tangential, rel=QUAD_TOL)


def test_long_bearing_centred_rotor_carries_nothing():
    np.testing.assert_array_equal(an.long_bearing_forces((0.0, 0.0), **LONG), [0.0, 0.0])


# --- invalid inputs -------------------------------------------------------------------------------------


@pytest.mark.parametrize("eps", [-0.1, 1.0, 1.5, math.nan])
def test_load_refuses_eccentricity_ratio_outside_unit_interval(eps):
    with pytest.raises(InvalidParameterError, match="eccentricity_ratio"):
        an.short_bearing_load(eps, **FRISWELL)


@pytest.mark.parametrize("eps", [-0.1, 1.0])
def test_attitude_refuses_eccentricity_ratio_outside_unit_interval(eps):
    with pytest.raises(InvalidParameterError, match="eccentricity_ratio"):
        an.short_bearing_attitude(eps)


@pytest.mark.parametrize("eps", [0.0, 1.0, 2.0])
def test_coefficients_refuse_eccentricity_ratio_outside_open_unit_interval(eps):
    with pytest.raises(InvalidParameterError, match="eccentricity_ratio"):
        an.short_bearing_coefficients(eps, 525.0, 1e-4, 157.0)


@pytest.mark.parametrize("clearance", [0.0, -1e-4])
def test_non_positive_clearance_is_refused(clearance):
    params = {**FRISWELL, "clearance": clearance}
    calls = [
        lambda: an.short_bearing_load(0.3, **params),
        lambda: an.short_bearing_equilibrium(525.0, **params),
        lambda: an.short_bearing_forces((0.0, 0.0), (0.0, 0.0), **params),
        lambda: an.short_bearing_pressure(0.0, 0.01, (0.0, 0.0), (0.0, 0.0), clearance, 0.03, 0.1, 157.0),
        lambda: an.short_bearing_coefficients(0.3, 525.0, clearance, 157.0),
        lambda: an.long_bearing_forces((0.0, 0.0), **params),
    ]
    for call in calls:
        with pytest.raises(InvalidParameterError, match="clearance"):
            call()


@pytest.mark.parametrize("name", ["radius", "length", "viscosity", "speed"])
def test_non_positive_parameters_are_refused(name):
    with pytest.raises(InvalidParameterError, match=name):
        an.short_bearing_load(0.3, **{**FRISWELL, name: 0.0})


def test_non_positive_load_is_refused():
    with pytest.raises(InvalidParameterError, match="load"):
        an.short_bearing_equilibrium(-1.0, **FRISWELL)


def test_rotor_outside_clearance_is_contact():
    with pytest.raises(ContactError, match="position"):
        _short_forces((1e-4, 0.0))
    with pytest.raises(ContactError, match="position"):
        an.long_bearing_forces((0.0, -2e-4), **{**FRISWELL})


def test_malformed_position_and_velocity_are_refused():
    with pytest.raises(InvalidParameterError, match="position"):
        _short_forces((1e-5,))
    with pytest.raises(InvalidParameterError, match="velocity"):
        _short_forces((1e-5, 0.0), (math.inf, 0.0))


def test_unknown_cavitation_is_refused():
    with pytest.raises(InvalidParameterError, match="cavitation"):
        _short_forces((1e-5, 0.0), cavitation="reynolds")


def test_impossible_load_raises_load_capacity_error():
    with pytest.raises(LoadCapacityError, match="load"):
        an.short_bearing_equilibrium(1e40, **FRISWELL)
