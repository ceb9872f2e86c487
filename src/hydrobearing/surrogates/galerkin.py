"""The general surrogate's base answer: the Galerkin film's equilibrium, which the networks correct.

Why: over the groups alone, or with the short-bearing film as extra features, the networks missed the
solver's K and C by p95 ≈ 2 %, max ≈ 10 % on hidden points, worst where the bore's shape turns them
(docs/surrogates-general.md). The one-term Galerkin film of the actual bore
(:mod:`hydrobearing.dynamics.galerkin_film`, about 1.6 ms a row) finds its own equilibrium and K, C there,
within about 0.01 of the solver's in every target on the hidden points (ε within 0.005): the networks learn
the solver's answer minus the film's (``target = solver − film``, in :data:`~.groups.TARGETS` form), a small,
smooth correction, with the film's answer as extra features too.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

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
# Rows per batched film solve: about 0.15 MB of work arrays a row, 150 MB a chunk; 1,024 rows took 15 % less
# CPU a row than 512 (4,096 training rows, 24 December).
_CHUNK = 1024


def answer(X: np.ndarray, cavitation: str = "reynolds") -> tuple[np.ndarray, np.ndarray]:
    """The film's answer in :data:`~.groups.TARGETS` form, shape (n, 13), and whether it converged (n,).

    ``X`` are the groups' features (:data:`~.groups.FEATURES`: ln S, L/D, ln F/R, m, d0/F, γ deg);
    ``cavitation`` the data's model (:data:`~hydrobearing.dynamics.galerkin_film.CAVITATION`). Rows whose film
    did not converge hold NaN.
    """
    X = np.asarray(X, dtype=float)
    out = np.full((len(X), len(FEATURES)), np.nan)
    converged = np.zeros(len(X), dtype=bool)
    for start in range(0, len(X), _CHUNK):
        part = range(start, min(start + _CHUNK, len(X)))
        try:
            out[part], converged[part] = _solve(X[part], cavitation)
        except (ArithmeticError, np.linalg.LinAlgError):  # a film that fails fails its whole chunk: row by row
            for i in part:
                try:
                    out[i : i + 1], converged[i : i + 1] = _solve(X[i : i + 1], cavitation)
                except (ArithmeticError, np.linalg.LinAlgError):
                    pass  # stays NaN, not converged
    return out, converged


def bores(X: np.ndarray) -> np.ndarray:
    """Each row's bore deviation (R_o(θ) − R_o) / F at the films' sample angles, shape (n,
    :data:`~hydrobearing.dynamics.galerkin_film.BORE_SAMPLES`), from the groups' features X
    (:data:`~.groups.FEATURES`)."""
    return bore_deviation(np.exp(X[:, 2]), X[:, 3], X[:, 4], X[:, 5], galerkin_film.bore_angles())


def _solve(x: np.ndarray, cavitation: str) -> tuple[np.ndarray, np.ndarray]:
    """The film's answer of rows of features (NaN where not converged) and the converged flags; raises where
    the film of some row fails outright."""
    eq = galerkin_film.equilibrium(bores(x), x[:, 1], np.exp(x[:, 0]), cavitation=cavitation)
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
    return np.where(ok[:, None], rows, np.nan), ok


def data_cavitation(base: Mapping[str, Any]) -> str:
    """The cavitation model a dataset's rows were solved with: its base case's, else the solver's default."""
    from ..reynolds.cavitation import DEFAULT_CAVITATION

    return str(dict(base.get("model") or {}).get("cavitation", DEFAULT_CAVITATION))
