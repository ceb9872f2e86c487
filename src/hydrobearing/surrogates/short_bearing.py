"""Short-bearing film features of the general surrogate: the Ocvirk film of the real bore at a position.

Why: the general surrogate's worst errors sit where the bore's shape turns K and C (a worn pocket's edge
meeting the film's wedge, a lobe's second wedge). A network over the groups alone has to find those turns
between rows 0.1–0.5 of the box apart, and cannot (docs/surrogates-general.md). The short-bearing (Ocvirk)
film of the *actual* bore, evaluated where the journal sits, carries where they are and costs a quadrature
over θ per row: its load-normalized stiffness and damping are extra features for a second set of networks.

With the film scaled by the clearance, H(θ) = 1 + (R_o(θ) − R_o) / F − X cos θ − Y sin θ (thin film; the
bore's deviation from :mod:`hydrobearing.geometry.profiles`, so the bore has one rule), and the short-bearing
axial pressure profile, the axially integrated pressure is P(θ) ∝ s(−(∂H/∂θ + 2 ∂H/∂τ)) / H³, τ = ω t
(docs/conventions.md, "Reynolds equation", in the limit L/D → 0). The half-Sommerfeld switch s(u) = max(0, u)
is smoothed to a softplus of width :data:`SOFTNESS`: with the sharp switch the features jump where a short
film's cavitation boundary crosses a wear edge, and the network extrapolated from those jumps (hidden-point
maximum 17–27 % instead of 5–13 %, docs/surrogates-general.md). Features, all dimensionless and O(1):

- ``sb_log_k_norm``, ``sb_k_shape_ij``: K_sb F / |f_sb| as log Frobenius norm and shape (the targets' form);
- ``sb_log_c_norm``, ``sb_c_shape_ij``: C_sb F ω / |f_sb| likewise;
- ``sb_force_angle``: the direction of the short film's force from the vertical, / 30° (0: it carries the
  downward load alone).

K_sb = −∂f_sb/∂(x, y) and C_sb = −∂f_sb/∂(ẋ, ẏ), differentiated analytically under the quadrature.
"""

from __future__ import annotations

import math

import numpy as np

from ..dynamics import galerkin_film
from ..geometry.profiles import make_profile
from ..names import MATRIX_INDEX
from .groups import size_and_shape

#: Softplus width of the short film's cavitation switch, in units of the film slope ∂H/∂θ.
SOFTNESS = 0.05
#: Quadrature points over θ (0.25° apart).
N_THETA = 1440
_CHUNK = 512
#: Thinnest short film, / F: a position (a first stage's fit) that would thin the film below it is pulled back
#: towards the centre until it does not (the Galerkin film's rule). Every solved row of datasets/general.toml has
#: h_min / F ≥ 0.029.
MIN_FILM = galerkin_film.MIN_FILM

FEATURES = (
    "sb_log_k_norm",
    *(f"sb_k_shape_{ij}" for ij in MATRIX_INDEX),
    "sb_log_c_norm",
    *(f"sb_c_shape_{ij}" for ij in MATRIX_INDEX),
    "sb_force_angle",
)

_THETA = (np.arange(N_THETA) + 0.5) * (2.0 * math.pi / N_THETA)
_COS, _SIN = np.cos(_THETA), np.sin(_THETA)


def bore_deviation(
    clearance_ratio: np.ndarray,
    preload: np.ndarray,
    wear_ratio: np.ndarray,
    wear_angle_deg: np.ndarray,
    angles: np.ndarray | None = None,
) -> np.ndarray:
    """(R_o(θ) − R_o) / F of each row's elliptical, worn bore, shape (n, len(angles)).

    A plain bore is the elliptical one with m = 0; the wear angle in degrees; ``angles`` in rad, by default
    the short film's :data:`N_THETA` quadrature points.
    """
    angles = _THETA if angles is None else np.asarray(angles, dtype=float)
    rows = []
    for ratio, m, wear, angle in zip(clearance_ratio, preload, wear_ratio, wear_angle_deg, strict=True):
        ratio = float(ratio)
        profile = make_profile("elliptical", 1.0, ratio, float(m), float(wear) * ratio, math.radians(angle))
        rows.append(profile.deviation(angles, 0.0) / ratio)
    return np.asarray(rows)


