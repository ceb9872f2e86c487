"""Film thickness and the coefficients C0, C1, C2 of the Reynolds equation.

The Reynolds equation with the film curvature kept (docs/conventions.md, "Reynolds equation") reads

    d/dtheta (C1 dp/dtheta) + d/dz (C2 dp/dz) = dC0/dtheta,

with C0, C1, C2 functions of the stator radius ``r_o = R_o(theta, z)``, the rotor surface radius
``r_i = R_theta(theta, z)``, the viscosity and the rotor surface speed. Two film models share this form:

``"curved"``
    The closed forms of docs/conventions.md, which keep the curvature of the film.
``"classical"``
    Their thin-film limit, the classical Reynolds equation multiplied by ``r_i``:
    ``C1 = -h^3 / (12 mu r_i)``, ``C2 = -r_i h^3 / (12 mu)``, ``C0 = -U h / 2``.

The two differ by O(h / r_i).

Why the closed forms are not evaluated as printed
-------------------------------------------------
As printed, C1 and C2 combine terms of size ``r^2 ln r`` into a result of size ``h^3 / r``: in double
precision C1 is about 10 % wrong at ``h / r = 2e-5`` and meaningless below, while a bearing with
R = 0.2 m and F = 0.1 mm reaches ``h / r = 5e-5`` at eps = 0.9. With ``a = r_i``, ``t = h / a``,
``L = log(1 + t)`` and ``s = t (2 + t)`` the closed forms reduce exactly (checked with mpmath at 50
digits) to

    C1 = a^2 / (4 mu) f,    f = 2 (1 + t)^2 L^2 / s - s / 2                 (~ -t^3 / 3)
    C2 = -a^4 / (16 mu) g,  g = s [(1 + t)^2 + 1 - s / L]                   (~ 4 t^3 / 3)
    C0 = -U a q,            q = (1 + t)^2 L / s - 1 / 2                     (~ t / 2)

in which the large logarithms are gone but f and g still cancel terms of size t into a result of size
t^3. The substitution ``u = t / (2 + t) = h / (r_o + r_i)``, for which ``1 + t = (1 + u) / (1 - u)``
and ``L = 2 artanh(u)``, isolates that cancellation in two functions with sign-definite series:

    D(u) = (1 - u^2) artanh(u) - u = -sum_{k>=1} 2 u^(2k+1) / (4k^2 - 1)
    E(u) = (1 + u^2) artanh(u) - u = +sum_{k>=1} 4k u^(2k+1) / (4k^2 - 1)

(term by term from ``artanh(u) = sum u^(2k+1) / (2k+1)``), and then, with ``A = artanh(u)``,

    f = 2 D (2u + D) / (u (1 - u)^2),   g = 8 u E / ((1 - u)^4 A),   q = A + E / (2u).

Nothing cancels in these three once D and E are accurate. D and E are summed from their series for
``u < _SERIES_U_MAX`` (the series converges like ``u^2``, so few terms are needed) and from their
closed forms above, where the cancellation costs only a factor ``1 / u^2`` of the precision. The
relative error of C0, C1 and C2 is a few units in the last place for every ``h / r_i`` (tested against
the printed formulas in 60-digit arithmetic from ``h / r = 1e-1`` to ``1e-7``).

What this module cannot repair: ``h`` is formed as ``r_o - r_i``, which is exact for the two floats
given, but those floats carry the rounding of numbers of size R, so a caller that builds ``r_i`` from
the rotor position limits the relative accuracy of h itself to about ``1e-16 R / h``.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

from .._checks import check_choice
from . import kernels

__all__ = [
    "FILM_MODELS",
    "couette_coefficient",
    "film_coefficients",
    "film_thickness",
    "reynolds_coefficients",
    "reynolds_coefficients_derivative",
    "squeeze_coefficient",
]

FILM_MODELS = ("curved", "classical")

# Below this u = h / (r_o + r_i) (h / r_i < 1.33) D and E are summed from their series. Measured against
# 60-digit mpmath: the closed forms of D / u^3 and E / u^3 lose about a factor 1 / u^2 of the double
# precision (relative error 1.5e-13 at u = 0.05, 9e-15 at 0.2, 1.5e-15 at 0.4), while the series with
# _N_TERMS terms stays at 1.4e-16 up to u = 0.4 (truncation < u^(2 _N_TERMS) / (4 _N_TERMS^2) ~ 1e-19).
_SERIES_U_MAX = 0.4
_N_TERMS = 20

# Series coefficients, in powers of u^2, of D(u) / u^3 and E(u) / u^3 (k = 1 .. _N_TERMS), from the
# exact term-by-term expansion of artanh given in the module docstring.
_K = np.arange(1, _N_TERMS + 1, dtype=float)
_D_SERIES = -2.0 / (4.0 * _K**2 - 1.0)
_E_SERIES = 4.0 * _K / (4.0 * _K**2 - 1.0)
# artanh(u) / u = sum_{k>=0} u^(2k) / (2k + 1): used on the series branch so that h = 0 gives finite
# values (zero coefficients) instead of 0 / 0.
_A_SERIES = 1.0 / (2.0 * np.arange(_N_TERMS + 1, dtype=float) + 1.0)
#: The series and where they apply, as the compiled kernels take them (:mod:`hydrobearing.reynolds.kernels`).
SERIES = (_D_SERIES, _E_SERIES, _A_SERIES, _SERIES_U_MAX, _N_TERMS)


def _horner(coefficients: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Evaluate ``sum_j coefficients[j] x^j`` (Horner's scheme, highest power first)."""
    out = np.full_like(x, coefficients[-1])
    for c in coefficients[-2::-1]:
        out = out * x + c
    return out


