"""The pressure field: the short-bearing (Ocvirk) limit, uniform pressure, Reynolds cavitation as a
complementarity problem, and the inputs the solver refuses."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hydrobearing.dynamics import analytic
from hydrobearing.errors import ContactError, InvalidParameterError
from hydrobearing.geometry import Bearing, Cylindrical, Elliptical, Groove, RotorPosition
from hydrobearing.reynolds.fluid import Fluid
from hydrobearing.reynolds.grid import Grid
from hydrobearing.reynolds.loads import film_force
from hydrobearing.reynolds.options import ModelOptions
from hydrobearing.reynolds.pressure import solve_pressure
from hydrobearing.reynolds.problem import FilmProblem

# Friswell's example bearing (docs/conventions.md), whose length is varied for the short-bearing limit.
SB_RADIUS, SB_CLEARANCE, SB_VISCOSITY, SB_SPEED = 0.05, 1e-4, 0.1, 157.08
# The paper's elliptical case.
RADIUS, CLEARANCE, LENGTH, VISCOSITY, SPEED = 0.015, 9e-5, 0.02, 0.05449, 261.8

SLENDERNESS = (1 / 2, 1 / 4, 1 / 8, 1 / 16)  # L / D, falling towards the Ocvirk limit
# The Ocvirk model drops the circumferential pressure flow, O((L/D)²) beside the axial one. Over L/D = 1/2 …
# 1/16 the observed slope of log(error) against log(L/D) is 1.65 (pre-asymptotic: the film-rupture line,
# where ∂p/∂θ is large, keeps the slope below 2); 1.4 fails on an error that falls only like L/D.
SHORT_MIN_SLOPE = 1.4
# At L/D = 1/16 the largest pressure error is 1.2 % of the peak (measured); grid error is 0.1 % (128 × 33).
SHORT_PRESSURE_TOL_FINEST = 0.02
# Uniform pressure: a solve of a well-conditioned system with a zero Couette term; rounding only.
UNIFORM_TOL = 1e-12
# Complementarity: the active-set method is exact at convergence, so the residuals are rounding of the
# film system (condition ~1e6 on this grid) relative to max|b|: 1e-9 leaves three decades of room.
LCP_TOL = 1e-9
# Forces of two solves of the identical linear system (Reynolds with an empty cavitated set vs Gumbel).
SAME_SYSTEM_TOL = 1e-12


def _short_case(slenderness: float, n_theta: int = 128, n_z: int = 33):
    radius = SB_RADIUS - SB_CLEARANCE
    length = 2.0 * radius * slenderness
    bearing = Bearing(Cylindrical(SB_RADIUS, SB_CLEARANCE), length)
    return bearing, Grid(n_theta, n_z, length)


#: A fixed rotor position, ε = 0.6, line of centres 0.5 rad below +x (4th quadrant, as under a load).
SHORT_POSITION = RotorPosition(0.6 * SB_CLEARANCE * math.cos(-0.5), 0.6 * SB_CLEARANCE * math.sin(-0.5))


def _short_pressure_error(slenderness: float, velocity=(0.0, 0.0)) -> float:
    bearing, grid = _short_case(slenderness)
    options = ModelOptions(film="classical", cavitation="gumbel")
    sol = solve_pressure(
        FilmProblem(bearing, Fluid(SB_VISCOSITY), grid, options), SHORT_POSITION.with_velocity(*velocity), SB_SPEED
    )
    t, z = np.meshgrid(grid.theta, grid.z, indexing="ij")
    reference = analytic.short_bearing_pressure(
        t, z, (SHORT_POSITION.x, SHORT_POSITION.y), velocity, SB_CLEARANCE, bearing.length, SB_VISCOSITY, SB_SPEED
    )
    # The unclipped linear solution against the unclipped closed form: the same (full-film) problem.
    return float(np.max(np.abs(sol.raw_pressure - reference)) / np.max(np.abs(reference)))


def test_short_bearing_pressure_error_falls_with_slenderness():
    errors = np.array([_short_pressure_error(s) for s in SLENDERNESS])
    assert np.all(np.diff(errors) < 0.0), errors
    slope = np.polyfit(np.log(SLENDERNESS), np.log(errors), 1)[0]
    assert slope > SHORT_MIN_SLOPE, (slope, errors)
    assert errors[-1] < SHORT_PRESSURE_TOL_FINEST


def test_short_bearing_squeeze_pressure():
    """The squeeze term (docs/conventions.md, ∂h/∂t = −ẋ cos θ − ẏ sin θ) against the Ocvirk pressure of a moving
    centre: a wrong sign of either velocity component would make the error O(1)."""
    velocity = (0.3 * SB_CLEARANCE * SB_SPEED, -0.2 * SB_CLEARANCE * SB_SPEED)
    assert _short_pressure_error(SLENDERNESS[-1], velocity) < SHORT_PRESSURE_TOL_FINEST


@pytest.mark.parametrize("film", ["curved", "classical"])
def test_uniform_supply_pressure_everywhere(film):
    """p_in = p_out = groove pressure and a centred rotor: no wedge, no pressure difference, so p is that
    value everywhere (and the Gumbel clip changes nothing)."""
    supply = 2.5e5
    grooves = (Groove(math.pi / 2, math.radians(20), supply), Groove(-math.pi / 2, math.radians(20), supply))
    bearing = Bearing(Cylindrical(RADIUS, CLEARANCE), LENGTH, grooves)
    options = ModelOptions(film=film, p_in=supply, p_out=supply)
    sol = solve_pressure(
        FilmProblem(bearing, Fluid(VISCOSITY), Grid(72, 17, LENGTH), options), RotorPosition(0.0, 0.0), SPEED
    )
    assert np.max(np.abs(sol.pressure - supply)) / supply < UNIFORM_TOL
    assert np.max(np.abs(sol.raw_pressure - supply)) / supply < UNIFORM_TOL


def test_gumbel_clips_only_the_unknowns():
    bearing = Bearing(Elliptical(RADIUS, CLEARANCE, 0.4), LENGTH)
    options = ModelOptions(p_cav=-1e4)
    sol = solve_pressure(
        FilmProblem(bearing, Fluid(VISCOSITY), Grid(64, 17, LENGTH), options), _ELLIPTICAL_POSITION, SPEED
    )
    assert sol.raw_pressure.min() < options.p_cav  # the case does cavitate
    interior = sol.pressure[:, 1:-1]
    assert np.array_equal(interior, np.maximum(sol.raw_pressure[:, 1:-1], options.p_cav))
    assert np.all(sol.pressure[:, [0, -1]] == 0.0)  # the end planes keep p_in, p_out
    assert sol.iterations == 0 and sol.factorizations == 1 and sol.converged


def test_factor_is_kept_for_new_right_hand_sides():
    bearing = Bearing(Elliptical(RADIUS, CLEARANCE, 0.4), LENGTH)
    sol = solve_pressure(FilmProblem(bearing, Fluid(VISCOSITY), Grid(64, 17, LENGTH)), _ELLIPTICAL_POSITION, SPEED)
    again = sol.operator.expand(sol.solve_linear(sol.operator.rhs()))
    assert np.max(np.abs(again - sol.raw_pressure)) <= SAME_SYSTEM_TOL * np.max(np.abs(sol.raw_pressure))


# ---- Reynolds (Swift–Stieber) cavitation -------------------------------------------------------------

_ELLIPTICAL_POSITION = RotorPosition(0.1 * CLEARANCE, -0.35 * CLEARANCE)


@pytest.mark.parametrize("p_cav", [0.0, -2e4])
def test_reynolds_cavitation_is_complementary(p_cav):
    """p ≥ p_cav, w = A p − b ≥ 0 and (p − p_cav) w = 0 on every unknown node."""
    bearing = Bearing(Elliptical(RADIUS, CLEARANCE, 0.4), LENGTH)
    options = ModelOptions(cavitation="reynolds", p_cav=p_cav)
    sol = solve_pressure(
        FilmProblem(bearing, Fluid(VISCOSITY), Grid(96, 25, LENGTH), options), _ELLIPTICAL_POSITION, SPEED
    )
    assert sol.converged and sol.iterations >= 1, sol.message
    op = sol.operator
    unknown = op.free >= 0
    p = sol.pressure.ravel()[unknown]
    w = op.residual(sol.pressure)
    p_scale = np.max(np.abs(p - p_cav))
    w_scale = np.max(np.abs(op.rhs()))
    cavitated = p <= p_cav
    assert cavitated.sum() > 0.2 * p.size  # a real cavitated region, not a token one
    assert np.min(p - p_cav) >= -LCP_TOL * p_scale
    assert np.min(w) >= -LCP_TOL * w_scale
    assert np.max(np.abs((p - p_cav) * w)) <= LCP_TOL * p_scale * w_scale
    # Where the film is full, the Reynolds equation itself holds.
    assert np.max(np.abs(w[~cavitated])) <= LCP_TOL * w_scale


def test_reynolds_matches_gumbel_once_the_supply_prevents_cavitation():
    """Raising the supply pressure shrinks the cavitated region; once the linear solution is above p_cav
    everywhere the two models solve the same system and give the same force."""
    bearing = Bearing(Elliptical(RADIUS, CLEARANCE, 0.4), LENGTH)
    position = RotorPosition(0.05 * CLEARANCE, -0.1 * CLEARANCE)  # small eccentricity
    grid = Grid(64, 17, LENGTH)
    gaps, cavitated, last = [], [], None
    for supply in (0.0, 1e5, 2e5, 3e5, 5e5):
        kw = dict(p_in=supply, p_out=supply)
        gumbel = solve_pressure(FilmProblem(bearing, Fluid(VISCOSITY), grid, ModelOptions(**kw)), position, SPEED)
        reynolds = solve_pressure(
            FilmProblem(bearing, Fluid(VISCOSITY), grid, ModelOptions(cavitation="reynolds", **kw)), position, SPEED
        )
        f_g, f_r = film_force(gumbel), film_force(reynolds)
        gaps.append(np.linalg.norm(f_r - f_g) / np.linalg.norm(f_g))
        cavitated.append(int((~reynolds.active).sum()))
        last = (gumbel, reynolds)
    assert np.all(np.diff(cavitated) <= 0) and cavitated[0] > 0 and cavitated[-1] == 0, cavitated
    assert gaps[0] > 0.05  # with ambient ends the two models do differ
    gumbel, reynolds = last
    assert gumbel.raw_pressure.min() > 0.0  # no cavitation at the highest supply
    assert reynolds.iterations == 0 and reynolds.message == "no cavitation"
    assert gaps[-1] < SAME_SYSTEM_TOL


# ---- refused inputs ------------------------------------------------------------------------------------


def test_rotor_touching_the_stator_raises_contact_error():
    bearing = Bearing(Cylindrical(RADIUS, CLEARANCE), LENGTH)
    with pytest.raises(ContactError, match="film thickness must be > 0 everywhere"):
        solve_pressure(
            FilmProblem(bearing, Fluid(VISCOSITY), Grid(64, 17, LENGTH)), RotorPosition(0.0, -1.01 * CLEARANCE), SPEED
        )


def test_tilted_rotor_touching_at_one_end_raises_contact_error():
    """Centred at mid-length, but tilted so that the ends cross the bore: contact found at z = 0 or L."""
    bearing = Bearing(Cylindrical(RADIUS, CLEARANCE), LENGTH)
    tilt = 2.2 * CLEARANCE / LENGTH
    with pytest.raises(ContactError, match=r"film thickness must be > 0.*z = (0|0\.02) m"):
        solve_pressure(
            FilmProblem(bearing, Fluid(VISCOSITY), Grid(64, 17, LENGTH)), RotorPosition(0.0, 0.0, tilt_y=tilt), SPEED
        )


def test_groove_narrower_than_the_grid_spacing_is_refused():
    grid = Grid(64, 17, LENGTH)
    # Centred half-way between two nodes and narrower than the spacing: it covers no node.
    narrow = Groove(0.5 * grid.dtheta * 17, 0.5 * grid.dtheta, 1e5)
    bearing = Bearing(Cylindrical(RADIUS, CLEARANCE), LENGTH, (narrow,))
    with pytest.raises(InvalidParameterError, match="groove 0 width must be at least the grid spacing"):
        solve_pressure(FilmProblem(bearing, Fluid(VISCOSITY), grid), RotorPosition(0.0, 0.0), SPEED)


def test_groove_narrower_than_the_grid_spacing_is_refused_wherever_it_sits():
    grid = Grid(64, 17, LENGTH)
    narrow = Groove(16 * grid.dtheta, 0.5 * grid.dtheta, 1e5)  # centred on node 16
    bearing = Bearing(Cylindrical(RADIUS, CLEARANCE), LENGTH, (narrow,))
    with pytest.raises(InvalidParameterError, match="groove 0 width"):
        solve_pressure(FilmProblem(bearing, Fluid(VISCOSITY), grid), RotorPosition(0.0, 0.0), SPEED)


def test_overlapping_grooves_are_refused():
    grooves = (Groove(0.0, 0.4, 1e5), Groove(0.3, 0.4, 1e5))
    bearing = Bearing(Cylindrical(RADIUS, CLEARANCE), LENGTH, grooves)
    with pytest.raises(InvalidParameterError, match="grooves must not overlap; groove 1"):
        solve_pressure(FilmProblem(bearing, Fluid(VISCOSITY), Grid(64, 17, LENGTH)), RotorPosition(0.0, 0.0), SPEED)


def test_unknown_film_model_is_refused():
    with pytest.raises(InvalidParameterError, match="film must be one of 'curved', 'classical'; got 'thin'"):
        ModelOptions(film="thin")


def test_unknown_cavitation_model_is_refused():
    with pytest.raises(InvalidParameterError, match="cavitation must be one of 'gumbel', 'reynolds'"):
        ModelOptions(cavitation="elrod")


def test_nan_boundary_pressure_is_refused():
    with pytest.raises(InvalidParameterError, match="p_in must be a finite number; got nan"):
        ModelOptions(p_in=math.nan)
