"""Compiled loops for the per-iteration array work of a pressure solve, for batch work when numba is installed.

Why hand-written loops: on the default grids (about 1,000–4,000 nodes) every numpy operation costs a few
microseconds of call overhead and little arithmetic, and a Newton iteration of the equilibrium makes several
hundred of them. Profiled on the paper's elliptical case (Gumbel, 64 × 16, one core, 17 December), LAPACK's
banded factorization and solves were 0.7 ms of a 3.5 ms iteration; the film functions alone (about 60 array
operations over 1,984 faces) were 0.4 ms, the force quadrature 0.5 ms. A loop compiled by numba does the same
arithmetic in one pass. Each kernel here computes exactly what the numpy function it stands in for computes
(tested equal to rounding in ``tests/test_kernels.py``); those functions document the formulas and remain the
path without numba (``pip install hydrobearing[fast]`` adds it).

When they are used: loading numba and the cached kernels costs a process about 1 s (compiling them the first
time after installing, about 8 s; numba caches them on disk), and a sample saves about 6 ms. So batch work turns
them on (:func:`batch`: a dataset's or a solver Monte Carlo's chunks, the benchmarks), and a single
solve from the command line stays on numpy. ``HYDROBEARING_JIT=1`` turns them on everywhere, ``0`` nowhere.
"""

from __future__ import annotations

import contextlib
import functools
import importlib.util
import os
from collections.abc import Iterator

import numpy as np

#: The environment variable: ``1`` uses the compiled kernels everywhere, ``0`` nowhere; unset, batch work only.
JIT_VARIABLE = "HYDROBEARING_JIT"
#: numba's options: cached on disk; a division by zero gives inf / nan as in numpy instead of raising.
JIT_OPTIONS = {"cache": True, "error_model": "numpy", "nogil": True}

_SETTING = os.environ.get(JIT_VARIABLE, "").strip()
#: Whether the kernels can be used here (numba installed, not turned off).
AVAILABLE = _SETTING != "0" and importlib.util.find_spec("numba") is not None
#: Whether this process uses them now: callers take the numpy path otherwise.
ENABLED = AVAILABLE and _SETTING == "1"
_SOURCES: dict = {}


@contextlib.contextmanager
def batch() -> Iterator[bool]:
    """Use the compiled kernels inside this block where they are :data:`AVAILABLE` (work of many samples, which
    repays loading them), as before it afterwards; yields whether they are on."""
    global ENABLED
    before = ENABLED
    ENABLED = AVAILABLE
    try:
        yield ENABLED
    finally:
        ENABLED = before


def _compile_all() -> None:
    """Replace every kernel of this module by its numba dispatcher, all at once (a kernel that calls another
    finds it compiled). Done on the first call of any kernel, so that importing the solver does not import numba.
    Without a working numba the plain functions stay (correct, slow) and the kernels turn off, so the callers
    take the numpy path from then on."""
    global AVAILABLE, ENABLED
    try:
        import numba
    except ImportError:
        AVAILABLE = ENABLED = False
        globals().update(_SOURCES)
        return
    jit = numba.njit(**JIT_OPTIONS)
    globals().update({name: jit(function) for name, function in _SOURCES.items()})


def _compiled(function):
    """Register ``function`` as a kernel: compiled with the others at the first call of any of them."""
    _SOURCES[function.__name__] = function

    @functools.wraps(function)
    def first_call(*args):
        _compile_all()
        return globals()[function.__name__](*args)

    return first_call


@_compiled
def _series_terms(u2_max, max_terms):
    """Terms of the D, E series for ~1e-17 truncation at the largest u²: film._terms_needed."""
    if u2_max <= 0.0:
        return 1
    return int(min(max_terms, max(1.0, np.ceil(np.log(1e-17) / np.log(u2_max)))))


