"""The general surrogate's base answer: the Galerkin film's equilibrium, which the networks correct.

Why: over the groups alone, or with the short-bearing film as extra features, the networks missed the
solver's K and C by p95 ≈ 2 %, max ≈ 10 % on hidden points, worst where the bore's shape turns them
(docs/surrogates-general.md). The one-term Galerkin film of the actual bore
(:mod:`hydrobearing.dynamics.galerkin_film`, about 1.6 ms a row) finds its own equilibrium and K, C there,
within about 0.01 of the solver's in every target on the hidden points (ε within 0.005): the networks learn
the solver's answer minus the film's (``target = solver − film``, in :data:`~.groups.TARGETS` form), a small,
smooth correction, with the film's answer as extra features too.

With ``terms`` > 1 the base is the smoothed n-term film on 180 nodes
(:mod:`hydrobearing.dynamics.galerkin_terms_batched`, Reynolds cavitation only, about 7 ms a row): its axial
shapes lift a cavitated dip off the mid-plane first, as the solver's film does, where the one term lifts it
all at once — the one-term base's worst hidden point (docs/surrogates-general.md, "A better film as the base?").
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from ..dynamics import galerkin_film, galerkin_terms_batched
from ..errors import InvalidParameterError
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
# Rows per batched film solve: about 0.15 MB of work arrays a row with one term, 0.42 MB with four (peak RSS of
# a 1,024-row chunk 170 and 430 MB above the start, 25 December); 1,024 rows took 15 % less CPU a row than 512
# (4,096 training rows, 24 December).
_CHUNK = 1024
# The n-term base film's grid: every second node of 360 (on all 360 its networks were no better, hidden max 2.19
# against 1.91 %, and each banded solve costs twice as much: docs/surrogates-general.md).
_STRIDE = 2


def answer(X: np.ndarray, cavitation: str = "reynolds", terms: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """The film's answer in :data:`~.groups.TARGETS` form, shape (n, 13), and whether it converged (n,).

    ``X`` are the groups' features (:data:`~.groups.FEATURES`: ln S, L/D, ln F/R, m, d0/F, γ deg);
    ``cavitation`` the data's model (:data:`~hydrobearing.dynamics.galerkin_film.CAVITATION`); ``terms`` the
    film's axial terms (1, or 2..8 with Reynolds cavitation: :func:`settings`). Rows whose film did not
    converge hold NaN.
    """
    settings(cavitation, terms)
    X = np.asarray(X, dtype=float)
    out = np.full((len(X), len(FEATURES)), np.nan)
    converged = np.zeros(len(X), dtype=bool)
    for start in range(0, len(X), _CHUNK):
        part = range(start, min(start + _CHUNK, len(X)))
        try:
            out[part], converged[part] = _solve(X[part], cavitation, terms)
        except (ArithmeticError, np.linalg.LinAlgError):  # a film that fails fails its whole chunk: row by row
            for i in part:
                try:
                    out[i : i + 1], converged[i : i + 1] = _solve(X[i : i + 1], cavitation, terms)
                except (ArithmeticError, np.linalg.LinAlgError):
                    pass  # stays NaN, not converged
    return out, converged


def bores(X: np.ndarray) -> np.ndarray:
    """Each row's bore deviation (R_o(θ) − R_o) / F at the films' sample angles, shape (n,
    :data:`~hydrobearing.dynamics.galerkin_film.BORE_SAMPLES`), from the groups' features X
    (:data:`~.groups.FEATURES`)."""
    return bore_deviation(np.exp(X[:, 2]), X[:, 3], X[:, 4], X[:, 5], galerkin_film.bore_angles())


def settings(cavitation: str | None, terms: int = 1) -> dict[str, Any]:
    """The base film's settings, as an artifact records them and is read back with only if they are the same:
    the one-term film's grid and smoothing (Reynolds cavitation's only), and for more terms their number,
    grid and smoothing. Raises InvalidParameterError for terms the films cannot take."""
    if not (isinstance(terms, int) and not isinstance(terms, bool) and 1 <= terms <= 8):
        raise InvalidParameterError(f"galerkin_terms must be an integer in 1..8; got {terms!r}")
    if terms == 1:
        smoothing = galerkin_film.SMOOTHING if cavitation == "reynolds" else None
        return {"n_theta": galerkin_film.N_THETA, "smoothing": smoothing, "cavitation": cavitation}
    if cavitation != "reynolds":
        raise InvalidParameterError(
            f"galerkin_terms > 1 needs Reynolds cavitation (the smoothed n-term film); the rows were solved with "
            f"{cavitation!r}"
        )
    return {
        "n_theta": galerkin_film.N_THETA // _STRIDE,
        "smoothing": galerkin_terms_batched.SMOOTHING,
        "cavitation": cavitation,
        "terms": terms,
    }


def _solve(x: np.ndarray, cavitation: str, terms: int) -> tuple[np.ndarray, np.ndarray]:
    """The film's answer of rows of features (NaN where not converged) and the converged flags; raises where
    the film of some row fails outright."""
    if terms == 1:
        eq = galerkin_film.equilibrium(bores(x), x[:, 1], np.exp(x[:, 0]), cavitation=cavitation)
    else:
        eq = galerkin_terms_batched.equilibrium(bores(x), x[:, 1], np.exp(x[:, 0]), terms=terms, stride=_STRIDE)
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
