"""Lund's stability criterion for a rigid rotor on two bearings: a hand-computed case, the half-frequency
whirl limit, and the eigenvalues of the equations of motion at the critical mass."""

from __future__ import annotations

import numpy as np
import pytest

from hydrobearing.dynamics import analytic
from hydrobearing.dynamics.stability import is_stable, kxx_minus_kxy, lund_stability

#: Hand-computed values are exact rationals; only round-off separates them from the code.
EXACT_TOL = 1e-12
#: Short bearing at ε = 0.01: the whirl ratio is 1/2 + O(ε²) (measured 0.50003).
HALF_WHIRL_TOL = 1e-3
#: The eigenvalue test: at m = m_crit the least-damped root of m q̈ + C q̇ + K q = 0 is on the imaginary axis,
#: Re λ / |λ| ~ round-off of a 4×4 eigenproblem with entries spanning ~1e7.
EIGEN_TOL = 1e-8


def test_hand_computed_isotropic_case():
    """K = [[k, q], [−q, k]], C = c I: K_eq = k, γ = q / (c ω), m_crit = k c² / q² (worked by hand with
    k = 2e6 N/m, q = 1e6 N/m, c = 4e3 N·s/m, ω = 500 rad/s: γ = 0.5, m_crit = 32 kg)."""
    k = np.array([[2e6, 1e6], [-1e6, 2e6]])
    c = np.array([[4e3, 0.0], [0.0, 4e3]])
    out = lund_stability(k, c, 500.0)
    assert float(out["equivalent_stiffness"]) == pytest.approx(2e6, rel=EXACT_TOL)
    assert float(out["whirl_ratio"]) == pytest.approx(0.5, rel=EXACT_TOL)
    assert float(out["critical_mass"]) == pytest.approx(32.0, rel=EXACT_TOL)
    assert float(kxx_minus_kxy(k)) == pytest.approx(1e6, rel=EXACT_TOL)
    assert bool(is_stable(k, c, 500.0, 31.9)) and not bool(is_stable(k, c, 500.0, 32.1))


def test_hand_computed_general_case():
    """A non-symmetric case worked by hand: K = [[3, 2], [−1, 4]] MN/m, C = [[2, 1], [1, 3]] kN·s/m, ω = 100:
    K_eq = (3·3 + 4·2 − 2·1 − (−1)·1)·1e9 / 5e3 = 3.2e6; γ² = ((3 − 3.2)(4 − 3.2) + 2)·1e12 / (1e4 · 5e6)
    = 1.84e12 / 5e10 = 36.8 → γ = 6.066; m_crit = 3.2e6 / (36.8 · 1e4) = 8.6957 kg."""
    k = np.array([[3e6, 2e6], [-1e6, 4e6]])
    c = np.array([[2e3, 1e3], [1e3, 3e3]])
    out = lund_stability(k, c, 100.0)
    assert float(out["equivalent_stiffness"]) == pytest.approx(3.2e6, rel=EXACT_TOL)
    assert float(out["whirl_ratio"]) == pytest.approx(np.sqrt(36.8), rel=EXACT_TOL)
    assert float(out["critical_mass"]) == pytest.approx(3.2e6 / 36.8e4, rel=EXACT_TOL)


def test_no_cross_coupling_is_stable_for_any_mass():
    """Diagonal K and C: γ² ≤ 0, no whirl threshold (critical mass +inf, whirl ratio NaN)."""
    out = lund_stability(np.diag([1e6, 3e6]), np.diag([1e3, 2e3]), 300.0)
    assert np.isinf(out["critical_mass"]) and np.isnan(out["whirl_ratio"])
    assert bool(is_stable(np.diag([1e6, 3e6]), np.diag([1e3, 2e3]), 300.0, 1e9))


def test_short_bearing_half_frequency_whirl():
    """Near the centre a plain short bearing whirls at half the rotor speed (the classical oil whirl)."""
    k, c = analytic.short_bearing_coefficients(0.01, 100.0, 1e-4, 100.0)
    assert float(lund_stability(k, c, 100.0)["whirl_ratio"]) == pytest.approx(0.5, abs=HALF_WHIRL_TOL)


def _least_damped_root(mass, k, c):
    """Root of m q̈ + C q̇ + K q = 0 with the largest real part (4×4 state matrix)."""
    a = np.block([[np.zeros((2, 2)), np.eye(2)], [-k / mass, -c / mass]])
    roots = np.linalg.eigvals(a)
    return roots[np.argmax(roots.real)]


@pytest.mark.parametrize("eps", [0.1, 0.3, 0.6])
def test_critical_mass_puts_a_root_on_the_imaginary_axis(eps):
    """Independent of Lund's algebra: with the short-bearing K, C at ε, the rotor mass m_crit makes the
    equations of motion marginally stable, whirling at γ ω; 1 % lighter is stable, 1 % heavier unstable."""
    speed = 200.0
    k, c = analytic.short_bearing_coefficients(eps, 100.0, 1e-4, speed)
    out = lund_stability(k, c, speed)
    m_crit, gamma = float(out["critical_mass"]), float(out["whirl_ratio"])
    root = _least_damped_root(m_crit, k, c)
    assert abs(root.real) / abs(root) < EIGEN_TOL
    assert abs(root.imag) == pytest.approx(gamma * speed, rel=1e-8)
    assert _least_damped_root(0.99 * m_crit, k, c).real < 0
    assert _least_damped_root(1.01 * m_crit, k, c).real > 0


def test_vectorized_over_speeds():
    """Stacks of (n, 2, 2) give (n,) results equal to the one-at-a-time values."""
    eps = np.array([0.1, 0.3, 0.6])
    kc = [analytic.short_bearing_coefficients(e, 100.0, 1e-4, 200.0) for e in eps]
    k = np.stack([a for a, _ in kc])
    c = np.stack([b for _, b in kc])
    out = lund_stability(k, c, np.full(3, 200.0))
    assert out["critical_mass"].shape == (3,)
    for i in range(3):
        one = lund_stability(k[i], c[i], 200.0)
        assert out["critical_mass"][i] == pytest.approx(float(one["critical_mass"]), rel=EXACT_TOL)
    assert kxx_minus_kxy(k).shape == (3,)
