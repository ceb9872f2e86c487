"""Groove edges within the cell: exact edge positions, continuity in the groove width, second-order K and C.

The bearing is the grooved lemon bore of the ROSS comparison (benchmarks/vs_ross.py): elliptical preload
0.4, two 12° gaps held at p = 0 at 0° and 180°, R_o = 15 mm, F = 90 µm, L = 20 mm, μ = 0.05449 Pa·s,
ω = 261.8 rad/s, held at a fixed rotor position near its equilibrium for W = 100 N (so each grid costs one
pressure solve).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from hydrobearing.geometry import Bearing, Elliptical, Groove, RotorState
from hydrobearing.geometry.grooves import EDGE_SNAP, groove_coverage
from hydrobearing.reynolds.fluid import Fluid
from hydrobearing.reynolds.grid import Grid
from hydrobearing.reynolds.linearization import force_sensitivity
from hydrobearing.reynolds.loads import film_force
from hydrobearing.reynolds.options import ModelOptions
from hydrobearing.reynolds.pressure import solve_pressure
from hydrobearing.reynolds.problem import FilmProblem

GAP = math.radians(12.0)
LEMON = Bearing(Elliptical(0.015, 90e-6, 0.4), 0.02, (Groove(0.0, GAP), Groove(math.pi, GAP)))
FLUID = Fluid(0.05449)
SPEED = 261.8
POSITION = RotorState(27e-6, -1.3e-6)  # ε ≈ 0.3, the W = 100 N equilibrium with Reynolds cavitation

#: Observed order from successive differences on grids halving their spacing. Measured 1.87–2.13 for K and C
#: with Gumbel cavitation (force 2.02–2.06, Reynolds force 2.19–2.32); the node-based edge gave 0.81 for K on
#: the 48 × 12 sequence, where 12° is 1.6 spacings. 0.3 leaves room for the pre-asymptotic 48 × 12.
ORDER_TOL = 0.3
#: Successive differences must shrink by at least this factor per halving (monotone convergence; second
#: order gives 4, the node-based edge 1.75 for K on the 48 × 12 sequence).
MIN_SHRINK = 3.0
SEQUENCES = [((48, 12), (96, 24), (192, 48)), ((64, 16), (128, 32), (256, 64))]


def _quantities(cavitation: str, grid: tuple[int, int]) -> dict[str, np.ndarray]:
    problem = FilmProblem(LEMON, FLUID, Grid(*grid, LEMON.length), ModelOptions(cavitation=cavitation))
    solution = solve_pressure(problem, POSITION, SPEED)
    sens = force_sensitivity(solution)
    return {"force": film_force(solution), "K": -sens.position, "C": -sens.velocity}


def _orders(cavitation: str, grids) -> dict[str, tuple[float, float]]:
    """Per quantity: (observed order, shrink factor) from the two successive differences (max-norm)."""
    q = [_quantities(cavitation, g) for g in grids]
    out = {}
    for name in q[0]:
        d1 = np.abs(q[0][name] - q[1][name]).max()
        d2 = np.abs(q[1][name] - q[2][name]).max()
        out[name] = (math.log2(d1 / d2), d1 / d2)
    return out


def test_edges_are_at_the_true_groove_edges():
    """theta_edge puts each edge where the groove ends, to rounding: (edge angle − θ_j) / Δθ."""
    grid = Grid(64, 9, LEMON.length)
    cover = groove_coverage(LEMON.grooves, grid.theta, grid.z, grid.length)
    j, i = np.nonzero(~np.isnan(cover.theta_edge))
    assert set(i) == set(range(1, grid.n_z - 1))  # every interior plane, no end plane
    edges = np.degrees(grid.theta[j] + cover.theta_edge[j, i] * grid.dtheta) % 360.0
    assert np.allclose(np.sort(np.unique(np.round(edges, 9))), [6.0, 174.0, 186.0, 354.0], atol=1e-9)
    # each edge segment joins a groove node and a free node
    held = cover.mask[j, i] ^ cover.mask[(j + 1) % grid.n_theta, i]
    assert held.all()


def test_a_node_within_the_snap_of_an_edge_is_held():
    grid = Grid(64, 9, 0.02)
    width = 4 * grid.dtheta * (1 + 0.5 * EDGE_SNAP)  # the edges fall 1e-3 spacings short of nodes ±2
    cover = groove_coverage((Groove(math.pi, width),), grid.theta, grid.z, grid.length)
    assert cover.mask[:, 4].sum() == 5


def test_axial_edges_are_located_too():
    grid = Grid(32, 11, 0.02)  # Δz = 2 mm; a groove over the central 50 % ends 5 mm from the mid-plane
    cover = groove_coverage((Groove(math.pi, math.radians(40), axial_fraction=0.5),), grid.theta, grid.z, 0.02)
    j, i = np.nonzero(~np.isnan(cover.z_edge))
    edges = np.unique(np.round(grid.z[i] + cover.z_edge[j, i] * grid.dz, 12))
    assert np.allclose(edges, [0.005, 0.015], atol=1e-12)


def test_force_is_continuous_in_the_groove_width():
    """Widening the gaps by fractions of a spacing changes the force smoothly: with node-based edges it
    stays constant and then jumps as an edge crosses a node."""
    grid = Grid(64, 12, LEMON.length)
    widths = GAP + grid.dtheta * np.linspace(0.0, 1.0, 9)
    forces = []
    for w in widths:
        bearing = Bearing(LEMON.profile, LEMON.length, (Groove(0.0, w), Groove(math.pi, w)))
        forces.append(
            film_force(
                solve_pressure(FilmProblem(bearing, FLUID, grid, ModelOptions(cavitation="gumbel")), POSITION, SPEED)
            )
        )
    steps = np.linalg.norm(np.diff(forces, axis=0), axis=1)
    # Every step moves the force, and no step is more than twice another (smooth, no jump).
    assert steps.min() > 0.0
    assert steps.max() < 2.0 * steps.min()


@pytest.mark.parametrize("grids", SEQUENCES, ids=["48x12", "64x16"])
def test_grooved_lemon_bore_converges_at_second_order_gumbel(grids):
    """Gumbel cavitation: film force, K and C converge monotonically at second order."""
    for name, (order, shrink) in _orders("gumbel", grids).items():
        assert abs(order - 2.0) < ORDER_TOL, (name, order)
        assert shrink > MIN_SHRINK, (name, shrink)


@pytest.mark.parametrize("grids", SEQUENCES, ids=["48x12", "64x16"])
def test_grooved_lemon_bore_converges_at_second_order_reynolds(grids):
    """Reynolds cavitation: the film force (so ε and φ), K and C converge monotonically at second order — K and C
    because their linearized problem holds the rupture line inside the cells (reynolds/rupture.py); on the
    nodes their orders were 0.06 (K) and 0.32 (C) on the 48 × 12 sequence, 0.78 and 1.18 on the 64 × 16 one."""
    orders = _orders("reynolds", grids)
    # The force: at least second order, measured 2.19 (64 × 16 on) and 2.32 (48 × 12 on), still pre-asymptotic.
    order, shrink = orders["force"]
    assert order > 2.0 - ORDER_TOL, order
    assert shrink > MIN_SHRINK, shrink
    # K and C: measured 1.92 / 2.18 (48 × 12 on), 1.83 / 1.89 (64 × 16 on).
    for name in ("K", "C"):
        order, shrink = orders[name]
        assert abs(order - 2.0) < ORDER_TOL, (name, order)
        assert shrink > MIN_SHRINK, (name, shrink)