def _slope(values: np.ndarray) -> np.ndarray:
    """∂/∂θ of a periodic sampled function (second-order central differences)."""
    return (np.roll(values, -1, axis=-1) - np.roll(values, 1, axis=-1)) / (2.0 * (2.0 * math.pi / N_THETA))


def _film_loads(bore: np.ndarray, bore_slope: np.ndarray, x: np.ndarray, y: np.ndarray):
    """The short film's force on the rotor (up to a positive factor, shape (n, 2)) and its derivatives with
    respect to q = (X, Y, Ẋ/ω, Ẏ/ω), shape (n, 2, 4), at rest (Ẋ = Ẏ = 0), analytically: P = S(u) / H³ with
    u = ∂H/∂θ + 2 ∂H/∂τ and S(u) = δ softplus(−u / δ), so ∂P/∂q = S'(u) ∂u/∂q / H³ − 3 S(u) ∂H/∂q / H⁴.
    The film must be positive (:func:`features` keeps it at :data:`MIN_FILM` or more)."""
    x, y = x[:, None], y[:, None]
    film = 1.0 + bore - x * _COS - y * _SIN
    u = bore_slope + x * _SIN - y * _COS
    switch = SOFTNESS * np.logaddexp(0.0, -u / SOFTNESS)  # S(u)
    gate = -0.5 * (1.0 + np.tanh(-u / (2.0 * SOFTNESS)))  # S'(u) = −sigmoid(−u / δ)
    h3 = film**3
    pressure = switch / h3
    du = (_SIN, -_COS, -2.0 * _COS, -2.0 * _SIN)
    dh = (-_COS, -_SIN, 0.0, 0.0)
    d_pressure = [gate * du[k] / h3 - 3.0 * pressure * dh[k] / film for k in range(4)]
    force = -np.stack([(pressure * _COS).sum(axis=1), (pressure * _SIN).sum(axis=1)], axis=1)
    d_force = -np.stack(
        [np.stack([(dp * _COS).sum(axis=1), (dp * _SIN).sum(axis=1)], axis=1) for dp in d_pressure], axis=2
    )
    return force, d_force


def features(
    eccentricity_ratio: np.ndarray,
    attitude_angle_deg: np.ndarray,
    clearance_ratio: np.ndarray,
    preload: np.ndarray,
    wear_ratio: np.ndarray,
    wear_angle_deg: np.ndarray,
) -> np.ndarray:
    """The :data:`FEATURES` of rows whose journal sits at (ε, φ) under a downward load, shape (n, 11).

    ε = e / F, φ in degrees from the load line (docs/conventions.md); the bore by its groups F/R_o, m, d0/F,
    γ (deg). ε may exceed 1 where the wear pocket makes room; a position whose film would fall below
    :data:`MIN_FILM` is taken at the point on its line from the centre where it reaches it.
    """
    eps = np.asarray(eccentricity_ratio, dtype=float)
    phi = np.radians(np.asarray(attitude_angle_deg, dtype=float))
    out = np.empty((len(eps), len(FEATURES)))
    for start in range(0, len(eps), _CHUNK):
        part = slice(start, start + _CHUNK)
        bore = bore_deviation(clearance_ratio[part], preload[part], wear_ratio[part], wear_angle_deg[part])
        out[part] = _features_at(bore, eps[part] * np.sin(phi[part]), -eps[part] * np.cos(phi[part]))
    return out


def _features_at(bore: np.ndarray, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    x, y = galerkin_film.pull_back(bore, x, y, _COS, _SIN)
    f0, d_force = _film_loads(bore, _slope(bore), x, y)
    size = np.linalg.norm(f0, axis=1)
    d = -d_force / size[:, None, None]  # −∂f_i/∂q_k / |f|: K from the position, C from the velocity
    k = np.column_stack([d[:, 0, 0], d[:, 0, 1], d[:, 1, 0], d[:, 1, 1]])  # xx, xy, yx, yy
    c = np.column_stack([d[:, 0, 2], d[:, 0, 3], d[:, 1, 2], d[:, 1, 3]])
    angle = np.degrees(np.arctan2(f0[:, 0], f0[:, 1])) / 30.0
    return np.column_stack([size_and_shape(k), size_and_shape(c), angle])
