"""Integrals of the load-carrying (positive-gauge) pressure over the (θ, z) grid.

Both cavitation models integrate q = max(p − p_cav, 0). Clipping the nodal values and applying the trapezoid
rule puts a kink into the integrand at the film-rupture line, which for the Gumbel (half-Sommerfeld) field is
nearly an axial line: as the rotor moves, a whole column of nodes switches on or off at once, the force is
only first-order accurate and its derivative jumps by O(Δθ) — enough to make two correct coefficient methods
disagree by ~2 % (measured). Here, instead, the integrand p·cos θ (or sin θ) is integrated exactly for the
piecewise-linear interpolants in θ of (p − p_cav) and of the weight, over the part of each segment where the
interpolant is positive (the crossing located by linear interpolation), then by the trapezoid rule in z.
The result is second order and continuously differentiable in the nodal pressures, and its gradient is
available in closed form for the linearized problems.
"""

from __future__ import annotations

import numpy as np

from .grid import Grid


def _segments(q: np.ndarray, c: np.ndarray):
    """Per θ-segment (j, j+1): integral of the positive part over a unit segment and its partials."""
    q0, q1 = q, np.roll(q, -1, axis=-2)
    c0, c1 = c, np.roll(c, -1, axis=-2)
    dc = c1 - c0
    both = (q0 >= 0) & (q1 >= 0)
    val = np.where(both, (2 * q0 * c0 + q0 * c1 + q1 * c0 + 2 * q1 * c1) / 6.0, 0.0)
    d0 = np.where(both, (2 * c0 + c1) / 6.0, 0.0)
    d1 = np.where(both, (c0 + 2 * c1) / 6.0, 0.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        # q0 > 0 > q1: positive on [0, u], u = q0 / (q0 − q1); ∫ q0 (1 − s/u)(c0 + dc s) ds = q0 (u c0/2 + dc u²/6)
        down = (q0 > 0) & (q1 < 0)
        den = q0 - q1
        u = q0 / den
        g = c0 / 2 + dc * u / 3
        val = np.where(down, q0 * (u * c0 / 2 + dc * u**2 / 6), val)
        d0 = np.where(down, u * c0 / 2 + dc * u**2 / 6 + q0 * g * (-q1 / den**2), d0)
        d1 = np.where(down, q0 * g * (q0 / den**2), d1)
        # q0 < 0 < q1: mirror image, positive on [1 − v, 1], v = q1 / (q1 − q0), weights reversed.
        up = (q0 < 0) & (q1 > 0)
        den = q1 - q0
        v = q1 / den
        g = c1 / 2 - dc * v / 3
        val = np.where(up, q1 * (v * c1 / 2 - dc * v**2 / 6), val)
        d1 = np.where(up, v * c1 / 2 - dc * v**2 / 6 + q1 * g * (-q0 / den**2), d1)
        d0 = np.where(up, q1 * g * (q1 / den**2), d0)
    return val, d0, d1


def _weights(grid: Grid) -> np.ndarray:
    """(cos θ, sin θ) on the grid, (2, n_theta, 1)."""
    return np.stack([np.cos(grid.theta), np.sin(grid.theta)])[:, :, None]


def load_force(q: np.ndarray, grid: Grid, rotor_radius: float) -> np.ndarray:
    """Film force (fx, fy) = −R_i ∫∫ max(q, 0) (cos θ, sin θ) dθ dz, N, for q = p − p_cav (n_theta, n_z)."""
    val, _, _ = _segments(np.asarray(q, float), _weights(grid))
    return -rotor_radius * (val.sum(axis=1) @ grid.z_weights) * grid.dtheta


def load_force_gradient(q: np.ndarray, grid: Grid, rotor_radius: float) -> np.ndarray:
    """∂(fx, fy)/∂q, shape (2, n_theta, n_z), N/Pa."""
    _, d0, d1 = _segments(np.asarray(q, float), _weights(grid))
    # Node j receives d0 of segment j and d1 of segment j−1.
    return -rotor_radius * (d0 + np.roll(d1, 1, axis=-2)) * grid.z_weights * grid.dtheta
