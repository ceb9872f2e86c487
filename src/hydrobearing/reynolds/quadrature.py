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


def _segments(q: np.ndarray, c: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per θ-segment (j, j+1): integral of the positive part over a unit segment and its partials.

    q : (n_theta, n_z); c : weights (k, n_theta, n_z) — several weights share the segment geometry.
    Returns arrays (k, n_theta, n_z): value, ∂/∂q_j, ∂/∂q_{j+1}.
    """
    q0, q1 = q, np.roll(q, -1, axis=0)
    c0 = np.broadcast_to(c, (c.shape[0], *q.shape))
    c1 = np.roll(c0, -1, axis=1)
    both = (q0 >= 0) & (q1 >= 0)
    val = np.where(both, (2 * q0 * c0 + q0 * c1 + q1 * c0 + 2 * q1 * c1) / 6.0, 0.0)
    d0 = np.where(both, (2 * c0 + c1) / 6.0, 0.0)
    d1 = np.where(both, (c0 + 2 * c1) / 6.0, 0.0)
    # Segments crossing zero are few (about two per axial line): handled by index.
    # q0 > 0 > q1: positive on [0, u], u = q0 / (q0 − q1); ∫ q0 (1 − s/u)(c0 + dc s) ds = q0 (u c0/2 + dc u²/6).
    j, i = np.nonzero((q0 > 0) & (q1 < 0))
    if j.size:
        a, b = q0[j, i], q1[j, i]
        w0, w1 = c0[:, j, i], c1[:, j, i]
        den = a - b
        u = a / den
        dc = w1 - w0
        g = w0 / 2 + dc * u / 3
        val[:, j, i] = a * (u * w0 / 2 + dc * u**2 / 6)
        d0[:, j, i] = u * w0 / 2 + dc * u**2 / 6 + a * g * (-b / den**2)
        d1[:, j, i] = a * g * (a / den**2)
    # q0 < 0 < q1: the mirror image, positive on [1 − v, 1], v = q1 / (q1 − q0).
    j, i = np.nonzero((q0 < 0) & (q1 > 0))
    if j.size:
        a, b = q0[j, i], q1[j, i]
        w0, w1 = c0[:, j, i], c1[:, j, i]
        den = b - a
        v = b / den
        dc = w1 - w0
        g = w1 / 2 - dc * v / 3
        val[:, j, i] = b * (v * w1 / 2 - dc * v**2 / 6)
        d1[:, j, i] = v * w1 / 2 - dc * v**2 / 6 + b * g * (-a / den**2)
        d0[:, j, i] = b * g * (b / den**2)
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