@_compiled
def _film_point(ro, ri, mu, speed, d_series, e_series, a_series, series_u_max, terms):
    """(C0, C1, C2, ∂C0/∂r_i, ∂C1/∂r_i, ∂C2/∂r_i) at one point (film.reynolds_coefficients_and_derivative)."""
    h = ro - ri
    u = h / (ro + ri)
    u2 = u * u
    if abs(u) < series_u_max:
        d = d_series[terms - 1]
        e = e_series[terms - 1]
        for m in range(terms - 2, -1, -1):
            d = d * u2 + d_series[m]
            e = e * u2 + e_series[m]
        a = a_series[terms]
        for m in range(terms - 1, -1, -1):
            a = a * u2 + a_series[m]
    else:
        artanh = 0.5 * np.log1p(h / ri)
        u3 = u2 * u
        d = ((1.0 - u2) * artanh - u) / u3
        e = ((1.0 + u2) * artanh - u) / u3
        a = artanh / u
    w = 1.0 - u
    f_u = 2.0 * u2 * d * (2.0 + u2 * d) / (w * w)
    g_u = 8.0 * u2 * e / (w**4 * a)
    f, g = u * f_u, u * g_u
    ri2 = ri * ri
    q = u * (a + 0.5 * u * e)
    v = 1.0 - u2
    du = -2.0 * ro / (ro + ri) ** 2
    fp = f_u * (-2.0 * a / d + (2.0 - 2.0 * u2 * a) / (2.0 + u2 * d) - 1.0) + 2.0 * f / w
    gp = g_u * (1.0 + (2.0 * a + 2.0 / v) / e - 1.0 / (v * a)) + 4.0 * g / w
    qp = 1.0 / w + u * (a - 0.5 * e)
    return (
        -speed * ri * q,
        ri2 / (4.0 * mu) * f,
        -(ri2 * ri2) / (16.0 * mu) * g,
        -speed * (q + ri * qp * du),
        ri / (2.0 * mu) * f + ri2 / (4.0 * mu) * fp * du,
        -(ri2 * ri) / (4.0 * mu) * g - (ri2 * ri2) / (16.0 * mu) * gp * du,
    )


@_compiled
def _u2_max(u2_max, ro, ri, series_u_max):
    """The running largest u² = (h / (r_o + r_i))² among the points on the series branch."""
    u = (ro - ri) / (ro + ri)
    return u * u if abs(u) < series_u_max and u * u > u2_max else u2_max


@_compiled
def film_terms(r_o, r_i, mu, speed, d_series, e_series, a_series, series_u_max, max_terms, derivative):
    """The curved-film (C0, C1, C2[, ∂C0/∂r_i, ∂C1/∂r_i, ∂C2/∂r_i]) of 1-D float arrays ``r_o``, ``r_i`` (m) for a
    scalar viscosity ``mu`` (Pa·s) and surface speed ``speed`` (m/s): rows of a (3 or 6, n) array.

    :func:`hydrobearing.reynolds.film.reynolds_coefficients_and_derivative` in one pass: the same series of D/u³,
    E/u³ and artanh(u)/u (coefficients ``d_series``, ``e_series``, ``a_series``) below ``series_u_max`` with the
    same number of terms (chosen from the largest u² among those points), the closed forms above it.
    """
    n = r_o.size
    u2_max = 0.0
    for k in range(n):
        u2_max = _u2_max(u2_max, r_o[k], r_i[k], series_u_max)
    terms = _series_terms(u2_max, max_terms)
    rows = 6 if derivative else 3
    out = np.empty((rows, n))
    for k in range(n):
        values = _film_point(r_o[k], r_i[k], mu, speed, d_series, e_series, a_series, series_u_max, terms)
        for row in range(rows):
            out[row, k] = values[row]
    return out


@_compiled
def _rotor_surface(cos_t, sin_t, dz, x, y, tilt_x, tilt_y, radius):
    """R_θ at one point: :func:`hydrobearing.geometry.rotor.rotor_surface_from_trig`."""
    xc = x + tilt_x * dz
    yc = y + tilt_y * dz
    along = xc * cos_t + yc * sin_t
    across = yc * cos_t - xc * sin_t
    return along + np.sqrt(radius**2 - across**2)


@_compiled
def _surfaces(stator, position, radius):
    """The rotor surface R_θ on one face set (stator: (R_o, cos θ (n, 1), sin θ, z − L/2 (1, m))), whether every
    film thickness there is positive and finite, and the largest u² on the series branch."""
    r_o, cos_t, sin_t, dz = stator
    x, y, tilt_x, tilt_y = position
    n, m = r_o.shape
    r_i = np.empty((n, m))
    ok = True
    for j in range(n):
        for i in range(m):
            r_i[j, i] = _rotor_surface(cos_t[j, 0], sin_t[j, 0], dz[0, i], x, y, tilt_x, tilt_y, radius)
            h = r_o[j, i] - r_i[j, i]
            ok = ok and h > 0.0 and h < np.inf
    return r_i, ok


