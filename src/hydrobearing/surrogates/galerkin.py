"""The general surrogate's base answer: the Galerkin film's equilibrium, which the networks correct.

Why: over the groups alone, or with the short-bearing film as extra features, the networks missed the
solver's K and C by p95 ≈ 2 %, max ≈ 10 % on hidden points, worst where the bore's shape turns them
(docs/surrogates-general.md). The one-term Galerkin film of the actual bore
(:mod:`hydrobearing.dynamics.galerkin_film`, about 3 ms a row) finds its own equilibrium and K, C there,
within about 0.01 of the solver's in every target on the hidden points (ε within 0.005): the networks learn
the solver's answer minus the film's (``target = solver − film``, in :data:`~.groups.TARGETS` form), a small,
smooth correction, with the film's answer as extra features too.
"""

from __future__ import annotations

import math

import numpy as np

from ..dynamics import galerkin_film
from ..names import MATRIX_INDEX
from .groups import size_and_shape
from .short_bearing import bore_deviation

#: The film's answer as features, in :data:`~.groups.TARGETS` order (φ in deg).
FEATURES = (
    "gf_eccentricity_ratio",
    "gf_attitude_angle_deg",
    "gf_log_k_norm",
    *(f"gf_k_shape_{ij}" for ij in MATRIX_INDEX),
    "gf_log_c_norm",
    *(f"gf_c_shape_{ij}" for ij in MATRIX_INDEX),
    "gf_min_film",
)
_CHUNK = 512  # rows per batched film solve (memory: a few MB a row of work arrays)


def answer(X: np.ndarray, cavitation: str = "reynolds") -> tuple[np.ndarray, np.ndarray]:
    """The film's answer in :data:`~.groups.TARGETS` form, shape (n, 13), and whether it converged (n,).

    ``X`` are the groups' features (:data:`~.groups.FEATURES`: ln S, L/D, ln F/R, m, d0/F, γ deg);
    ``cavitation`` the data's model (:data:`~hydrobearing.dynamics.galerkin_film.CAVITATION`). Rows whose film
    did not converge hold NaN.
    """
    X = np.asarray(X, dtype=float)
    out = np.full((len(X), len(FEATURES)), np.nan)
    converged = np.zeros(len(X), dtype=bool)
    angles = galerkin_film.bore_angles()
    for start in range(0, len(X), _CHUNK):
        part = slice(start, start + _CHUNK)
        x = X[part]
        bore = bore_deviation(np.exp(x[:, 2]), x[:, 3], x[:, 4], x[:, 5], angles)
        try:
            eq = galerkin_film.equilibrium(bore, x[:, 1], np.exp(x[:, 0]), cavitation=cavitation)
        except (ArithmeticError, np.linalg.LinAlgError):  # a film that fails fails its whole chunk: row by row
            eq = None
        if eq is None:
            for i in range(part.start, min(part.stop, len(X))):
                single, ok = answer_one(X[i], cavitation)
                out[i], converged[i] = single, ok
            continue
        rows = np.column_stack(
            [
                eq.eccentricity_ratio,
                eq.attitude_angle_deg,
                size_and_shape(eq.stiffness),
                size_and_shape(eq.damping),
                eq.min_film,
            ]
        )
        ok = eq.converged & np.isfinite(rows).all(axis=1)
        out[part] = np.where(ok[:, None], rows, np.nan)
        converged[part] = ok
    return out, converged


def answer_one(x: np.ndarray, cavitation: str = "reynolds") -> tuple[np.ndarray, bool]:
    """:func:`answer` of one row of features; (NaN row, False) where its film fails."""
    bore = bore_deviation(np.exp(x[2:3]), x[3:4], x[4:5], x[5:6], galerkin_film.bore_angles())
    try:
        eq = galerkin_film.equilibrium(bore, x[1:2], np.exp(x[0:1]), cavitation=cavitation)
    except (ArithmeticError, np.linalg.LinAlgError):
        return np.full(len(FEATURES), math.nan), False
    row = np.concatenate(
        [
            eq.eccentricity_ratio,
            eq.attitude_angle_deg,
            size_and_shape(eq.stiffness)[0],
            size_and_shape(eq.damping)[0],
            eq.min_film,
        ]
    )
    ok = bool(eq.converged[0] and np.isfinite(row).all())
    return (row if ok else np.full(len(FEATURES), math.nan)), ok
