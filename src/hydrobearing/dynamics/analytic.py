"""Closed-form reference solutions for plain journal bearings, in the project frame.

Frame and signs as docs/conventions.md: stator centre at the origin, x horizontal, y up, theta counter-clockwise
from +x, the rotor spinning counter-clockwise at ``speed`` = omega > 0, the rotor centre at
``position`` = (x, y); forces are the film force on the rotor; ``K = -df/dq``, ``C = -df/dq_dot``. Film
thickness in the thin-film approximation: ``h = c - x cos(theta) - y sin(theta)``.

Short bearing (Ocvirk [1]_, as in Friswell et al. [2]_ section 5.5)
    The circumferential pressure flow is neglected beside the axial one:
    ``h^3 / (12 mu) d2p/dz2 = (omega / 2) dh/dtheta + dh/dt`` with ``p = 0`` at ``z = 0`` and ``z = L``.
    :func:`short_bearing_pressure`, :func:`short_bearing_forces` (numerical in theta, exact in z),
    and the closed forms :func:`short_bearing_load`, :func:`short_bearing_attitude`,
    :func:`short_bearing_equilibrium`, :func:`short_bearing_coefficients`.
Long bearing (Sommerfeld, half-Sommerfeld cavitation [3]_)
    :func:`long_bearing_forces`.

These are references for the finite-difference solver (the limits L/D -> 0 and L/D -> infinity), not
bearing models in their own right.

References
----------
.. [1] F. W. Ocvirk, "Short-bearing approximation for full journal bearings", NACA TN 2808, 1952.
.. [2] M. I. Friswell, J. E. T. Penny, S. D. Garvey, A. W. Lees, *Dynamics of Rotating Machines*,
   Cambridge University Press, 2010, section 5.5 and example 5.5.1.
.. [3] B. J. Hamrock, S. R. Schmid, B. O. Jacobson, *Fundamentals of Fluid Film Lubrication*, 2nd ed.,
   Marcel Dekker, 2004 (infinitely long journal bearing, half-Sommerfeld solution).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import brentq

from .._checks import check_choice, check_finite, check_positive, check_range
from ..errors import ContactError, InvalidParameterError, LoadCapacityError

__all__ = [
    "SHORT_BEARING_CAVITATION",
    "long_bearing_forces",
    "short_bearing_attitude",
    "short_bearing_coefficients",
    "short_bearing_equilibrium",
    "short_bearing_forces",
    "short_bearing_load",
    "short_bearing_pressure",
]

# "gumbel": half-Sommerfeld, negative pressures set to zero when integrating (the paper's choice);
# "none": full Sommerfeld, the linear solution with its sub-ambient half kept.
SHORT_BEARING_CAVITATION = ("gumbel", "none")

# Gauss-Legendre nodes for the theta integral of the short-bearing force over the positive-pressure
# half of the film. The integrand is analytic there (its ends are the zeros of the pressure, found in
# closed form), so the rule converges geometrically; 256 nodes give ~1e-15 relative up to eps ~ 0.99
# (the nearest singularity, h = 0, lies acosh(1 / eps) ~ 0.14 off the real axis at eps = 0.99).
_N_GAUSS = 256
_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(_N_GAUSS)

# brentq stops at the eccentricity ratio where the load formula overflows to nonsense; beyond it no
# film can carry the load. At 1 - 1e-12 the short-bearing load is ~1e24 times its eps = 0.5 value.
_EPS_MAX = 1.0 - 1e-12


def _check_position(position: Sequence[float], clearance: float) -> tuple[float, float]:
    """Return (x, y) after checking that the rotor centre lies strictly inside the clearance circle."""
    try:
        x, y = (check_finite("position", v) for v in position)
    except (TypeError, ValueError) as exc:
        if isinstance(exc, InvalidParameterError):
            raise
        raise InvalidParameterError(f"position must be a pair (x, y) of finite numbers, m; got {position!r}") from None
    if math.hypot(x, y) >= clearance:
        raise ContactError(
            f"position must lie inside the clearance circle |position| < {clearance:g} m; "
            f"got ({x:g}, {y:g}), |position| = {math.hypot(x, y):g} m"
        )
    return x, y


def _check_velocity(velocity: Sequence[float]) -> tuple[float, float]:
    try:
        vx, vy = (check_finite("velocity", v) for v in velocity)
    except (TypeError, ValueError) as exc:
        if isinstance(exc, InvalidParameterError):
            raise
        raise InvalidParameterError(
            f"velocity must be a pair (vx, vy) of finite numbers, m/s; got {velocity!r}"
        ) from None
    return vx, vy


def short_bearing_pressure(
    theta: ArrayLike,
    z: ArrayLike,
    position: Sequence[float],
    velocity: Sequence[float],
    clearance: float,
    length: float,
    viscosity: float,
    speed: float,
) -> np.ndarray:
    """Short-bearing (Ocvirk) pressure, not clipped.

    ``p = (6 mu / h^3) ((omega / 2) dh/dtheta + dh/dt) (z'^2 - L^2 / 4)`` with ``z' = z - L / 2``,
    ``h = c - x cos(theta) - y sin(theta)``, ``dh/dtheta = x sin(theta) - y cos(theta)``,
    ``dh/dt = -vx cos(theta) - vy sin(theta)``. It solves
    ``h^3 / (12 mu) d2p/dz2 = (omega / 2) dh/dtheta + dh/dt`` with ``p(0) = p(L) = 0`` [1]_. The journal
    radius does not appear: ``U / R = omega``.

    Parameters
    ----------
    theta : array_like, rad
        Angle counter-clockwise from +x.
    z : array_like, m
        Axial coordinate in ``[0, L]``; broadcast against ``theta``.
    position : (x, y), m
        Rotor centre, inside the clearance circle.
    velocity : (vx, vy), m/s
        Rotor centre velocity.
    clearance : float, m
        Radial clearance c > 0.
    length : float, m
        Bearing length L > 0.
    viscosity : float, Pa s
        Dynamic viscosity > 0.
    speed : float, rad/s
        Rotor angular speed omega (counter-clockwise positive).

    Returns
    -------
    p : ndarray, Pa
        Gauge pressure, broadcast shape of ``theta`` and ``z``; negative where the film diverges (apply
        the cavitation condition yourself, e.g. ``np.maximum(p, 0)`` for half-Sommerfeld).

    Raises
    ------
    InvalidParameterError
        For a non-positive clearance, length or viscosity, or non-finite inputs.
    ContactError
        If the rotor centre is not strictly inside the clearance circle (``h <= 0`` somewhere).
    """
    c = check_positive("clearance", clearance, unit="m")
    length = check_positive("length", length, unit="m")
    mu = check_positive("viscosity", viscosity, unit="Pa s")
    omega = check_finite("speed", speed)
    x, y = _check_position(position, c)
    vx, vy = _check_velocity(velocity)
    theta = np.asarray(theta, dtype=float)
    z = np.asarray(z, dtype=float)
    cos, sin = np.cos(theta), np.sin(theta)
    h = c - x * cos - y * sin
    drive = 0.5 * omega * (x * sin - y * cos) - vx * cos - vy * sin
    zc = z - 0.5 * length
    return 6.0 * mu / h**3 * drive * (zc * zc - 0.25 * length * length)


def short_bearing_forces(
    position: Sequence[float],
    velocity: Sequence[float],
    radius: float,
    clearance: float,
    length: float,
    viscosity: float,
    speed: float,
    cavitation: str = "gumbel",
) -> np.ndarray:
    """Film force on the rotor from the short-bearing pressure, for any rotor position and velocity.

    ``f = -R int int p (cos(theta), sin(theta)) dtheta dz`` (docs/conventions.md, "Forces"). The z-integral is
    exact, ``int_0^L (z'^2 - L^2/4) dz = -L^3 / 6``. The sign of the pressure depends on theta only:
    ``(omega/2) dh/dtheta + dh/dt = A sin(theta) + B cos(theta)`` with ``A = omega x / 2 - vy``,
    ``B = -omega y / 2 - vx``, so the pressure is positive on exactly one half-turn whose ends are known in
    closed form, and the half-Sommerfeld clip ``p >= 0`` is exact. The theta-integral over that half-turn
    uses a fixed Gauss-Legendre rule (smooth in the inputs, so finite differences of the force are clean).

    Parameters
    ----------
    position : (x, y), m
        Rotor centre, strictly inside the clearance circle.
    velocity : (vx, vy), m/s
        Rotor centre velocity.
    radius : float, m
        Journal radius R > 0.
    clearance : float, m
        Radial clearance c > 0.
    length : float, m
        Bearing length L > 0.
    viscosity : float, Pa s
        Dynamic viscosity > 0.
    speed : float, rad/s
        Rotor angular speed omega (counter-clockwise positive).
    cavitation : {"gumbel", "none"}
        ``"gumbel"``: half-Sommerfeld, ``p`` clipped at 0 (the closed forms of Friswell et al. [2]_ use
        this); ``"none"``: the full, unclipped film.

    Returns
    -------
    force : ndarray, shape (2,), N
        ``(f_x, f_y)``, the film force on the rotor. For the equilibrium under a downward load W it is
        ``(0, W)``.

    Raises
    ------
    InvalidParameterError
        For a non-positive radius, clearance, length or viscosity, non-finite inputs or an unknown
        ``cavitation``.
    ContactError
        If the rotor centre is not strictly inside the clearance circle.
    """
    r = check_positive("radius", radius, unit="m")
    c = check_positive("clearance", clearance, unit="m")
    length = check_positive("length", length, unit="m")
    mu = check_positive("viscosity", viscosity, unit="Pa s")
    omega = check_finite("speed", speed)
    check_choice("cavitation", cavitation, SHORT_BEARING_CAVITATION)
    x, y = _check_position(position, c)
    vx, vy = _check_velocity(velocity)

    a_coef = 0.5 * omega * x - vy
    b_coef = -0.5 * omega * y - vx
    if a_coef == 0.0 and b_coef == 0.0:
        return np.zeros(2)  # no wedge and no squeeze: no pressure
    # A sin + B cos = rho sin(theta + beta); negative (positive pressure) for theta + beta in (pi, 2 pi).
    beta = math.atan2(b_coef, a_coef)
    if cavitation == "gumbel":
        start, span = math.pi - beta, math.pi
    else:
        start, span = -beta, 2.0 * math.pi
    theta = start + 0.5 * span * (_GAUSS_X + 1.0)
    weights = 0.5 * span * _GAUSS_W
    cos, sin = np.cos(theta), np.sin(theta)
    h = c - x * cos - y * sin
    drive = a_coef * sin + b_coef * cos
    # int_0^L p dz = -(mu L^3 / h^3) drive; f = -R int (int p dz) (cos, sin) dtheta.
    axial = mu * length**3 * drive / h**3
    return r * np.array([np.dot(weights, axial * cos), np.dot(weights, axial * sin)])


def short_bearing_load(
    eccentricity_ratio: float,
    radius: float,
    clearance: float,
    length: float,
    viscosity: float,
    speed: float,
) -> float:
    """Load carried by a short bearing at a given eccentricity ratio (half-Sommerfeld).

    ``W = mu omega R L^3 eps / (4 c^2 (1 - eps^2)^2) sqrt(pi^2 (1 - eps^2) + 16 eps^2)`` ([2]_ section 5.5,
    docs/conventions.md).

    Parameters
    ----------
    eccentricity_ratio : float
        eps = e / c in [0, 1).
    radius : float, m
        Journal radius R > 0.
    clearance : float, m
        Radial clearance c > 0.
    length : float, m
        Bearing length L > 0.
    viscosity : float, Pa s
        Dynamic viscosity > 0.
    speed : float, rad/s
        Rotor angular speed omega > 0.

    Returns
    -------
    load : float, N
    """
    eps = check_range("eccentricity_ratio", eccentricity_ratio, 0.0, 1.0, closed="left")
    r = check_positive("radius", radius, unit="m")
    c = check_positive("clearance", clearance, unit="m")
    length = check_positive("length", length, unit="m")
    mu = check_positive("viscosity", viscosity, unit="Pa s")
    omega = check_positive("speed", speed, unit="rad/s")
    return _load(eps, mu * omega * r * length**3 / (4.0 * c * c))


def _load(eps: float, scale: float) -> float:
    one_minus = 1.0 - eps * eps
    return scale * eps / one_minus**2 * math.sqrt(math.pi**2 * one_minus + 16.0 * eps * eps)


def short_bearing_attitude(eccentricity_ratio: float) -> float:
    """Short-bearing attitude angle, ``tan(phi) = pi sqrt(1 - eps^2) / (4 eps)`` ([2]_ section 5.5).

    Parameters
    ----------
    eccentricity_ratio : float
        eps in [0, 1).

    Returns
    -------
    attitude_angle : float, rad
        In (0, pi/2]; measured from the load line to the line of centres in the direction of rotation
        (docs/conventions.md). pi/2 at eps = 0 (the limit).
    """
    eps = check_range("eccentricity_ratio", eccentricity_ratio, 0.0, 1.0, closed="left")
    return math.atan2(math.pi * math.sqrt(1.0 - eps * eps), 4.0 * eps)


def short_bearing_equilibrium(
    load: float,
    radius: float,
    clearance: float,
    length: float,
    viscosity: float,
    speed: float,
) -> dict:
    """Short-bearing equilibrium under a downward static load.

    Solves :func:`short_bearing_load` ``= load`` for eps (``scipy.optimize.brentq``; the load is monotonic
    in eps), then places the rotor at the attitude angle: ``x = e sin(phi)``, ``y = -e cos(phi)``, in the
    4th quadrant (docs/conventions.md, ``phi = atan2(x, -y)``).

    Parameters
    ----------
    load : float, N
        Static load W > 0 on the rotor, acting in -y.
    radius, clearance, length, viscosity : float
        As in :func:`short_bearing_load` (m, m, m, Pa s).
    speed : float, rad/s
        Rotor angular speed omega > 0.

    Returns
    -------
    dict
        ``eccentricity_ratio`` (float), ``attitude_angle`` (float, rad), ``position`` (ndarray, shape (2,),
        m: the rotor centre (x, y)).

    Raises
    ------
    InvalidParameterError
        For a non-positive input.
    LoadCapacityError
        If the load needs eps > 1 - 1e-12 (no film carries it).
    """
    w = check_positive("load", load, unit="N")
    r = check_positive("radius", radius, unit="m")
    c = check_positive("clearance", clearance, unit="m")
    length = check_positive("length", length, unit="m")
    mu = check_positive("viscosity", viscosity, unit="Pa s")
    omega = check_positive("speed", speed, unit="rad/s")
    scale = mu * omega * r * length**3 / (4.0 * c * c)
    if _load(_EPS_MAX, scale) < w:
        raise LoadCapacityError(
            f"load {w:g} N exceeds what a short-bearing film carries at this speed "
            f"(eccentricity ratio would exceed {_EPS_MAX!r})"
        )
    # Solved on the relative residual so that the tolerance does not depend on the size of W.
    eps = brentq(lambda e: _load(e, scale) / w - 1.0, 0.0, _EPS_MAX, xtol=1e-16, rtol=4 * np.finfo(float).eps)
    phi = short_bearing_attitude(eps)
    e = eps * c
    return {
        "eccentricity_ratio": float(eps),
        "attitude_angle": phi,
        "position": np.array([e * math.sin(phi), -e * math.cos(phi)]),
    }


def short_bearing_coefficients(
    eccentricity_ratio: float, load: float, clearance: float, speed: float
) -> tuple[np.ndarray, np.ndarray]:
    """Short-bearing stiffness and damping at the equilibrium under a downward load.

    Closed forms of Friswell et al. [2]_ section 5.5 as written in docs/conventions.md, with
    ``h0 = 1 / (pi^2 (1 - eps^2) + 16 eps^2)^(3/2)``, ``a = W / c``, ``b = W / (c omega)``,
    ``s = sqrt(1 - eps^2)``. ``K = -df/dq`` and ``C = -df/dq_dot`` with q = (x, y).

    Parameters
    ----------
    eccentricity_ratio : float
        eps in (0, 1): the equilibrium of ``load`` (:func:`short_bearing_equilibrium`); the cross terms
        are singular at eps = 0.
    load : float, N
        Static load W > 0 (downward).
    clearance : float, m
        Radial clearance c > 0.
    speed : float, rad/s
        Rotor angular speed omega > 0.

    Returns
    -------
    stiffness : ndarray, shape (2, 2), N/m
        ``[[K_xx, K_xy], [K_yx, K_yy]]``.
    damping : ndarray, shape (2, 2), N s/m
        ``[[C_xx, C_xy], [C_yx, C_yy]]``, symmetric.
    """
    eps = check_range("eccentricity_ratio", eccentricity_ratio, 0.0, 1.0, closed="neither")
    w = check_positive("load", load, unit="N")
    c = check_positive("clearance", clearance, unit="m")
    omega = check_positive("speed", speed, unit="rad/s")
    pi2, e2 = math.pi**2, eps * eps
    one_minus = 1.0 - e2
    s = math.sqrt(one_minus)
    h0 = 1.0 / (pi2 * one_minus + 16.0 * e2) ** 1.5
    a = w / c
    b = w / (c * omega)
    k_xx = 4.0 * a * h0 * (pi2 * (2.0 - e2) + 16.0 * e2)
    k_xy = math.pi * a * h0 * (pi2 * one_minus**2 - 16.0 * e2 * e2) / (eps * s)
    k_yx = -math.pi * a * h0 * (pi2 * one_minus * (1.0 + 2.0 * e2) + 32.0 * e2 * (1.0 + e2)) / (eps * s)
    k_yy = 4.0 * a * h0 * (pi2 * (1.0 + 2.0 * e2) + 32.0 * e2 * (1.0 + e2) / one_minus)
    c_xx = 2.0 * math.pi * b * h0 * s * (pi2 * (1.0 + 2.0 * e2) - 16.0 * e2) / eps
    c_xy = -8.0 * b * h0 * (pi2 * (1.0 + 2.0 * e2) - 16.0 * e2)
    c_yy = 2.0 * math.pi * b * h0 * (pi2 * one_minus**2 + 48.0 * e2) / (eps * s)
    return np.array([[k_xx, k_xy], [k_yx, k_yy]]), np.array([[c_xx, c_xy], [c_xy, c_yy]])


def long_bearing_forces(
    position: Sequence[float],
    radius: float,
    clearance: float,
    length: float,
    viscosity: float,
    speed: float,
) -> np.ndarray:
    """Film force on the rotor of an infinitely long bearing, half-Sommerfeld (no squeeze).

    With ``psi`` measured from the thickest film in the direction of rotation, ``h = c (1 + eps cos psi)``
    and the Sommerfeld pressure
    ``p = (6 mu omega R^2 / c^2) eps sin(psi) (2 + eps cos psi) / ((2 + eps^2) (1 + eps cos psi)^2)``,
    clipped at 0 (positive for psi in (0, pi)), integrated over the length L, gives [3]_

    - along the line of centres, towards the bore centre: ``12 mu omega R^3 L eps^2 / (c^2 (2 + eps^2)
      (1 - eps^2))``;
    - across it, in the direction of rotation: ``6 pi mu omega R^3 L eps / (c^2 (2 + eps^2)
      sqrt(1 - eps^2))``.

    Parameters
    ----------
    position : (x, y), m
        Rotor centre, strictly inside the clearance circle.
    radius : float, m
        Journal radius R > 0.
    clearance : float, m
        Radial clearance c > 0.
    length : float, m
        Bearing length L > 0 (the force is per unit length times L: no end leakage).
    viscosity : float, Pa s
        Dynamic viscosity > 0.
    speed : float, rad/s
        Rotor angular speed omega > 0 (counter-clockwise).

    Returns
    -------
    force : ndarray, shape (2,), N
        ``(f_x, f_y)`` on the rotor.
    """
    r = check_positive("radius", radius, unit="m")
    c = check_positive("clearance", clearance, unit="m")
    length = check_positive("length", length, unit="m")
    mu = check_positive("viscosity", viscosity, unit="Pa s")
    omega = check_positive("speed", speed, unit="rad/s")
    x, y = _check_position(position, c)
    e = math.hypot(x, y)
    if e == 0.0:
        return np.zeros(2)
    eps = e / c
    scale = mu * omega * r**3 * length / c**2
    radial = 12.0 * scale * eps * eps / ((2.0 + eps * eps) * (1.0 - eps * eps))
    tangential = 6.0 * math.pi * scale * eps / ((2.0 + eps * eps) * math.sqrt(1.0 - eps * eps))
    n = np.array([x, y]) / e  # unit vector from the bore centre to the rotor centre
    t = np.array([-n[1], n[0]])  # n turned by +90 degrees, the direction of rotation
    return -radial * n + tangential * t
