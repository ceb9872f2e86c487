"""Integrated results against independent references: the short- and long-bearing limits, the thin-film
limit of the curved film, the observed grid order, symmetries of the whole problem, flow conservation,
Petroff's friction."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hydrobearing.dynamics import analytic
from hydrobearing.geometry import Bearing, Composite, Cylindrical, Elliptical, Groove, RotorPosition, UserProfile, Worn
from hydrobearing.reynolds.assembly import surfaces
from hydrobearing.reynolds.film import couette_coefficient, film_coefficients
from hydrobearing.reynolds.fluid import Fluid
from hydrobearing.reynolds.grid import Grid
from hydrobearing.reynolds.loads import film_force, film_loads
from hydrobearing.reynolds.options import ModelOptions
from hydrobearing.reynolds.pressure import solve_pressure
from hydrobearing.reynolds.problem import FilmProblem

# The paper's elliptical case (docs/conventions.md).
RADIUS, CLEARANCE, LENGTH, VISCOSITY, SPEED = 0.015, 9e-5, 0.02, 0.05449, 261.8
FLUID = Fluid(VISCOSITY)
CLASSICAL = ModelOptions(film="classical", cavitation="gumbel")

# ---- tolerances ----------------------------------------------------------------------------------------
# Short bearing (Ocvirk): the neglected circumferential flow is O((L/D)²); over L/D = 1/2 … 1/16 the observed
# slope is 1.6 (the film-rupture line, where ∂p/∂θ is large, keeps it below 2 this far from the limit).
SHORT_MIN_SLOPE = 1.4
# Force error at L/D = 1/16: 1.0 % measured (grid 128 × 33 contributes ~0.1 %).
SHORT_FORCE_TOL_FINEST = 0.015
# Long bearing: the end leakage removes a fraction O(D/L) of the load, so the error falls like (L/D)^−1.
LONG_SLOPE, LONG_SLOPE_TOL = -1.0, 0.15
# The O(D/L) term removed by Richardson extrapolation of the force per unit length (L/D = 8 and 16):
# 0.2 % left (measured, the O((D/L)²) remainder and the grid); 1 % fails on a wrong Sommerfeld force.
LONG_RICHARDSON_TOL = 0.01
# Curved against classical film: the difference is O(F/R): a fitted slope of 1 in log-log over F/R = 4e-2
# … 2.5e-3 (measured 1.00); 0.1 allows the O((F/R)²) term at the coarsest F/R.
CURVATURE_SLOPE_TOL = 0.1
# Grid convergence of the forces: second order (half-point coefficients, smooth rupture-line quadrature);
# measured 1.97 – 2.07 between 32 × 9 and 256 × 65.
ORDER, ORDER_TOL = 2.0, 0.2
# Symmetry tests compare the same discrete problem relabelled: only the LU's rounding differs.
SYMMETRY_TOL = 1e-9
# A centred rotor in a round bore: the force is rounding of sums of ±p cos θ over the circumference.
ZERO_FORCE_TOL = 1e-12
# Side flow against the groove inflow: two second-order approximations of the same flow (one-sided
# differences at the ends, face fluxes at the groove edges) differ by 0.5 % at 192 × 33 (measured).
CONSERVATION_TOL = 0.01
# Petroff: with a centred rotor the shear μ U / F is uniform and the grid integral of a constant is exact.
PETROFF_TOL = 1e-12


# ---- short- and long-bearing limits --------------------------------------------------------------------

SB_RADIUS, SB_CLEARANCE, SB_VISCOSITY, SB_SPEED = 0.05, 1e-4, 0.1, 157.08  # Friswell's bearing
SB_POSITION = (0.6 * SB_CLEARANCE * math.cos(-0.5), 0.6 * SB_CLEARANCE * math.sin(-0.5))  # ε = 0.6


def test_short_bearing_forces_as_length_falls():
    slenderness = np.array([1 / 2, 1 / 4, 1 / 8, 1 / 16])
    errors = []
    for s in slenderness:
        radius = SB_RADIUS - SB_CLEARANCE
        length = 2.0 * radius * s
        bearing = Bearing(Cylindrical(SB_RADIUS, SB_CLEARANCE), length)
        sol = solve_pressure(
            FilmProblem(bearing, Fluid(SB_VISCOSITY), Grid(128, 33, length), CLASSICAL),
            RotorPosition(*SB_POSITION),
            SB_SPEED,
        )
        reference = analytic.short_bearing_forces(
            SB_POSITION, (0.0, 0.0), radius, SB_CLEARANCE, length, SB_VISCOSITY, SB_SPEED, "gumbel"
        )
        errors.append(np.linalg.norm(film_force(sol) - reference) / np.linalg.norm(reference))
    errors = np.array(errors)
    assert np.all(np.diff(errors) < 0.0), errors
    slope = np.polyfit(np.log(slenderness), np.log(errors), 1)[0]
    assert slope > SHORT_MIN_SLOPE, (slope, errors)
    assert errors[-1] < SHORT_FORCE_TOL_FINEST


def test_long_bearing_forces_as_length_grows():
    """Against the half-Sommerfeld long bearing: the error falls like D/L, and extrapolating the force per unit
    length to L/D → ∞ (Richardson, first order) recovers the closed form."""
    radius = RADIUS - CLEARANCE
    position = (0.5 * CLEARANCE * math.cos(-0.5), 0.5 * CLEARANCE * math.sin(-0.5))
    slenderness = np.array([2.0, 4.0, 8.0, 16.0])
    errors, per_length = [], []
    for s in slenderness:
        length = 2.0 * radius * s
        bearing = Bearing(Cylindrical(RADIUS, CLEARANCE), length)
        grid = Grid(128, int(8 * s) + 1, length)  # Δz = D / 8 at every length
        force = film_force(
            solve_pressure(FilmProblem(bearing, FLUID, grid, CLASSICAL), RotorPosition(*position), SPEED)
        )
        reference = analytic.long_bearing_forces(position, radius, CLEARANCE, length, VISCOSITY, SPEED)
        errors.append(np.linalg.norm(force - reference) / np.linalg.norm(reference))
        per_length.append(force / length)
    errors = np.array(errors)
    assert np.all(np.diff(errors) < 0.0), errors
    slope = np.polyfit(np.log(slenderness), np.log(errors), 1)[0]
    assert abs(slope - LONG_SLOPE) < LONG_SLOPE_TOL, (slope, errors)
    extrapolated = 2.0 * per_length[-1] - per_length[-2]
    reference = analytic.long_bearing_forces(position, radius, CLEARANCE, 1.0, VISCOSITY, SPEED)
    assert np.linalg.norm(extrapolated - reference) / np.linalg.norm(reference) < LONG_RICHARDSON_TOL


def test_curved_and_classical_films_differ_by_order_clearance_over_radius():
    ratios = np.array([4e-2, 2e-2, 1e-2, 5e-3, 2.5e-3])  # F / R
    grid = Grid(64, 17, LENGTH)
    differences = []
    for r in ratios:
        clearance = r * RADIUS
        bearing = Bearing(Cylindrical(RADIUS, clearance), LENGTH)
        position = RotorPosition(0.4 * clearance, -0.3 * clearance)
        curved = film_force(
            solve_pressure(FilmProblem(bearing, FLUID, grid, ModelOptions(film="curved")), position, SPEED)
        )
        classical = film_force(solve_pressure(FilmProblem(bearing, FLUID, grid, CLASSICAL), position, SPEED))
        differences.append(np.linalg.norm(curved - classical) / np.linalg.norm(classical))
    differences = np.array(differences)
    slope = np.polyfit(np.log(ratios), np.log(differences), 1)[0]
    assert abs(slope - 1.0) < CURVATURE_SLOPE_TOL, (slope, differences)
    # Converge: O(F/R) with an O(1) constant, i.e. under F/R itself at every ratio.
    assert np.all(differences < ratios), differences


def test_forces_converge_second_order_with_the_grid():
    """Elliptical bore (m = 0.4) at a fixed position; grids 32 × 9 … 256 × 65, each spacing halved. The order is
    fitted to the differences of successive grids (no reference needed), then the Richardson extrapolate
    from the two finest grids checks that the errors themselves fall by 2^order per refinement."""
    bearing = Bearing(Elliptical(RADIUS, CLEARANCE, 0.4), LENGTH)
    position = RotorPosition(0.1 * CLEARANCE, -0.35 * CLEARANCE)
    sizes = [(32, 9), (64, 17), (128, 33), (256, 65)]
    forces = np.array(
        [film_force(solve_pressure(FilmProblem(bearing, FLUID, Grid(*n, LENGTH)), position, SPEED)) for n in sizes]
    )
    spacing = np.array([1.0 / n for n, _ in sizes])
    differences = np.linalg.norm(np.diff(forces, axis=0), axis=1)
    order = np.polyfit(np.log(spacing[1:]), np.log(differences), 1)[0]
    assert abs(order - ORDER) < ORDER_TOL, (order, differences)
    extrapolated = forces[-1] + (forces[-1] - forces[-2]) / (2.0**order - 1.0)
    errors = np.linalg.norm(forces - extrapolated, axis=1)
    ratios = errors[:-1] / errors[1:]
    assert np.all(np.abs(np.log2(ratios) - ORDER) < 2 * ORDER_TOL), ratios


# ---- symmetries ----------------------------------------------------------------------------------------


@pytest.mark.parametrize("film", ["curved", "classical"])
def test_centred_rotor_in_a_round_bore_carries_no_load(film):
    """Axisymmetric problem (even with an axial through-flow from p_in > p_out): zero net force."""
    bearing = Bearing(Cylindrical(RADIUS, CLEARANCE), LENGTH)
    options = ModelOptions(film=film, p_in=1e5, p_out=0.0)
    force = film_force(
        solve_pressure(FilmProblem(bearing, FLUID, Grid(64, 17, LENGTH), options), RotorPosition(0.0, 0.0), SPEED)
    )
    assert np.linalg.norm(force) < ZERO_FORCE_TOL * options.p_in * RADIUS * LENGTH


def _asymmetric_profile():
    # Elliptical with a wear scar turned 20° off the bottom: no mirror symmetry of its own.
    return Composite.of(Elliptical(RADIUS, CLEARANCE, 0.3), Worn(RADIUS, CLEARANCE, 5e-5, math.radians(20)))


_TILTED = RotorPosition(0.2 * CLEARANCE, -0.4 * CLEARANCE, tilt_x=1e-3, tilt_y=-2e-3)


@pytest.mark.parametrize("cavitation", ["gumbel", "reynolds"])
def test_mirror_image_gives_the_mirrored_force(cavitation):
    """Mirror x → −x: the bore R'(θ, z) = R(π − θ, z), the rotor centre (and its tilt) (x, y) → (−x, y).

    A mirror reverses the sense of rotation: the mirror image of a counter-clockwise rotor spins clockwise.
    So the mirrored problem is solved with the speed reversed (ω → −ω), and then the film force mirrors,
    (fx, fy) → (−fx, fy). With an even n_theta the mirrored nodes π − θ_j and faces are nodes and faces of the
    same grid, so the discrete problems are the same up to relabelling and agree to rounding.
    """
    grid = Grid(96, 17, LENGTH)
    options = ModelOptions(cavitation=cavitation)
    base = _asymmetric_profile()
    mirrored = UserProfile(RADIUS, CLEARANCE, lambda t, z: base.surface(np.pi - t, z))
    position = RotorPosition(-_TILTED.x, _TILTED.y, -_TILTED.tilt_x, _TILTED.tilt_y)
    f = film_force(solve_pressure(FilmProblem(Bearing(base, LENGTH), FLUID, grid, options), _TILTED, SPEED))
    g = film_force(solve_pressure(FilmProblem(Bearing(mirrored, LENGTH), FLUID, grid, options), position, -SPEED))
    assert np.linalg.norm(f) > 1.0  # a real load, N
    assert np.linalg.norm(g - [-f[0], f[1]]) < SYMMETRY_TOL * np.linalg.norm(f)
    # Without reversing the speed the mirrored problem is a different bearing: a test of the test.
    h = film_force(solve_pressure(FilmProblem(Bearing(mirrored, LENGTH), FLUID, grid, options), position, SPEED))
    assert np.linalg.norm(h - [-f[0], f[1]]) > 0.1 * np.linalg.norm(f)


@pytest.mark.parametrize("cavitation", ["gumbel", "reynolds"])
def test_turning_the_problem_turns_the_force(cavitation):
    """Turn the bore (R'(θ, z) = R(θ − β, z)) and the rotor centre and tilt by β: the force turns by β.

    β = 7 Δθ so that the turned nodes θ_j + β are nodes of the same grid: the discrete problem is then a cyclic
    relabelling of the original and the force agrees to rounding. (For a β between nodes the two would agree
    only to the discretization error, which would hide a wrong frame by a small angle.)
    """
    grid = Grid(96, 17, LENGTH)
    options = ModelOptions(cavitation=cavitation)
    beta = 7 * grid.dtheta
    c, s = math.cos(beta), math.sin(beta)
    turn = np.array([[c, -s], [s, c]])
    base = _asymmetric_profile()
    turned = UserProfile(RADIUS, CLEARANCE, lambda t, z: base.surface(t - beta, z))
    (x, y), (tx, ty) = turn @ [_TILTED.x, _TILTED.y], turn @ [_TILTED.tilt_x, _TILTED.tilt_y]
    f = film_force(solve_pressure(FilmProblem(Bearing(base, LENGTH), FLUID, grid, options), _TILTED, SPEED))
    g = film_force(
        solve_pressure(FilmProblem(Bearing(turned, LENGTH), FLUID, grid, options), RotorPosition(x, y, tx, ty), SPEED)
    )
    assert np.linalg.norm(g - turn @ f) < SYMMETRY_TOL * np.linalg.norm(f)


# ---- flow, friction, extremes --------------------------------------------------------------------------


def _groove_inflow(solution) -> float:
    """Volume flow (m³/s) from the groove nodes into the film through the θ-faces at the groove edges.

    The face flux per unit length is q_θ = C1 ∂p/∂θ − C0 (Couette U h / 2 minus Poiseuille in the thin-film
    limit), with C0, C1 from the surfaces at the faces, integrated over z by the trapezoid rule. Computed
    here from the field, independently of the side-flow code in :mod:`hydrobearing.reynolds.loads`.
    """
    grid, bearing, op = solution.grid, solution.bearing, solution.operator
    in_groove = op.free.reshape(grid.shape)[:, 1] < 0
    ro, ri = surfaces(bearing, solution.position, grid.theta_half, grid.z)
    c1, _ = film_coefficients(ro, ri, solution.fluid.viscosity, solution.options.film)
    c0 = couette_coefficient(ro, ri, solution.speed * bearing.rotor_radius, solution.options.film)
    p = solution.raw_pressure
    q = (c1 * (np.roll(p, -1, axis=0) - p) / grid.dtheta - c0) @ grid.z_weights  # face j + ½, towards +θ
    n = grid.n_theta
    inflow = 0.0
    for j in np.flatnonzero(in_groove):
        if not in_groove[(j + 1) % n]:
            inflow += q[j]
        if not in_groove[(j - 1) % n]:
            inflow -= q[(j - 1) % n]
    return float(inflow)


def test_side_flow_balances_the_groove_inflow():
    """Mass conservation in a grooved bearing without cavitation: what the groove feeds leaves at the ends.

    The groove pressure equals p_in = p_out so that the boundary data are continuous at the groove ends (see
    the next test for why); it is high enough that the linear solution stays above p_cav.
    """
    supply = 6e5
    bearing = Bearing(Cylindrical(RADIUS, CLEARANCE), LENGTH, (Groove(math.pi / 2, math.radians(30), supply),))
    position = RotorPosition(0.3 * CLEARANCE, -0.4 * CLEARANCE)
    options = ModelOptions(p_in=supply, p_out=supply)
    mismatch = []
    for n in [(96, 17), (192, 33)]:
        sol = solve_pressure(FilmProblem(bearing, FLUID, Grid(*n, LENGTH), options), position, SPEED)
        assert sol.raw_pressure.min() > options.p_cav
        inflow = _groove_inflow(sol)
        mismatch.append(abs(film_loads(sol).side_flow - inflow) / abs(inflow))
    assert mismatch[-1] < mismatch[0]
    assert mismatch[-1] < CONSERVATION_TOL, mismatch


def test_side_flow_of_a_fed_groove_that_stops_short_of_the_ends_converges_with_the_grid():
    groove = Groove(math.pi / 2, math.radians(20), 2e5, axial_fraction=0.75)
    bearing = Bearing(Cylindrical(RADIUS, CLEARANCE), LENGTH, (groove,))
    position = RotorPosition(0.2 * CLEARANCE, -0.2 * CLEARANCE)
    flows = [
        film_loads(solve_pressure(FilmProblem(bearing, FLUID, Grid(*n, LENGTH)), position, SPEED)).side_flow
        for n in [(72, 9), (144, 17), (288, 33)]
    ]
    # A second-order quantity changes 4× less per refinement; accept anything better than 2×.
    assert abs(flows[2] - flows[1]) < 0.5 * abs(flows[1] - flows[0]), flows


def test_side_flow_of_a_full_length_fed_groove_grows_with_the_grid():
    """A groove that runs into the end planes jumps from its supply pressure to p_out at the corners: the
    axial flow there is singular, so the computed side flow keeps growing as the grid is refined (what the
    Groove docstring warns about; the remedy is axial_fraction < 1)."""
    bearing = Bearing(Cylindrical(RADIUS, CLEARANCE), LENGTH, (Groove(math.pi / 2, math.radians(20), 2e5),))
    position = RotorPosition(0.2 * CLEARANCE, -0.2 * CLEARANCE)
    flows = [
        film_loads(solve_pressure(FilmProblem(bearing, FLUID, Grid(*n, LENGTH)), position, SPEED)).side_flow
        for n in [(72, 9), (144, 17), (288, 33)]
    ]
    assert flows[0] < flows[1] < flows[2] and flows[2] - flows[1] > flows[1] - flows[0], flows


def test_side_flow_of_a_plain_bearing_without_supply_is_zero_for_a_through_flow():
    """Centred rotor, classical film, p_in > p_out: a uniform axial Poiseuille flow; what enters at z = 0
    leaves at z = L, so the net side flow (leaving both ends) is zero, while each end carries
    2π R h³ Δp / (12 μ L)."""
    bearing = Bearing(Cylindrical(RADIUS, CLEARANCE), LENGTH)
    options = ModelOptions(film="classical", p_in=1e5)
    sol = solve_pressure(FilmProblem(bearing, FLUID, Grid(64, 17, LENGTH), options), RotorPosition(0.0, 0.0), SPEED)
    through = 2 * math.pi * bearing.rotor_radius * CLEARANCE**3 * options.p_in / (12 * VISCOSITY * LENGTH)
    assert abs(film_loads(sol).side_flow) < ZERO_FORCE_TOL * through


def test_petroff_friction_of_a_centred_rotor():
    """Centred rotor: τ = μ ω R / F everywhere, T = 2π μ ω R³ L / F, power T ω."""
    bearing = Bearing(Cylindrical(RADIUS, CLEARANCE), LENGTH)
    loads = film_loads(
        solve_pressure(FilmProblem(bearing, FLUID, Grid(64, 17, LENGTH)), RotorPosition(0.0, 0.0), SPEED)
    )
    radius = bearing.rotor_radius
    torque = 2 * math.pi * VISCOSITY * SPEED * radius**3 * LENGTH / CLEARANCE
    assert loads.friction_torque == pytest.approx(torque, rel=PETROFF_TOL)
    assert loads.power_loss == pytest.approx(torque * SPEED, rel=PETROFF_TOL)


def test_extremes_and_force_components():
    """Minimum film F − e at the line of centres (placed on a node, where it is exact), the maximum pressure
    where the field peaks, and the force split along and across the line of centres; for a plain bearing
    the film pushes the rotor back towards the centre and along the rotation (f_r < 0, f_t > 0)."""
    grid = Grid(72, 17, LENGTH)
    alpha = -12 * grid.dtheta
    e = 0.6 * CLEARANCE
    position = RotorPosition(e * math.cos(alpha), e * math.sin(alpha))
    bearing = Bearing(Cylindrical(RADIUS, CLEARANCE), LENGTH)
    sol = solve_pressure(FilmProblem(bearing, FLUID, grid), position, SPEED)
    loads = film_loads(sol)
    assert loads.min_film == pytest.approx(CLEARANCE - e, rel=1e-9)  # rounding of radii of size R
    assert math.isclose(loads.min_film_theta, alpha % (2 * math.pi), abs_tol=1e-12)
    j, i = np.unravel_index(np.argmax(sol.pressure), grid.shape)
    assert loads.max_pressure == sol.pressure[j, i]
    assert (loads.max_pressure_theta, loads.max_pressure_z) == (grid.theta[j], grid.z[i])
    # Peak before the minimum film in the direction of rotation (converging wedge), i.e. at θ < α.
    assert -math.pi / 2 < np.angle(np.exp(1j * (loads.max_pressure_theta - alpha))) < 0.0
    fx, fy = loads.force
    assert loads.force_radial == pytest.approx(fx * math.cos(alpha) + fy * math.sin(alpha))
    assert loads.force_tangential == pytest.approx(-fx * math.sin(alpha) + fy * math.cos(alpha))
    assert math.hypot(loads.force_radial, loads.force_tangential) == pytest.approx(math.hypot(fx, fy))
    assert loads.force_radial < 0.0 < loads.force_tangential
