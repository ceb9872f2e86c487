"""Answers within a stated accuracy: the surrogate where its error bar is narrow, the solver where it is wide.

A general surrogate's calibrated band (``<output>_std``, :mod:`.general`) says, per answer, how far off it may
be. :func:`predict_or_solve` keeps the surrogate's answer where every band is inside a :class:`Tolerance`
and re-solves the other rows with the solver, in the base case the surrogate was trained in (its grid, film
and cavitation model), so that the answers a user gets are either within the tolerance by the surrogate's own
error bar or the solver's. The bands are judged the way the accuracy goal is (docs/surrogates-general.md): a
K or C term's 95 % half-band against the largest entry of its predicted matrix, ε and φ absolutely.

Measured on the main job's hidden points (docs/surrogates.md): with the default tolerance (the goal's
maximum, 3 %) one row in ten goes to the solver and the worst error falls from 8–10 % to the level of the
few rows whose band understated their error.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from .._checks import check_int, check_positive
from ..errors import ArtifactError
from ..names import DAMPING, STIFFNESS
from . import groups, metrics
from .ensemble import Z95

#: ``source`` of a row: the surrogate's answer, the solver's, or a solve that failed (outputs NaN).
SOURCES = ("surrogate", "solver", "failed")
SOURCE = "source"


@dataclass(frozen=True)
class Tolerance:
    """The widest 95 % band a surrogate answer may have before the row is re-solved.

    coefficient : a K or C term's half-band / the largest |entry| of its predicted matrix (fraction)
    eccentricity : ε's half-band (absolute)
    attitude_deg : φ's half-band, deg
    """

    coefficient: float = metrics.GOAL["coefficient_max"]
    eccentricity: float = metrics.GOAL["eccentricity_max"]
    attitude_deg: float = metrics.GOAL["attitude_deg_max"]

    def __post_init__(self) -> None:
        check_positive("tolerance.coefficient", self.coefficient)
        check_positive("tolerance.eccentricity", self.eccentricity)
        check_positive("tolerance.attitude_deg", self.attitude_deg, unit="deg")


def as_tolerance(value: Tolerance | float | None) -> Tolerance:
    """A :class:`Tolerance` from what a caller gives: one (as is), a K/C band fraction (ε and φ at the goal),
    or None (the goal's maximum)."""
    if isinstance(value, Tolerance):
        return value
    return Tolerance() if value is None else Tolerance(coefficient=float(value))


def can_resolve(model: Any) -> bool:
    """Whether ``model`` can have its answers re-solved: it states error bars and keeps its training case."""
    return isinstance(getattr(model, "base_case_", None), dict)


def coefficient_band(predicted: pd.DataFrame) -> np.ndarray:
    """Per row, the widest 95 % half-band of a K or C term over the largest |entry| of its predicted matrix
    (fraction; NaN where a band is unknown, inf for a band around an all-zero matrix)."""
    widest = np.zeros(len(predicted))
    for names in (STIFFNESS, DAMPING):
        scale = metrics.matrix_scale(predicted[list(names)].to_numpy(dtype=float))
        half = (Z95 * predicted[[f"{n}_std" for n in names]].to_numpy(dtype=float)).max(axis=1)
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.where(scale > 0, half / scale, np.where(half == 0, 0.0, np.inf))
        ratio = np.where(np.isnan(half) | np.isnan(scale), np.nan, ratio)
        widest = np.maximum(widest, ratio)  # NaN propagates
    return widest


def band_exceeds(predicted: pd.DataFrame, tolerance: Tolerance | None = None) -> np.ndarray:
    """Bool per row of a general surrogate's prediction: some 95 % band is wider than ``tolerance`` (default
    :class:`Tolerance`, the accuracy goal's maximum)."""
    tolerance = Tolerance() if tolerance is None else tolerance
    wide = ~(coefficient_band(predicted) <= tolerance.coefficient)  # NaN counts as wide
    wide |= ~(Z95 * predicted["eccentricity_ratio_std"].to_numpy(dtype=float) <= tolerance.eccentricity)
    wide |= ~(Z95 * predicted["attitude_angle_deg_std"].to_numpy(dtype=float) <= tolerance.attitude_deg)
    return wide


def predict_or_solve(
    model: Any,
    query: Any,
    tolerance: Tolerance | float | None = None,
    workers: int = 1,
    outside: str = "flag",
) -> pd.DataFrame:
    """The surrogate's answers where their bands are within ``tolerance``, the solver's elsewhere.

    Parameters
    ----------
    model : GeneralSurrogate
        A general surrogate saved with its base case (``base_case`` in ``surrogate.json``).
    query : DataFrame or mapping
        As for :meth:`GeneralSurrogate.predict` (stator_radius m, clearance m, length m, viscosity Pa·s,
        speed rad/s, load N, preload -, wear_depth m, wear_angle_deg deg; missing ones: the base case).
    tolerance : Tolerance or float, optional
        The widest band kept (:func:`as_tolerance`; default: the accuracy goal's maximum).
    workers : int
        Processes for the re-solves.
    outside : {"flag", "refuse"}
        As for :meth:`GeneralSurrogate.predict`.

    Returns
    -------
    DataFrame
        The prediction's columns; re-solved rows hold the solver's outputs with ``<output>_std`` = 0 (the
        solver's discretization error on the training grid remains, docs/surrogates.md) and ``source`` tells
        which (:data:`SOURCES`). A failed re-solve leaves NaN outputs, ``source`` = ``"failed"`` and the
        solver's message in ``reason`` (None on the other rows).
    """
    from .solving import solve_rows

    if not can_resolve(model):
        raise ArtifactError(
            "this surrogate was saved without its base case (base_case in surrogate.json), so it cannot re-solve "
            "a query; retrain it with this version of hydrobearing"
        )
    workers = check_int("workers", workers, 1)
    tolerance = as_tolerance(tolerance)
    full = model.complete_query(query)
    predicted = model.predict(full, outside=outside).copy()
    predicted[SOURCE] = "surrogate"
    predicted["reason"] = None
    wide = band_exceeds(predicted, tolerance)
    if wide.any():
        solved = solve_rows(full.loc[wide].reset_index(drop=True), model.base_case_, workers)
        ok = (solved["status"] == "ok").to_numpy()
        rows = predicted.index[wide]
        for name in groups.OUTPUTS:
            values = solved[name].to_numpy(dtype=float) if name in solved else np.full(len(solved), np.nan)
            predicted.loc[rows, name] = np.where(ok, values, np.nan)
            predicted.loc[rows, f"{name}_std"] = np.where(ok, 0.0, np.nan)
        predicted.loc[rows, SOURCE] = np.where(ok, "solver", "failed")
        predicted.loc[rows, "reason"] = solved["reason"].to_numpy()
    return predicted