@_compiled
def face_terms(theta_face, z_face, position, radius, mu, speed, theta_factor, z_factor, series):
    """The face coefficients and their derivatives per unit R_θ
    (:func:`hydrobearing.reynolds.assembly._face_terms` with ``derivative``) in one pass, or ok = False where a
    film thickness is not positive and finite (the caller's numpy path then says where).

    ``theta_face``, ``z_face``: (R_o, cos θ (n_theta, 1), sin θ, z − L/2 (1, m)) of the two face sets;
    ``position``: (x, y, tilt_x, tilt_y), m; ``theta_factor``, ``z_factor``: the conductance scales; ``series``:
    (d_series, e_series, a_series, series_u_max, max_terms) of :func:`film_terms`. Returns (ok, g_theta, g_z, c0,
    R_θ at the θ-faces, and the same three per unit R_θ).
    """
    d_series, e_series, a_series, series_u_max, max_terms = series
    t_ro, z_ro = theta_face[0], z_face[0]
    t_ri, t_ok = _surfaces(theta_face, position, radius)
    z_ri, z_ok = _surfaces(z_face, position, radius)
    n_t, n_z = t_ro.shape
    m_z = z_ro.shape[1]
    g_theta = np.empty((n_t, n_z))
    c0 = np.empty((n_t, n_z))
    slope_theta = np.empty((n_t, n_z))
    slope_c0 = np.empty((n_t, n_z))
    g_z = np.empty((n_t, m_z))
    slope_z = np.empty((n_t, m_z))
    if not (t_ok and z_ok):
        return False, g_theta, g_z, c0, t_ri, slope_theta, slope_z, slope_c0
    # One term count for both sets, as the numpy path's single call over both.
    u2_max = 0.0
    for j in range(n_t):
        for i in range(n_z):
            u2_max = _u2_max(u2_max, t_ro[j, i], t_ri[j, i], series_u_max)
        for i in range(m_z):
            u2_max = _u2_max(u2_max, z_ro[j, i], z_ri[j, i], series_u_max)
    terms = _series_terms(u2_max, max_terms)
    for j in range(n_t):
        for i in range(n_z):
            v = _film_point(t_ro[j, i], t_ri[j, i], mu, speed, d_series, e_series, a_series, series_u_max, terms)
            c0[j, i], g_theta[j, i] = v[0], v[1] * theta_factor[j, i]
            slope_c0[j, i], slope_theta[j, i] = v[3], v[4] * theta_factor[j, i]
        for i in range(m_z):
            v = _film_point(z_ro[j, i], z_ri[j, i], mu, speed, d_series, e_series, a_series, series_u_max, terms)
            g_z[j, i], slope_z[j, i] = v[2] * z_factor[j, i], v[5] * z_factor[j, i]
    return True, g_theta, g_z, c0, t_ri, slope_theta, slope_z, slope_c0


@_compiled
def segment_integrals(q, c):
    """:func:`hydrobearing.reynolds.quadrature._segments` in one pass: for each θ-segment (j, j+1) of ``q``
    (n_theta, n_z) and each weight of ``c`` (k, n_theta, n_z or 1), ∫₀¹ max(ℓ_q, 0) ℓ_c ds and its partials in
    q_j and q_{j+1}; three (k, n_theta, n_z) arrays."""
    n_t, n_z = q.shape
    n_k = c.shape[0]
    per_plane = c.shape[2] > 1
    val = np.empty((n_k, n_t, n_z))
    d0 = np.empty((n_k, n_t, n_z))
    d1 = np.empty((n_k, n_t, n_z))
    for j in range(n_t):
        j1 = j + 1 if j + 1 < n_t else 0
        for i in range(n_z):
            q0, q1 = q[j, i], q[j1, i]
            dq = q1 - q0
            u = q0 / -dq if dq != 0.0 else 0.0
            lo = 0.0 if q0 >= 0.0 else u
            hi = 1.0 if q1 >= 0.0 else u
            s1 = hi - lo
            s2 = (hi * hi - lo * lo) / 2.0
            s3 = (hi * hi * hi - lo * lo * lo) / 3.0
            ic = i if per_plane else 0
            for k in range(n_k):
                c0 = c[k, j, ic]
                dc = c[k, j1, ic] - c0
                m0 = c0 * s1 + dc * s2
                m1 = c0 * s2 + dc * s3
                val[k, j, i] = q0 * m0 + dq * m1
                d0[k, j, i] = m0 - m1
                d1[k, j, i] = m1
    return val, d0, d1


