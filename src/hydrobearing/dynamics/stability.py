"""Stability of a rigid rotor on two identical bearings from K and C (Lund's criterion), vectorized.

For a rigid, symmetric rotor of mass 2m on two bearings (m per bearing), the onset of oil whirl is at
(Lund, J. ASME J. Eng. Ind. 1966; Friswell et al., Dynamics of Rotating Machines, §5.5)

    K_eq = (K_xx C_yy + K_yy C_xx − K_xy C_yx − K_yx C_xy) / (C_xx + C_yy)
    γ² = [(K_xx − K_eq)(K_yy − K_eq) − K_xy K_yx] / (ω² (C_xx C_yy − C_xy C_yx))      (whirl ratio γ = Ω/ω)
    m_crit = K_eq / (γ² ω²)

The rotor is stable while m < m_crit. γ² ≤ 0 means no whirl threshold: stable for any mass (m_crit = ∞).
The seed paper's simpler indicator is k_xx − k_xy (negative values flag a tendency to instability).
"""

from __future__ import annotations

import numpy as np

GRAVITY = 9.80665  # m/s², for the default rotor mass per bearing W / g


def lund_stability(stiffness: np.ndarray, damping: np.ndarray, speed: np.ndarray) -> dict[str, np.ndarray]:
    """Whirl ratio γ, equivalent stiffness K_eq (N/m) and critical mass per bearing (kg).

    stiffness, damping : (..., 2, 2) N/m and N·s/m; speed : (...) rad/s. Returns arrays shaped (...);
    where γ² ≤ 0 the whirl ratio is NaN and the critical mass +inf.
    """
    k = np.asarray(stiffness, float)
    c = np.asarray(damping, float)
    w = np.asarray(speed, float)
    kxx, kxy, kyx, kyy = k[..., 0, 0], k[..., 0, 1], k[..., 1, 0], k[..., 1, 1]
    cxx, cxy, cyx, cyy = c[..., 0, 0], c[..., 0, 1], c[..., 1, 0], c[..., 1, 1]
    k_eq = (kxx * cyy + kyy * cxx - kxy * cyx - kyx * cxy) / (cxx + cyy)
    gamma2 = ((kxx - k_eq) * (kyy - k_eq) - kxy * kyx) / (w**2 * (cxx * cyy - cxy * cyx))
    with np.errstate(invalid="ignore", divide="ignore"):
        whirl = np.where(gamma2 > 0, np.sqrt(np.abs(gamma2)), np.nan)
        m_crit = np.where(gamma2 > 0, k_eq / (np.abs(gamma2) * w**2), np.inf)
    return {"whirl_ratio": whirl, "equivalent_stiffness": k_eq, "critical_mass": m_crit}


def kxx_minus_kxy(stiffness: np.ndarray) -> np.ndarray:
    """The seed paper's indicator k_xx − k_xy, N/m (shape (...))."""
    k = np.asarray(stiffness, float)
    return k[..., 0, 0] - k[..., 0, 1]


def is_stable(stiffness: np.ndarray, damping: np.ndarray, speed: np.ndarray, mass: np.ndarray) -> np.ndarray:
    """True where a rotor of ``mass`` per bearing (kg) is below the whirl threshold at ``speed``."""
    return np.asarray(mass) < lund_stability(stiffness, damping, speed)["critical_mass"]
