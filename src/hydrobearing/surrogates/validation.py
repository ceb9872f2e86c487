"""Checks shared by the regressors and surrogates: fitted state, training arrays (the estimator contract of
STYLE) and query rows whose bore cannot be built.

Kept below :mod:`.base`, :mod:`.nn` and :mod:`.pce` so the regressors need not import the surrogate that
loads them.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import InvalidParameterError, NotFittedError
from ..geometry.profiles import unbuildable


def check_fitted(estimator: Any, attribute: str) -> None:
    """Raise NotFittedError unless ``estimator`` has the learned ``attribute`` (set by fit or load)."""
    if not hasattr(estimator, attribute):
        raise NotFittedError(
            f"this {type(estimator).__name__} is not fitted yet: call fit(...) or load a saved model first"
        )


def check_xy(X: Any, y: Any) -> tuple[np.ndarray, np.ndarray]:
    """Validate training arrays: X (n, d) and y (n, m) (or (n,)), finite, same number of rows."""
    X = np.asarray(X, dtype=float)
    y = np.asarray(y, dtype=float)
    if y.ndim == 1:
        y = y[:, None]
    if X.ndim != 2 or y.ndim != 2:
        raise InvalidParameterError(f"X must be 2-D and y 1-D or 2-D; got shapes {X.shape} and {y.shape}")
    if len(X) != len(y):
        raise InvalidParameterError(f"X and y must have the same number of rows; got {len(X)} and {len(y)}")
    if len(X) < 2:
        raise InvalidParameterError(f"need at least 2 rows to fit; got {len(X)}")
    for name, a in (("X", X), ("y", y)):
        if not np.all(np.isfinite(a)):
            raise InvalidParameterError(f"{name} must be finite; got {int(np.sum(~np.isfinite(a)))} NaN/inf")
    return X, y


def check_bores(radius: Any, clearance: Any, wear_depth: Any) -> None:
    """Refuse query rows whose bore cannot be built (:func:`~hydrobearing.geometry.profiles.unbuildable`), in
    the query's own units (m), naming the row: a film built in scaled units would report those instead, and a
    network would extrapolate."""
    found = unbuildable(radius, clearance, wear_depth)
    if found is not None:
        raise InvalidParameterError(f"query row {found[0]}: {found[1]}")
