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

A θ-segment crossed by a groove edge (``theta_edge``, :class:`~hydrobearing.geometry.grooves.GrooveCoverage`)
is integrated as two pieces: the field is linear from the free node to the groove pressure at the edge's
true position, then constant across the groove. Interpolating straight from the free node to the first
groove node would count a strip of up to one cell that depends on where the edge falls in the cell: still
O(Δθ²), but an error that jumps with the grid instead of shrinking smoothly.
"""

from __future__ import annotations

import numpy as np

from . import kernels
from .grid import Grid, previous_plane


def _segments(q: np.ndarray, c: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per θ-segment (j, j+1): integral of the positive part over a unit segment and its partials.

    q : (n_theta, n_z); c : weights (k, n_theta, n_z) — several weights share the segment geometry.
    Returns arrays (k, n_theta, n_z): value, ∂/∂q_j, ∂/∂q_{j+1}.
    """
    if kernels.ENABLED:  # the same arithmetic, compiled (kernels.py)
        return kernels.segment_integrals(np.ascontiguousarray(q, dtype=float), np.ascontiguousarray(c, dtype=float))
    c0 = np.broadcast_to(c, (c.shape[0], *q.shape))
    return _piece(q, np.roll(q, -1, axis=0), c0, np.roll(c0, -1, axis=1))


def _piece(q0: np.ndarray, q1: np.ndarray, c0: np.ndarray, c1: np.ndarray):
    """∫₀¹ max(ℓ_q, 0) ℓ_c ds for the linear interpolants ℓ of (q0, q1) and (c0, c1), any signs, and its
    partials in q0, q1. q: any shape S; c: (k, *S) or broadcastable to it. Returns (value, d0, d1), each (k, *S).

    ℓ_q > 0 on one interval [a, b] of the segment: [0, 1] when both ends are ≥ 0, [0, u] or [u, 1] when it
    crosses zero at u = q0 / (q0 − q1), empty when both are < 0 (a = b). The value is the integral of the cubic
    ℓ_q ℓ_c over [a, b]; as ℓ_q vanishes at a moving end, the partials are ∫ₐᵇ (1 − s) ℓ_c ds and ∫ₐᵇ s ℓ_c ds
    (Leibniz). One branch-free pass over every segment: on the default grids this costs a quarter of treating
    the few crossing segments apart (boolean gathers and scatters are what numpy is slow at).
    """
    dq = q1 - q0
    u = np.divide(q0, -dq, out=np.zeros(np.shape(q0)), where=dq != 0.0)
    lo = np.where(q0 >= 0.0, 0.0, u)
    hi = np.where(q1 >= 0.0, 1.0, u)
    s1, s2, s3 = hi - lo, (hi * hi - lo * lo) / 2.0, (hi * hi * hi - lo * lo * lo) / 3.0
    dc = c1 - c0
    # ∫ (c0 + dc s) ds, ∫ s (c0 + dc s) ds over [lo, hi]
    m0 = c0 * s1 + dc * s2
    m1 = c0 * s2 + dc * s3
    d1 = m1
    d0 = m0 - m1
    val = q0 * m0 + dq * m1
    return val, d0, d1


def _cut_segments(q, c, theta_edge, held, val, d0, d1) -> None:
    """Replace, in place, the integrals of the θ-segments crossed by a groove edge (see the module docstring).

    ``held`` (n_theta, n_z) bool marks the groove nodes; the field at the edge is the groove node's value.
    """
    j, i = np.nonzero(~np.isnan(theta_edge))
    if not j.size:
        return
    n_t = q.shape[0]
    j1 = (j + 1) % n_t
    t = theta_edge[j, i]
    qa, qb = q[j, i], q[j1, i]
    ca, cb = c[:, j, i], c[:, j1, i]
    c_edge = ca + t * (cb - ca)
    groove_at_end = held[j1, i]
    q_edge = np.where(groove_at_end, qb, qa)
    v1, a1, e1 = _piece(qa, q_edge, ca, c_edge)  # on [0, t], scaled by t
    v2, e2, b2 = _piece(q_edge, qb, c_edge, cb)  # on [t, 1], scaled by 1 − t
    val[:, j, i] = t * v1 + (1 - t) * v2
    through_edge = t * e1 + (1 - t) * e2  # ∂/∂q_edge; q_edge is qb or qa
    d0[:, j, i] = t * a1 + np.where(groove_at_end, 0.0, through_edge)
    d1[:, j, i] = (1 - t) * b2 + np.where(groove_at_end, through_edge, 0.0)


def _integrals(q, grid, theta_edge, held):
    q = np.asarray(q, float)
    c = grid.theta_trig
    val, d0, d1 = _segments(q, c)
    if theta_edge is not None:
        _cut_segments(q, np.broadcast_to(c, (c.shape[0], *q.shape)), theta_edge, held, val, d0, d1)
    return val, d0, d1


def load_force(
    q: np.ndarray,
    grid: Grid,
    rotor_radius: float,
    theta_edge: np.ndarray | None = None,
    held: np.ndarray | None = None,
) -> np.ndarray:
    """Film force (fx, fy) = −R_i ∫∫ max(q, 0) (cos θ, sin θ) dθ dz, N, for q = p − p_cav (n_theta, n_z).

    ``theta_edge`` (groove edges in the θ-segments, :attr:`FilmOperator.theta_edge`) and ``held`` (bool
    (n_theta, n_z), the groove nodes) place the groove edges within their cells; without them the field is
    interpolated node to node.
    """
    val, _, _ = _integrals(q, grid, theta_edge, held)
    return -rotor_radius * (val.sum(axis=1) @ grid.z_weights) * grid.dtheta


def load_force_and_gradient(
    q: np.ndarray,
    grid: Grid,
    rotor_radius: float,
    theta_edge: np.ndarray | None = None,
    held: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """(:func:`load_force`, :func:`load_force_gradient`) from one evaluation of the segment integrals (the
    partials come with the values, so the pair costs what either costs)."""
    val, d0, d1 = _integrals(q, grid, theta_edge, held)
    force = -rotor_radius * (val.sum(axis=1) @ grid.z_weights) * grid.dtheta
    return force, -rotor_radius * (d0 + previous_plane(d1)) * grid.z_weights * grid.dtheta


def load_force_gradient(
    q: np.ndarray,
    grid: Grid,
    rotor_radius: float,
    theta_edge: np.ndarray | None = None,
    held: np.ndarray | None = None,
) -> np.ndarray:
    """∂(fx, fy)/∂q, shape (2, n_theta, n_z), N/Pa (arguments as :func:`load_force`)."""
    _, d0, d1 = _integrals(q, grid, theta_edge, held)
    # Node j receives d0 of segment j and d1 of segment j−1.
    return -rotor_radius * (d0 + previous_plane(d1)) * grid.z_weights * grid.dtheta
