"""The load-carrying pressure quadrature: accuracy, order, smoothness and its closed-form gradient."""

from __future__ import annotations

import math

import numpy as np

from hydrobearing.reynolds.grid import Grid
from hydrobearing.reynolds.quadrature import load_force, load_force_gradient

#: The rule is second order; the fitted slope on 64…512 nodes is within this of 2 (asymptotic already).
ORDER_TOL = 0.1
#: Gradient against central differences with step 1e-6 of a field of size 1: truncation ~1e-12, rounding ~1e-10.
GRADIENT_TOL = 1e-7


def test_half_wave_integral_converges_second_order() -> None:
    """q = cos θ (positive on half the circle, a kink at ±π/2 between nodes): ∫ max(q, 0) cos θ dθ = π/2."""
    errors, spacings = [], []
    for n in (64, 128, 256, 512):
        grid = Grid(n, 5, 1.0)
        # Offset so the zero crossings never fall on a node (the hard case for clipped nodal values).
        q = np.cos(grid.theta + 0.37 * grid.dtheta)[:, None] * np.ones(grid.n_z)
        fx, fy = load_force(q, grid, rotor_radius=1.0)
        # Exact: −∫ max(cos(θ + a), 0) (cos θ, sin θ) dθ with a = 0.37 Δθ, over a unit length.
        a = 0.37 * grid.dtheta
        exact = -np.array([math.pi / 2 * math.cos(a), -math.pi / 2 * math.sin(a)])
        errors.append(np.hypot(fx - exact[0], fy - exact[1]))
        spacings.append(grid.dtheta)
    order = np.polyfit(np.log(spacings), np.log(errors), 1)[0]
    assert abs(order - 2.0) < ORDER_TOL, order


def test_uniform_pressure_gives_no_force() -> None:
    grid = Grid(48, 9, 0.1)
    assert np.allclose(load_force(np.full(grid.shape, 3e5), grid, 0.05), 0.0, atol=1e-9)


def test_gradient_matches_central_differences_across_sign_changes() -> None:
    rng = np.random.default_rng(1)
    grid = Grid(32, 6, 0.02)
    q = np.cos(grid.theta)[:, None] + 0.3 * rng.standard_normal(grid.shape)
    grad = load_force_gradient(q, grid, 0.03)
    step = 1e-6
    for j, i in [(3, 2), (8, 1), (16, 4), (24, 3), (31, 5)]:
        dq = np.zeros(grid.shape)
        dq[j, i] = step
        fd = (load_force(q + dq, grid, 0.03) - load_force(q - dq, grid, 0.03)) / (2 * step)
        assert np.allclose(grad[:, j, i], fd, rtol=GRADIENT_TOL, atol=GRADIENT_TOL * np.abs(grad).max())


def test_force_is_continuous_when_a_node_crosses_zero() -> None:
    """Moving one nodal value through zero changes the force continuously (no jump of the clipped rule)."""
    grid = Grid(32, 5, 1.0)
    q = np.cos(grid.theta)[:, None] * np.ones(grid.n_z)
    j = 8  # θ = π/2: the crossing node
    forces = []
    for value in (-1e-9, 0.0, 1e-9):
        qq = q.copy()
        qq[j, :] = value
        forces.append(load_force(qq, grid, 1.0))
    assert np.abs(forces[2] - forces[0]).max() < 1e-8