@_compiled
def stencil_terms(g_theta, g_z, c0, rotor, sin_half, cos_half, j, i, west, dtheta):
    """The operator's values and right-hand-side parts on the unknown rows (rows at nodes (j, i), west = j − 1),
    :func:`hydrobearing.reynolds.assembly._stencil_terms` in one pass: (values (5 n,): the diagonal, then the E,
    W, N, S couplings; C0's difference; the squeeze parts per unit ẋ and ẏ)."""
    n = j.size
    values = np.empty(5 * n)
    couette = np.empty(n)
    squeeze_x = np.empty(n)
    squeeze_y = np.empty(n)
    for r in range(n):
        jj, ii, ww = j[r], i[r], west[r]
        g_e, g_w = g_theta[jj, ii], g_theta[ww, ii]
        g_n, g_s = g_z[jj, ii], g_z[jj, ii - 1]
        values[r] = g_e + g_w + g_n + g_s
        values[n + r] = -g_e
        values[2 * n + r] = -g_w
        values[3 * n + r] = -g_n
        values[4 * n + r] = -g_s
        couette[r] = (c0[jj, ii] - c0[ww, ii]) / dtheta
        squeeze_x[r] = (rotor[jj, ii] * sin_half[jj, 0] - rotor[ww, ii] * sin_half[ww, 0]) / dtheta
        squeeze_y[r] = (-rotor[jj, ii] * cos_half[jj, 0] - -rotor[ww, ii] * cos_half[ww, 0]) / dtheta
    return values, couette, squeeze_x, squeeze_y


@_compiled
def _surface_slopes(cos_t, sin_t, dz, x, y, tilt_x, tilt_y, radius):
    """(∂R_θ/∂x, ∂R_θ/∂y) at one point: :func:`hydrobearing.geometry.rotor.rotor_surface_gradient`."""
    across = (y + tilt_y * dz) * cos_t - (x + tilt_x * dz) * sin_t
    ratio = across / np.sqrt(radius**2 - across**2)
    return cos_t + ratio * sin_t, sin_t - ratio * cos_t


@_compiled
def position_residuals(p, g_theta, g_z, c0, theta_face, z_face, state, radius, j, i, west, dtheta):
    """−∂r/∂x and −∂r/∂y of the discrete equation on the unknown rows, (n_rows, 2), for the pressure field ``p``
    (n_theta, n_z) held fixed: :func:`hydrobearing.reynolds.assembly.stencil_residual` of the coefficient
    derivatives per unit R_θ (``g_theta``, ``g_z``, ``c0``) times ∂R_θ/∂x, ∂R_θ/∂y, as
    :func:`hydrobearing.reynolds.linearization.force_sensitivity` forms it. ``theta_face``, ``z_face``: (cos θ
    (n_theta, 1), sin θ, z − L/2 (1, m)) of the two face sets; ``state``: (x, y, tilt_x, tilt_y, ẋ, ẏ)."""
    x, y, tilt_x, tilt_y, vx, vy = state
    t_cos, t_sin, t_dz = theta_face
    z_cos, z_sin, z_dz = z_face
    n_t = p.shape[0]
    n = j.size
    out = np.empty((n, 2))
    for r in range(n):
        jj, ii, ww = j[r], i[r], west[r]
        je = jj + 1 if jj + 1 < n_t else 0
        ex, ey = _surface_slopes(t_cos[jj, 0], t_sin[jj, 0], t_dz[0, ii], x, y, tilt_x, tilt_y, radius)
        wx, wy = _surface_slopes(t_cos[ww, 0], t_sin[ww, 0], t_dz[0, ii], x, y, tilt_x, tilt_y, radius)
        nx, ny = _surface_slopes(z_cos[jj, 0], z_sin[jj, 0], z_dz[0, ii], x, y, tilt_x, tilt_y, radius)
        sx, sy = _surface_slopes(z_cos[jj, 0], z_sin[jj, 0], z_dz[0, ii - 1], x, y, tilt_x, tilt_y, radius)
        dp_e, dp_w = p[je, ii] - p[jj, ii], p[jj, ii] - p[ww, ii]
        dp_n, dp_s = p[jj, ii + 1] - p[jj, ii], p[jj, ii] - p[jj, ii - 1]
        squeeze_e = vx * t_sin[jj, 0] - vy * t_cos[jj, 0]
        squeeze_w = vx * t_sin[ww, 0] - vy * t_cos[ww, 0]
        for k in range(2):
            de, dw = (ex, wx) if k == 0 else (ey, wy)
            dn, ds = (nx, sx) if k == 0 else (ny, sy)
            residual = g_theta[ww, ii] * dw * dp_w - g_theta[jj, ii] * de * dp_e
            residual -= g_z[jj, ii] * dn * dp_n - g_z[jj, ii - 1] * ds * dp_s
            c_e = c0[jj, ii] * de + de * squeeze_e
            c_w = c0[ww, ii] * dw + dw * squeeze_w
            residual -= (c_e - c_w) / dtheta
            out[r, k] = -residual
    return out
