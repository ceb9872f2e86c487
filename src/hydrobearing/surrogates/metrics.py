"""Accuracy of a surrogate per output on held-out rows.

For an output with true values y (n rows) and predictions ŷ:

- ``r2``: coefficient of determination 1 − Σ(ŷ − y)² / Σ(y − ȳ)²;
- ``nrmse``: RMSE / range, the range being max(y) − min(y) on the rows scored;
- ``max_error``: max |ŷ − y| / range, the worst case relative to the same scale;
- ``rmse``, ``max_abs_error``, ``range``: in the output's unit.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd

from ..errors import InvalidParameterError

COLUMNS = ("r2", "nrmse", "max_error", "rmse", "max_abs_error", "range")


def score_outputs(true: pd.DataFrame, predicted: pd.DataFrame, outputs: Sequence[str]) -> pd.DataFrame:
    """Per-output metrics (rows: outputs; columns: :data:`COLUMNS`) of ``predicted`` against ``true``."""
    if len(true) != len(predicted):
        raise InvalidParameterError(f"true and predicted must have the same rows; got {len(true)}, {len(predicted)}")
    if len(true) < 2:
        raise InvalidParameterError(f"need at least 2 rows to score; got {len(true)}")
    rows = {}
    for name in outputs:
        y = np.asarray(true[name], dtype=float)
        yhat = np.asarray(predicted[name], dtype=float)
        error = yhat - y
        span = float(np.ptp(y))
        span = span if span > 0 else float(np.max(np.abs(y))) or 1.0  # a constant output: relative to |y|
        ss_tot = float(np.sum((y - y.mean()) ** 2))
        ss_res = float(np.sum(error**2))
        rmse = float(np.sqrt(np.mean(error**2)))
        max_abs = float(np.max(np.abs(error)))
        rows[name] = {
            "r2": 1.0 - ss_res / ss_tot if ss_tot > 0 else (1.0 if ss_res == 0 else -np.inf),
            "nrmse": rmse / span,
            "max_error": max_abs / span,
            "rmse": rmse,
            "max_abs_error": max_abs,
            "range": span,
        }
    return pd.DataFrame.from_dict(rows, orient="index", columns=list(COLUMNS))


def summary_score(table: pd.DataFrame) -> float:
    """One number to rank surrogates: the worst R² over the outputs (higher is better)."""
    return float(table["r2"].min())


def format_table(tables: dict[str, pd.DataFrame]) -> str:
    """Side-by-side text table of R², NRMSE and max error per output for each surrogate."""
    names = list(tables)
    outputs = list(next(iter(tables.values())).index)
    width = max(len("output"), *(len(o) for o in outputs))
    header = f"{'output':<{width}}"
    for name in names:
        header += f" | {name + ' R²':>12} {name + ' NRMSE':>11} {name + ' max err':>11}"
    lines = [header, "-" * len(header)]
    for output in outputs:
        line = f"{output:<{width}}"
        for name in names:
            row = tables[name].loc[output]
            line += f" | {row['r2']:>12.6f} {row['nrmse']:>11.2e} {row['max_error']:>11.2e}"
        lines.append(line)
    return "\n".join(lines)


# ---------------------------------------------------------------------------- per-point accuracy goal
#: The accuracy goal of the surrogates, judged per point (docs/surrogates-general.md): each K and C term's
#: error against the largest entry of its matrix, 95th percentile and maximum; ε and φ absolutely.
GOAL = {"coefficient_p95": 0.01, "coefficient_max": 0.03, "eccentricity_max": 0.01, "attitude_deg_max": 1.0}
_K = ("kxx", "kxy", "kyx", "kyy")
_C = ("cxx", "cxy", "cyx", "cyy")


def matrix_scale(terms: np.ndarray) -> np.ndarray:
    """Per row, the largest |entry| of a K or C matrix given as its four terms, shape (n, 4): what each term's
    error is judged against (:data:`GOAL`), in the terms' unit."""
    return np.abs(np.asarray(terms, dtype=float)).max(axis=1)


def point_errors(true: pd.DataFrame, predicted: pd.DataFrame) -> pd.DataFrame:
    """Per row: each K and C term's |error| / max |entry| of the true matrix, |Δε| and |Δφ| (deg).

    Returns
    -------
    DataFrame
        Columns ``kxx`` … ``cyy`` (fractions), ``k_worst``, ``c_worst`` (the row's worst term),
        ``eccentricity_ratio`` (absolute), ``attitude_angle_deg`` (absolute, deg); the true frame's index.
    """
    out = {}
    for names, worst in ((_K, "k_worst"), (_C, "c_worst")):
        t = true[list(names)].to_numpy(dtype=float)
        p = predicted[list(names)].to_numpy(dtype=float)
        err = np.abs(p - t) / matrix_scale(t)[:, None]
        out.update({n: err[:, j] for j, n in enumerate(names)})
        out[worst] = err.max(axis=1)
    for name in ("eccentricity_ratio", "attitude_angle_deg"):
        out[name] = np.abs(predicted[name].to_numpy(dtype=float) - true[name].to_numpy(dtype=float))
    return pd.DataFrame(out, index=true.index)


def goal_summary(errors: pd.DataFrame) -> dict[str, float | bool]:
    """Median, 95th percentile and maximum of the per-point errors, and whether :data:`GOAL` is met."""
    terms = errors[list(_K + _C)].to_numpy()
    summary: dict[str, float | bool] = {
        "points": len(errors),
        "coefficient_median": float(np.median(terms)),
        "coefficient_p95": float(np.quantile(terms, 0.95)),
        "coefficient_max": float(terms.max()),
        "eccentricity_max": float(errors["eccentricity_ratio"].max()),
        "attitude_deg_max": float(errors["attitude_angle_deg"].max()),
    }
    summary["meets_goal"] = bool(all(summary[k] <= v for k, v in GOAL.items()))
    return summary


def format_goal(summary: dict[str, float | bool]) -> str:
    """One-paragraph text of :func:`goal_summary` against :data:`GOAL`."""
    return (
        f"{summary['points']} points: K, C terms / matrix max: median {100 * summary['coefficient_median']:.2f} %, "
        f"p95 {100 * summary['coefficient_p95']:.2f} % (goal ≤ {100 * GOAL['coefficient_p95']:.0f} %), "
        f"max {100 * summary['coefficient_max']:.2f} % (goal ≤ {100 * GOAL['coefficient_max']:.0f} %); "
        f"max |Δε| {summary['eccentricity_max']:.4f} (≤ {GOAL['eccentricity_max']}), "
        f"max |Δφ| {summary['attitude_deg_max']:.2f}° (≤ {GOAL['attitude_deg_max']}°): "
        + ("goal met" if summary["meets_goal"] else "goal NOT met")
    )
