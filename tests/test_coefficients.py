"""Dynamic coefficients K and C: the Ocvirk limit, sign pattern, damping symmetry, the exactness of the
linearization, and the agreement of the two methods on the paper's cases."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hydrobearing.case import solve_case
from hydrobearing.dynamics import analytic
from hydrobearing.dynamics.coefficients import DEFAULT_AMPLITUDE, DynamicCoefficients, dynamic_coefficients
from hydrobearing.reynolds.linearization import force_sensitivity
from hydrobearing.reynolds.loads import film_force
from hydrobearing.reynolds.pressure import solve_pressure
from hydrobearing.studies.sweep import ELLIPTICAL_OPERATION, WORN_OPERATION, paper_case

CAVITATION = ("gumbel", "reynolds")

#: Ocvirk limit at L/D = 1/16 (thin film, Gumbel, 256 × 32): every term within 1 % (issue 3). Measured
#: ≤ 0.32 %, the finite-L/D correction (it falls with L/D below).
OCVIRK_TOL = 0.01
#: Least-squares amplitude used for the method comparison, as a fraction of the clearance: the library
#: default (docs/equilibrium-coefficients.md). With Reynolds cavitation the finite-amplitude fit
#: sees film-rupture nodes switching on and off; at 96 × 24 the elliptical case agrees to 4.4 % at 1e-2,
#: 0.57 % at 1e-3, 0.34 % at 1e-4 and exactly (no node switches) at 3e-5. Gumbel cavitation is smooth: 1e-3
#: already gives < 0.01 %.
LS_AMPLITUDE = DEFAULT_AMPLITUDE
#: The two methods on every term (issue 3).
METHOD_TOL = 0.005
#: The linearization against central differences of the nonlinear force at δ = 1e-6 F: the truncation error
#: is O(δ²) ~ 1e-12 relative, rounding ~1e-16 / 1e-6; 1e-7 leaves room for the solver's own round-off.
LINEARIZATION_TOL = 1e-7
#: Reynolds cavitation solves on the film region only, so the squeeze operator is self-adjoint there:
#: C_xy = C_yx within 1 % (issue 3; measured 0.2 %, the discrete rupture line).
SYMMETRY_TOL = 0.01
#: Over a full period the fit error of the least-squares method is O(a²) (the quadratic terms of the force
#: are orthogonal to sin and cos): the observed order between a = 1e-2 and 3e-3 (Gumbel, smooth) must be 2.
ORDER_TOL = 0.3


def friswell_case(slenderness: float, *, cavitation: str = "gumbel", grid=(256, 32), film="classical"):
    """Friswell et al. ex. 5.5.1 at a given L/D, the load scaled by L³ (short-bearing ε stays 0.2663). θ is
    fine (256) for the thin pressure peak; 32 planes make the trapezoid error of the parabolic axial profile
    ~0.1 %."""
    radius, clearance = 0.05, 1e-4
    length = slenderness * 2 * (radius - clearance)
    return {
        "bearing": {"geometry": "cylindrical", "stator_radius": radius, "clearance": clearance, "length": length},
        "fluid": {"viscosity": 0.1},
        "operation": {"speed": 1500 * math.pi / 30, "load": 525.0 * (length / 0.03) ** 3},
        "grid": {"n_theta": grid[0], "n_z": grid[1]},
        "model": {"film": film, "cavitation": cavitation},
    }


def _ocvirk_reference(data):
    b, op = data["bearing"], data["operation"]
    ref = analytic.short_bearing_equilibrium(
        op["load"],
        b["stator_radius"] - b["clearance"],
        b["clearance"],
        b["length"],
        data["fluid"]["viscosity"],
        op["speed"],
    )
    return analytic.short_bearing_coefficients(ref["eccentricity_ratio"], op["load"], b["clearance"], op["speed"])


def ocvirk_coefficient_errors(slenderness: float, cavitation: str = "gumbel") -> tuple[np.ndarray, np.ndarray]:
    """Relative errors (2×2 each) of K and C against the short-bearing closed forms."""
    data = friswell_case(slenderness, cavitation=cavitation)
    d = solve_case(data).to_dict()
    k_ref, c_ref = _ocvirk_reference(data)
    k, c = np.array(d["stiffness"]), np.array(d["damping"])
    return np.abs(k - k_ref) / np.abs(k_ref), np.abs(c - c_ref) / np.abs(c_ref)


def test_ocvirk_limit_coefficients():
    """At L/D = 1/16 all eight coefficients are within 1 % of Friswell's short-bearing forms (§5.5), signs
    included (a sign error would give a 200 % error)."""
    ek, ec = ocvirk_coefficient_errors(1 / 16)
    assert ek.max() < OCVIRK_TOL, ek
    assert ec.max() < OCVIRK_TOL, ec


def test_ocvirk_coefficient_error_falls_with_slenderness():
    """The largest coefficient error falls from L/D = 0.3 (several percent, docs/conventions.md) to 1/8 to 1/16."""
    worst = [max(e.max() for e in ocvirk_coefficient_errors(s)) for s in (0.3, 1 / 8, 1 / 16)]
    assert worst[0] > worst[1] > worst[2]
    assert worst[0] > 0.03


@pytest.mark.parametrize("cavitation", CAVITATION)
def test_sign_pattern_plain_bearing(cavitation):
    """Friswell's case (L/D = 0.3, curved film): the signs of all eight terms are those of the closed forms:
    K_xx, K_xy, K_yy, C_xx, C_yy > 0; K_yx, C_xy, C_yx < 0."""
    data = friswell_case(0.3, cavitation=cavitation, grid=(96, 24), film="curved")
    d = solve_case(data).to_dict()
    k_ref, c_ref = _ocvirk_reference(data)
    assert np.array_equal(np.sign(d["stiffness"]), np.sign(k_ref))
    assert np.array_equal(np.sign(d["damping"]), np.sign(c_ref))
    assert np.array_equal(np.sign(k_ref), [[1, 1], [-1, 1]])
    assert np.array_equal(np.sign(c_ref), [[1, -1], [-1, 1]])


def test_damping_symmetric_with_reynolds_cavitation():
    """C_xy = C_yx within 1 % for the plain bearing with Reynolds cavitation at L/D = 0.3."""
    c = np.array(solve_case(friswell_case(0.3, cavitation="reynolds", grid=(96, 24))).to_dict()["damping"])
    assert abs(c[0, 1] - c[1, 0]) / abs(c[0, 1]) < SYMMETRY_TOL


def test_gumbel_damping_asymmetry_falls_with_slenderness():
    """With Gumbel cavitation the pressure is solved on the whole film but integrated only where positive, so
    the squeeze operator is not self-adjoint and C_xy ≠ C_yx for a finite bearing (~10 % at L/D = 0.3); the
    asymmetry vanishes in the Ocvirk limit (whose C is symmetric): below 1 % at L/D = 1/16."""

    def asym(s):
        c = np.array(solve_case(friswell_case(s, cavitation="gumbel")).to_dict()["damping"])
        return abs(c[0, 1] - c[1, 0]) / abs(c[0, 1])

    a = [asym(s) for s in (0.3, 1 / 8, 1 / 16)]
    assert a[0] > 0.05  # real, not round-off
    assert a[0] > a[1] > a[2]
    assert a[2] < SYMMETRY_TOL


@pytest.mark.parametrize("cavitation", CAVITATION)
def test_linearization_matches_central_differences(cavitation):
    """The linearized problem is the exact derivative of the discrete force: against central differences of the
    full nonlinear solve (δ = 1e-6 F in position, δ ω in velocity) on the elliptical case. (With Reynolds
    cavitation K and C themselves move the rupture line into the cells, tests/test_rupture.py; this checks the
    node-based linearization the Newton step uses.)"""
    case = paper_case("elliptical", preload=0.4, cavitation=cavitation)
    sol = solve_case(case).solution
    sens = force_sensitivity(sol, discrete=True)
    kc = DynamicCoefficients(-sens.position, -sens.velocity, "perturbation", 0, 0, sens.solves)
    if cavitation == "gumbel":  # no free boundary: the coefficients are this derivative
        assert np.array_equal(dynamic_coefficients(sol, "perturbation").stiffness, kc.stiffness)
    step = 1e-6 * case.bearing.clearance
    k_fd, c_fd = np.empty((2, 2)), np.empty((2, 2))
    for j in range(2):
        e = np.zeros(2)
        e[j] = step

        def force(position_shift, velocity):
            s = solve_pressure(
                sol.problem, sol.position.moved(*position_shift).with_velocity(*velocity), sol.speed, start=sol
            )
            return film_force(s)

        k_fd[:, j] = -(force(e, (0, 0)) - force(-e, (0, 0))) / (2 * step)
        v = e * sol.speed
        c_fd[:, j] = -(force((0, 0), v) - force((0, 0), -v)) / (2 * step * sol.speed)
    assert np.abs(kc.stiffness - k_fd).max() / np.abs(k_fd).max() < LINEARIZATION_TOL
    assert np.abs(kc.damping - c_fd).max() / np.abs(c_fd).max() < LINEARIZATION_TOL


def _paper_solution(name: str, cavitation: str):
    kwargs = {
        "elliptical": dict(geometry="elliptical", preload=0.4, **ELLIPTICAL_OPERATION),
        "worn": dict(geometry="worn", wear_depth=50e-6, **WORN_OPERATION),
        "cylindrical": dict(geometry="cylindrical"),
    }[name]
    geometry = kwargs.pop("geometry")
    return solve_case(paper_case(geometry, cavitation=cavitation, **kwargs)).solution


@pytest.mark.parametrize("cavitation", CAVITATION)
@pytest.mark.parametrize("name", ["elliptical", "worn", "cylindrical"])
def test_least_squares_agrees_with_perturbation(name, cavitation):
    """The paper's harmonic least-squares fit and the linearized equations agree within 0.5 % on every term,
    on the paper's cases at the default grid, with the recommended amplitude. Both differentiate the discrete
    force: with Reynolds cavitation that is the node-based linearization (the perturbation method's K and C
    move the rupture line into the cells, a change of up to ~1 % per term at 128 × 32 that the fit cannot see)."""
    sol = _paper_solution(name, cavitation)
    sens = force_sensitivity(sol, discrete=True)
    ref = DynamicCoefficients(-sens.position, -sens.velocity, "perturbation", 0, 0, sens.solves)
    ls = dynamic_coefficients(sol, "least-squares", amplitude=LS_AMPLITUDE)
    assert ls.pressure_solves == 2 * 16  # 16 samples per period in x, then in y
    assert np.all(np.abs(ls.stiffness - ref.stiffness) <= METHOD_TOL * np.abs(ref.stiffness))
    assert np.all(np.abs(ls.damping - ref.damping) <= METHOD_TOL * np.abs(ref.damping))


def test_least_squares_error_is_second_order_in_amplitude():
    """Gumbel (smooth force): the least-squares error against the linearization falls as a² (elliptical)."""
    sol = _paper_solution("elliptical", "gumbel")
    ref = dynamic_coefficients(sol, "perturbation")
    amplitudes = (1e-2, 3e-3)
    errors = []
    for a in amplitudes:
        ls = dynamic_coefficients(sol, "least-squares", amplitude=a)
        errors.append(np.abs(ls.stiffness - ref.stiffness).max() / np.abs(ref.stiffness).max())
    order = math.log(errors[0] / errors[1]) / math.log(amplitudes[0] / amplitudes[1])
    assert abs(order - 2.0) < ORDER_TOL


def test_perturbation_reuses_the_factorization():
    """The perturbation method costs four triangular solves and no pressure solve or factorization."""
    kc = dynamic_coefficients(_paper_solution("cylindrical", "gumbel"), "perturbation")
    assert (kc.pressure_solves, kc.factorizations, kc.linear_solves) == (0, 0, 4)


def test_dimensionless_coefficients():
    """K̄ = K F / W and C̄ = C F ω / W; in the Ocvirk limit they depend on ε only, so they match the closed
    forms evaluated at unit load, clearance and speed."""
    data = friswell_case(1 / 16)
    result = solve_case(data)
    d = result.to_dict()
    b, op = data["bearing"], data["operation"]
    k_bar, c_bar = np.array(d["stiffness_dimensionless"]), np.array(d["damping_dimensionless"])
    np.testing.assert_allclose(k_bar, np.array(d["stiffness"]) * b["clearance"] / op["load"], rtol=1e-14)
    np.testing.assert_allclose(c_bar, np.array(d["damping"]) * b["clearance"] * op["speed"] / op["load"], rtol=1e-14)
    eps = analytic.short_bearing_equilibrium(
        op["load"],
        b["stator_radius"] - b["clearance"],
        b["clearance"],
        b["length"],
        data["fluid"]["viscosity"],
        op["speed"],
    )["eccentricity_ratio"]
    k_unit, c_unit = analytic.short_bearing_coefficients(eps, 1.0, 1.0, 1.0)
    assert np.abs(k_bar - k_unit).max() / np.abs(k_unit).max() < OCVIRK_TOL
    assert np.abs(c_bar - c_unit).max() / np.abs(c_unit).max() < OCVIRK_TOL