def _terms_needed(u2_max: float) -> int:
    """Series terms for ~1e-17 relative truncation at the largest u² (all terms share one sign, so the
    first omitted term bounds the error). Bearings have u ~ h / 2R ~ 1e-3, where 3 terms suffice; the
    full _N_TERMS are kept for u up to _SERIES_U_MAX."""
    if u2_max <= 0.0:
        return 1
    return int(min(_N_TERMS, max(1, np.ceil(np.log(1e-17) / np.log(u2_max)))))


def _defects(r_o: np.ndarray, r_i: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Return ``u``, ``D / u^3``, ``E / u^3`` and ``artanh(u) / u`` (module docstring), accurately.

    The scaled forms stay finite at ``u = 0`` (``h = 0``), where the unscaled ones would give 0 / 0.
    """
    h = r_o - r_i  # exact (Sterbenz) whenever r_i / 2 <= r_o <= 2 r_i
    u = h / (r_o + r_i)
    u2 = u * u
    small = np.abs(u) < _SERIES_U_MAX
    n = _terms_needed(float(np.max(u2, where=small, initial=0.0)))
    d_series = _horner(_D_SERIES[:n], u2)
    e_series = _horner(_E_SERIES[:n], u2)
    a_series = _horner(_A_SERIES[: n + 1], u2)
    if small.all():  # every bearing film (u ~ h / 2R ~ 1e-3): the closed forms are not needed
        return u, d_series, e_series, a_series
    with np.errstate(divide="ignore", invalid="ignore"):
        # artanh(u) = log1p(t) / 2 with t = h / r_i: both forms are accurate; log1p(t) avoids the
        # relative rounding of 1 + u in artanh's own argument for u near 1 (a thick film).
        a = 0.5 * np.log1p(h / r_i)
        u3 = u2 * u
        d_closed = ((1.0 - u2) * a - u) / u3
        e_closed = ((1.0 + u2) * a - u) / u3
        a_closed = a / u
    d_scaled = np.where(small, d_series, d_closed)
    e_scaled = np.where(small, e_series, e_closed)
    a_scaled = np.where(small, a_series, a_closed)
    return u, d_scaled, e_scaled, a_scaled


def film_thickness(r_o: ArrayLike, r_i: ArrayLike) -> np.ndarray:
    """Film thickness ``h = r_o - r_i``.

    Parameters
    ----------
    r_o : array_like, m
        Stator radius ``R_o(theta, z)``.
    r_i : array_like, m
        Rotor surface radius ``R_theta(theta, z)`` along the same ray.

    Returns
    -------
    h : ndarray, m
        Broadcast shape of the inputs. Not checked: callers refuse ``h <= 0`` (``ContactError``).
    """
    return np.subtract(np.asarray(r_o, dtype=float), np.asarray(r_i, dtype=float))


def film_coefficients(
    r_o: ArrayLike, r_i: ArrayLike, viscosity: ArrayLike, model: str = "curved"
) -> tuple[np.ndarray, np.ndarray]:
    """Diffusion coefficients C1 (theta direction) and C2 (axial) of the Reynolds equation.

    Parameters
    ----------
    r_o : array_like, m
        Stator radius ``R_o(theta, z)``.
    r_i : array_like, m
        Rotor surface radius ``R_theta(theta, z)``; ``r_o > r_i`` (not checked here).
    viscosity : array_like, Pa s
        Dynamic viscosity, > 0 (not checked here; ``Fluid`` checks it).
    model : {"curved", "classical"}
        ``"curved"``: the closed forms of docs/conventions.md, evaluated without cancellation (module
        docstring); ``"classical"``: their thin-film limit.

    Returns
    -------
    c1 : ndarray, m^3 / (Pa s)
        C1 < 0; ``-h^3 / (12 mu r_i)`` in the thin-film limit.
    c2 : ndarray, m^5 / (Pa s)
        C2 < 0; ``-r_i h^3 / (12 mu)`` in the thin-film limit.
        Both have the broadcast shape of ``r_o``, ``r_i`` and ``viscosity``.

    Raises
    ------
    InvalidParameterError
        If ``model`` is not one of ``FILM_MODELS``.
    """
    _, c1, c2 = reynolds_coefficients(r_o, r_i, viscosity, 0.0, model)
    return c1, c2


def reynolds_coefficients(
    r_o: ArrayLike, r_i: ArrayLike, viscosity: ArrayLike, surface_speed: ArrayLike, model: str = "curved"
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(C0, C1, C2) in one pass (the shared series are evaluated once); see :func:`film_coefficients` and
    :func:`couette_coefficient` for units and signs."""
    return _coefficients(r_o, r_i, viscosity, surface_speed, model, derivative=False)


def reynolds_coefficients_derivative(
    r_o: ArrayLike, r_i: ArrayLike, viscosity: ArrayLike, surface_speed: ArrayLike, model: str = "curved"
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(∂C0/∂r_i, ∂C1/∂r_i, ∂C2/∂r_i) at fixed ``r_o`` (the rotor surface moving, the stator fixed), analytic.

    Arguments as :func:`reynolds_coefficients`; ``surface_speed`` U = ω R_i is a constant of the rotor (it does
    not follow r_i). For the curved model, with u = h / (r_o + r_i), du/dr_i = −2 r_o / (r_o + r_i)² and the
    functions f, g, q of the module docstring (C1 = r_i² f / 4μ, C2 = −r_i⁴ g / 16μ, C0 = −U r_i q):

        D' = −2u A,  E' = 2u A + 2u² / (1 − u²),  A' = 1 / (1 − u²),
        f' / f = [−2 a / d + (2 − 2u² a) / (2 + u² d) − 1] / u + 2 / (1 − u),
        g' / g = [1 + (2 a + 2 / (1 − u²)) / e − 1 / ((1 − u²) a)] / u + 4 / (1 − u),
        q' = 1 / (1 − u) + u a − u e / 2,

    with the scaled d = D / u³, e = E / u³, a = A / u of :func:`_defects`. The bracketed sums are O(1) with terms
    of the same size (3 = 3 + 1 − 1 and 3 = 1 + 3 − 1 at u → 0), so nothing cancels: the derivatives are as
    accurate as the coefficients. Classical model: dh/dr_i = −1 in its closed forms.
    """
    return _coefficients(r_o, r_i, viscosity, surface_speed, model, derivative=True)[3:]


def reynolds_coefficients_and_derivative(
    r_o: ArrayLike, r_i: ArrayLike, viscosity: ArrayLike, surface_speed: ArrayLike, model: str = "curved"
) -> tuple[np.ndarray, ...]:
    """(C0, C1, C2, ∂C0/∂r_i, ∂C1/∂r_i, ∂C2/∂r_i) sharing one evaluation of the series (the operator's assembly,
    whose linearization needs both)."""
    return _coefficients(r_o, r_i, viscosity, surface_speed, model, derivative=True)


def _coefficients(r_o, r_i, viscosity, surface_speed, model, derivative):
    check_choice("model", model, FILM_MODELS)
    r_o, r_i = np.asarray(r_o, dtype=float), np.asarray(r_i, dtype=float)
    mu, speed = np.asarray(viscosity, dtype=float), np.asarray(surface_speed, dtype=float)
    solver_case = r_o.shape == r_i.shape and mu.ndim == 0 and speed.ndim == 0
    if solver_case and model == "curved" and kernels.ENABLED:  # the same arithmetic, compiled (kernels.py)
        terms = kernels.film_terms(
            np.ascontiguousarray(r_o).ravel(),
            np.ascontiguousarray(r_i).ravel(),
            float(mu),
            float(speed),
            *SERIES,
            derivative,
        )
        return tuple(row.reshape(r_o.shape) for row in terms)
    if not solver_case:  # the solver's case needs no copies
        r_o, r_i, mu, speed = np.broadcast_arrays(r_o, r_i, mu, speed)
    if model == "classical":
        h = r_o - r_i
        h2 = h * h
        h3 = h2 * h
        values = (-0.5 * speed * h, -h3 / (12.0 * mu * r_i), -r_i * h3 / (12.0 * mu))
        if not derivative:
            return values
        return (
            *values,
            np.broadcast_to(0.5 * speed, h.shape).copy(),
            (3.0 * h2 * r_i + h3) / (12.0 * mu * r_i * r_i),
            (3.0 * r_i * h2 - h3) / (12.0 * mu),
        )
    u, d_scaled, e_scaled, a_scaled = _defects(r_o, r_i)
    u2 = u * u
    w = 1.0 - u
    # f = 2 D (2u + D) / (u (1-u)^2) and g = 8 u E / ((1-u)^4 A) with D = u^3 d, E = u^3 e, A = u a.
    f_u = 2.0 * u2 * d_scaled * (2.0 + u2 * d_scaled) / (w * w)  # f / u
    w4a = w**4 * a_scaled
    g_u = 8.0 * u2 * e_scaled / w4a  # g / u
    f, g = u * f_u, u * g_u
    ri2 = r_i * r_i
    c1 = ri2 / (4.0 * mu) * f
    c2 = -(ri2 * ri2) / (16.0 * mu) * g
    # q = A + E / (2u) = u (a + u e / 2): both terms positive, no cancellation.
    q = u * (a_scaled + 0.5 * u * e_scaled)
    c0 = -speed * r_i * q
    if not derivative:
        return c0, c1, c2
    v = 1.0 - u2
    du = -2.0 * r_o / (r_o + r_i) ** 2
    fp = f_u * (-2.0 * a_scaled / d_scaled + (2.0 - 2.0 * u2 * a_scaled) / (2.0 + u2 * d_scaled) - 1.0) + 2.0 * f / w
    gp = g_u * (1.0 + (2.0 * a_scaled + 2.0 / v) / e_scaled - 1.0 / (v * a_scaled)) + 4.0 * g / w
    qp = 1.0 / w + u * (a_scaled - 0.5 * e_scaled)
    dc1 = r_i / (2.0 * mu) * f + ri2 / (4.0 * mu) * fp * du
    dc2 = -(ri2 * r_i) / (4.0 * mu) * g - (ri2 * ri2) / (16.0 * mu) * gp * du
    dc0 = -speed * (q + r_i * qp * du)
    return c0, c1, c2, dc0, dc1, dc2


def couette_coefficient(r_o: ArrayLike, r_i: ArrayLike, surface_speed: ArrayLike, model: str = "curved") -> np.ndarray:
    """Shear-flow coefficient C0 of the Reynolds equation, without the squeeze term.

    Parameters
    ----------
    r_o : array_like, m
        Stator radius ``R_o(theta, z)``.
    r_i : array_like, m
        Rotor surface radius ``R_theta(theta, z)``.
    surface_speed : array_like, m/s
        Rotor surface speed ``U = omega R_i`` (> 0 for the counter-clockwise rotor of docs/conventions.md).
    model : {"curved", "classical"}
        As in :func:`film_coefficients`.

    Returns
    -------
    c0 : ndarray, m^2 / s
        ``-U r_i [ln(r_o / r_i) (1 + r_i^2 / (r_o^2 - r_i^2)) - 1/2]`` (``"curved"``) or ``-U h / 2``
        (``"classical"``), broadcast shape of the inputs. Add :func:`squeeze_coefficient` for a moving
        rotor centre.

    Raises
    ------
    InvalidParameterError
        If ``model`` is not one of ``FILM_MODELS``.
    """
    c0, _, _ = reynolds_coefficients(r_o, r_i, 1.0, surface_speed, model)
    return c0


def squeeze_coefficient(theta: ArrayLike, r_i: ArrayLike, velocity: Sequence[float]) -> np.ndarray:
    """Squeeze-film addition to C0 for a rotor centre moving with ``velocity``.

    ``dC0/dtheta`` must gain ``-r_i dh/dt`` with ``dh/dt = -vx cos(theta) - vy sin(theta)``
    (docs/conventions.md; the paper's ``(C0)_y`` has the wrong sign), hence
    ``r_i (vx sin(theta) - vy cos(theta))``. The same term serves both film models.

    Parameters
    ----------
    theta : array_like, rad
        Angle counter-clockwise from +x.
    r_i : array_like, m
        Rotor surface radius ``R_theta(theta, z)``.
    velocity : (vx, vy), m/s
        Velocity of the rotor centre.

    Returns
    -------
    delta_c0 : ndarray, m^2 / s
        Broadcast shape of ``theta`` and ``r_i``.
    """
    vx, vy = (float(v) for v in velocity)
    theta = np.asarray(theta, dtype=float)
    return np.asarray(r_i, dtype=float) * (vx * np.sin(theta) - vy * np.cos(theta))
