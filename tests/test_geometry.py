"""Geometry: the stator profiles and the rotor surface against their definitions (docs/conventions.md,
"Surfaces"), and one test per invalid geometric input, matching the message."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from hydrobearing.errors import InvalidParameterError
from hydrobearing.geometry import (
    Bearing,
    Composite,
    Cylindrical,
    Elliptical,
    Groove,
    RotorPosition,
    UserProfile,
    Worn,
    make_profile,
    rotor_surface,
)
from hydrobearing.reynolds.fluid import Fluid
from hydrobearing.reynolds.grid import Grid

RADIUS = 0.015  # m, the paper's elliptical and worn cases
CLEARANCE = 9e-5  # m
LENGTH = 0.02  # m

# Closed forms evaluated two ways (the profile code and an independent construction): agreement to a few
# rounding errors of numbers of size R = 0.015 m, i.e. ~1e-17 m; 1e-15 m leaves room for the sqrt.
GEOMETRY_TOL = 1e-15  # m
# The rotor surface from the branch-free formula against an intersection found by bisection to 1e-18 m.
INTERSECTION_TOL = 1e-14  # m


def _theta(n: int = 721) -> np.ndarray:
    return np.linspace(0.0, 2.0 * math.pi, n)


def test_cylindrical_is_a_circle():
    profile = Cylindrical(RADIUS, CLEARANCE)
    r = profile.surface(_theta(), 0.01)
    assert np.all(r == RADIUS)
    assert profile.rotor_radius == pytest.approx(RADIUS - CLEARANCE, abs=GEOMETRY_TOL)


@pytest.mark.parametrize("preload", [0.0, 0.4, 0.8])
def test_elliptical_lobes_are_circles_about_offset_centres(preload):
    """Each half of the bore is a circle of radius R_o about its lobe centre: the upper half (y > 0) about
    (0, −ε_p), the lower half about (0, +ε_p) (docs/conventions.md). Checked from the distance of the surface
    points to the lobe centres, not from the formula."""
    profile = Elliptical(RADIUS, CLEARANCE, preload)
    theta = _theta()
    r = profile.surface(theta, 0.0)
    x, y = r * np.cos(theta), r * np.sin(theta)
    eps_p = preload * CLEARANCE
    centre_y = np.where(np.sin(theta) >= 0.0, -eps_p, eps_p)
    assert np.max(np.abs(np.hypot(x, y - centre_y) - RADIUS)) < GEOMETRY_TOL
    # Clearance F(1 − m) at top and bottom; √(R_o² − ε_p²) − R_i ≈ F at the horizontal split.
    top_bottom = profile.surface(np.array([math.pi / 2, 3 * math.pi / 2]), 0.0) - profile.rotor_radius
    assert top_bottom == pytest.approx(CLEARANCE * (1 - preload), abs=GEOMETRY_TOL)
    split = profile.surface(np.array([0.0, math.pi]), 0.0) - profile.rotor_radius
    assert split == pytest.approx(math.sqrt(RADIUS**2 - eps_p**2) - profile.rotor_radius, abs=GEOMETRY_TOL)


@pytest.mark.parametrize(("depth", "angle_deg"), [(10e-6, 10.0), (50e-6, 30.0), (50e-6, -20.0)])
def test_worn_scar_depth_and_position(depth, angle_deg):
    """Dufrane's scar: deepest (d0) at θ = 3π/2 + γ, symmetric about that angle, zero outside the arc
    where the worn circle cuts the nominal bore, cos(θ − 3π/2 − γ) = 1 − d0 / F."""
    gamma = math.radians(angle_deg)
    profile = Worn(RADIUS, CLEARANCE, depth, gamma)
    deepest = 1.5 * math.pi + gamma
    assert profile.surface(np.array(deepest), 0.0) - RADIUS == pytest.approx(depth, abs=GEOMETRY_TOL)
    offsets = np.linspace(-math.pi, math.pi, 361)
    d = profile.deviation(deepest + offsets, 0.0)
    assert np.allclose(d, d[::-1], rtol=0.0, atol=GEOMETRY_TOL)
    half_arc = math.acos(1.0 - depth / CLEARANCE)
    assert np.all(d[np.abs(offsets) > half_arc + 1e-9] == 0.0)
    assert np.all(d[np.abs(offsets) < half_arc - 1e-9] > 0.0)


def test_composite_adds_the_deviations():
    ell = Elliptical(RADIUS, CLEARANCE, 0.4)
    wear = Worn(RADIUS, CLEARANCE, 50e-6, math.radians(10))
    both = Composite.of(ell, wear)
    theta = _theta()
    expected = RADIUS + ell.deviation(theta, 0.0) + wear.deviation(theta, 0.0)
    assert np.max(np.abs(both.surface(theta, 0.0) - expected)) < GEOMETRY_TOL
    assert make_profile("elliptical", RADIUS, CLEARANCE, 0.4, 50e-6, math.radians(10)) == both


def test_user_profile_with_axial_taper():
    taper = 2e-5  # m over the length
    profile = UserProfile(RADIUS, CLEARANCE, lambda t, z: RADIUS + taper * z / LENGTH + 0.0 * t)
    t, z = np.meshgrid(_theta(13), np.linspace(0.0, LENGTH, 5), indexing="ij")
    assert np.allclose(profile.surface(t, z), RADIUS + taper * z / LENGTH, rtol=0.0, atol=GEOMETRY_TOL)


def _ray_circle_distance(theta: float, xc: float, yc: float, radius: float) -> float:
    """Where the ray at angle θ from the origin meets the circle of ``radius`` about (xc, yc): bisection on
    the distance along the ray, independent of the closed form."""
    lo, hi = 0.0, 2.0 * radius
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        inside = math.hypot(mid * math.cos(theta) - xc, mid * math.sin(theta) - yc) < radius
        lo, hi = (mid, hi) if inside else (lo, mid)
    return 0.5 * (lo + hi)


def test_rotor_surface_is_the_ray_circle_intersection():
    radius = RADIUS - CLEARANCE
    position = RotorPosition(0.5 * CLEARANCE, -0.7 * CLEARANCE, tilt_x=1e-3, tilt_y=-2e-3)
    for z in (0.0, 0.3 * LENGTH, LENGTH):
        xc, yc = position.centre(z, LENGTH)
        for theta in np.linspace(0.0, 2 * math.pi, 17):
            expected = _ray_circle_distance(theta, float(xc), float(yc), radius)
            got = float(rotor_surface(np.array(theta), np.array(z), position, radius, LENGTH))
            assert abs(got - expected) < INTERSECTION_TOL


def test_tilt_moves_the_centre_linearly_about_mid_length():
    position = RotorPosition(1e-5, -2e-5, tilt_x=1e-3, tilt_y=5e-4)
    xc, yc = position.centre(np.array([0.0, LENGTH / 2, LENGTH]), LENGTH)
    assert np.allclose(xc, [1e-5 - 1e-3 * LENGTH / 2, 1e-5, 1e-5 + 1e-3 * LENGTH / 2], rtol=0, atol=1e-20)
    assert np.allclose(yc, [-2e-5 - 5e-4 * LENGTH / 2, -2e-5, -2e-5 + 5e-4 * LENGTH / 2], rtol=0, atol=1e-20)


def test_bearing_derived_sizes():
    bearing = Bearing(Cylindrical(RADIUS, CLEARANCE), LENGTH)
    assert bearing.slenderness == pytest.approx(LENGTH / (2 * (RADIUS - CLEARANCE)))
    assert bearing.projected_area == pytest.approx(LENGTH * 2 * (RADIUS - CLEARANCE))


# ---- invalid inputs: one test each, the message names the parameter -----------------------------------


def test_negative_clearance_is_refused():
    with pytest.raises(InvalidParameterError, match=r"clearance must be in \(0, inf\) m; got -1e-05"):
        Cylindrical(RADIUS, -1e-5)


def test_clearance_not_below_radius_is_refused():
    with pytest.raises(InvalidParameterError, match=r"clearance must be in \(0, 0.015\) m"):
        Cylindrical(RADIUS, RADIUS)


def test_preload_of_one_is_refused():
    with pytest.raises(InvalidParameterError, match=r"preload must be in \[0, 1\); got 1.0"):
        Elliptical(RADIUS, CLEARANCE, 1.0)


def test_preload_on_a_cylindrical_bore_is_refused():
    with pytest.raises(InvalidParameterError, match="preload must be 0 for geometry 'cylindrical'"):
        make_profile("cylindrical", RADIUS, CLEARANCE, preload=0.4)


def test_wear_deeper_than_allowed_is_refused():
    with pytest.raises(InvalidParameterError, match=r"wear_depth must be in \[0, 0.00018\] m; got 0.0002"):
        Worn(RADIUS, CLEARANCE, 2e-4, 0.0)


def test_wear_angle_out_of_range_is_refused():
    with pytest.raises(InvalidParameterError, match="wear_angle must be in"):
        Worn(RADIUS, CLEARANCE, 1e-5, 2.0)


def test_unknown_geometry_is_refused():
    with pytest.raises(InvalidParameterError, match="geometry must be one of 'cylindrical', 'elliptical', 'worn'"):
        make_profile("lemon", RADIUS, CLEARANCE)


def test_non_callable_user_profile_is_refused():
    with pytest.raises(InvalidParameterError, match="function must be callable"):
        UserProfile(RADIUS, CLEARANCE, 0.015)


def test_user_profile_returning_nan_is_refused():
    profile = UserProfile(RADIUS, CLEARANCE, lambda t, z: np.where(t > 1.0, np.nan, RADIUS))
    with pytest.raises(InvalidParameterError, match="function must return finite stator radii"):
        profile.surface(_theta(), 0.0)


@pytest.mark.parametrize(
    ("build", "name"),
    [
        (lambda: Cylindrical(math.nan, CLEARANCE), "stator_radius"),
        (lambda: Cylindrical(RADIUS, math.nan), "clearance"),
        (lambda: Elliptical(RADIUS, CLEARANCE, math.nan), "preload"),
        (lambda: Worn(RADIUS, CLEARANCE, math.nan, 0.0), "wear_depth"),
        (lambda: RotorPosition(math.nan, 0.0), "position.x"),
        (lambda: RotorPosition(0.0, 0.0, tilt_y=math.inf), "position.tilt_y"),
        (lambda: Fluid(math.nan), "viscosity"),
        (lambda: Bearing(Cylindrical(RADIUS, CLEARANCE), math.nan), "length"),
        (lambda: Groove(math.nan, 0.1), "groove.angle"),
        (lambda: Groove(0.0, 0.1, math.nan), "groove.pressure"),
    ],
    ids=lambda v: v if isinstance(v, str) else "",
)
def test_nan_is_refused(build, name):
    with pytest.raises(InvalidParameterError, match=rf"^{re.escape(name)} must be "):
        build()


def test_negative_length_is_refused():
    with pytest.raises(InvalidParameterError, match=r"length must be in \(0, inf\) m; got -0.02"):
        Bearing(Cylindrical(RADIUS, CLEARANCE), -LENGTH)


def test_groove_width_out_of_range_is_refused():
    with pytest.raises(InvalidParameterError, match=r"groove.width must be in \(0, 3.14159\) rad"):
        Groove(0.0, 4.0)


def test_too_coarse_angular_grid_is_refused():
    with pytest.raises(InvalidParameterError, match=r"n_theta must be an integer in \[16, inf\]; got 8"):
        Grid(8, 17, LENGTH)


def test_too_coarse_axial_grid_is_refused():
    with pytest.raises(InvalidParameterError, match=r"n_z must be an integer in \[5, inf\]; got 3"):
        Grid(64, 3, LENGTH)


def test_fractional_grid_size_is_refused():
    with pytest.raises(InvalidParameterError, match=r"n_theta must be an integer; got 64\.5"):
        Grid(64.5, 17, LENGTH)
