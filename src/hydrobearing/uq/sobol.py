"""First- and total-order Sobol indices: Saltelli Monte Carlo estimates, and from PCE coefficients.

Monte Carlo (Saltelli et al. 2010 [1]_, table 2): with two independent sample matrices A and B (N × d)
and ``AB_i`` = A with column i taken from B,

- first order  S_i  = mean(f(B) (f(AB_i) − f(A))) / V,
- total order  S_Ti = mean((f(A) − f(AB_i))²) / (2 V)  (Jansen's estimator),

with V the variance of f over A and B together; N (d + 2) evaluations. This is the estimator pair that
``scipy.stats.sobol_indices`` also uses; it is written out here so that it evaluates one stacked batch of
all N (d + 2) points (one surrogate call, or one parallel solver map), works on every output at once, takes
the study's chaospy marginals directly, and gives bootstrap intervals on the same evaluations.

PCE (Sudret 2008 [2]_): for an orthonormal basis, the variance is the sum of the squared coefficients
of the non-constant terms; S_i sums the terms that depend on x_i only, S_Ti every term that depends on
x_i. The indices are with respect to the distribution the basis is orthonormal for.

References
----------
.. [1] A. Saltelli et al., "Variance based sensitivity analysis of model output. Design and estimator
   for the total sensitivity index", Comput. Phys. Commun. 181 (2010) 259–270.
.. [2] B. Sudret, "Global sensitivity analysis using polynomial chaos expansions", Reliab. Eng. Syst.
   Saf. 93 (2008) 964–979.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np
import pandas as pd

from .._checks import check_int
from ..errors import InvalidParameterError
from .sampling import to_marginals, unit_samples
from .spec import UncertainParameter


@dataclass(frozen=True, eq=False)
class SobolIndices:
    """Sobol indices of ``outputs`` with respect to ``inputs``.

    first, total : ndarray, shape (n_inputs, n_outputs)
    first_ci, total_ci : ndarray, shape (2, n_inputs, n_outputs) or None (low, high; bootstrap)
    method : "saltelli" or "pce"; ``evaluations``: model evaluations spent (0 for "pce").
    """

    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    first: np.ndarray
    total: np.ndarray
    method: str
    first_ci: np.ndarray | None = None
    total_ci: np.ndarray | None = None
    evaluations: int = 0
    note: str = ""

    def table(self) -> pd.DataFrame:
        """Long table: one row per (output, input) with first, total and their intervals."""
        rows = []
        for j, out in enumerate(self.outputs):
            for i, inp in enumerate(self.inputs):
                row = {"output": out, "input": inp, "method": self.method}
                row["first"], row["total"] = float(self.first[i, j]), float(self.total[i, j])
                if self.first_ci is not None:
                    row["first_ci_low"], row["first_ci_high"] = self.first_ci[:, i, j]
                    row["total_ci_low"], row["total_ci_high"] = self.total_ci[:, i, j]
                rows.append(row)
        return pd.DataFrame(rows)


def saltelli_estimates(f_a: np.ndarray, f_b: np.ndarray, f_ab: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """First and total indices from evaluations on A, B and the AB_i matrices.

    Parameters
    ----------
    f_a, f_b : ndarray, shape (N, k)
    f_ab : ndarray, shape (d, N, k)

    Returns
    -------
    first, total : ndarray, shape (d, k). NaN for an output with zero variance.
    """
    var = np.var(np.concatenate([f_a, f_b]), axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        first = np.mean(f_b[None] * (f_ab - f_a[None]), axis=1) / var
        total = 0.5 * np.mean((f_a[None] - f_ab) ** 2, axis=1) / var
    return first, total


def saltelli_indices(
    func: Callable[[pd.DataFrame], np.ndarray | pd.DataFrame],
    parameters: Sequence[UncertainParameter],
    n_base: int = 4096,
    *,
    seed: int = 0,
    outputs: Sequence[str] | None = None,
    n_bootstrap: int = 200,
    confidence: float = 0.95,
) -> SobolIndices:
    """Saltelli Monte Carlo first and total Sobol indices of ``func`` over independent ``parameters``.

    Parameters
    ----------
    func : callable
        Takes a DataFrame with one column per parameter (SI) and returns an array (n, k) or a DataFrame.
    parameters : sequence of UncertainParameter
        The independent marginals.
    n_base : int
        N, a power of two (the A and B matrices are the two halves of a 2d-dimensional Sobol' sequence).
    outputs : sequence of str, optional
        Names of the output columns (taken from the DataFrame when ``func`` returns one).
    n_bootstrap : int
        Resamples of the N rows for the percentile intervals (0: none).
    """
    check_int("n_base", n_base, 2)
    if n_base & (n_base - 1):
        raise InvalidParameterError(f"n_base must be a power of two; got {n_base}")
    names = tuple(p.name for p in parameters)
    d = len(names)
    u = unit_samples(n_base, 2 * d, "sobol", seed)
    a = to_marginals(u[:, :d], parameters)
    b = to_marginals(u[:, d:], parameters)
    ab = np.repeat(a[None], d, axis=0)
    for i in range(d):
        ab[i, :, i] = b[:, i]
    stacked = np.concatenate([a, b, ab.reshape(d * n_base, d)])
    result = func(pd.DataFrame(stacked, columns=list(names)))
    if isinstance(result, pd.DataFrame):
        outputs = tuple(result.columns) if outputs is None else tuple(outputs)
        values = result[list(outputs)].to_numpy(dtype=float)
    else:
        values = np.asarray(result, dtype=float)
        values = values.reshape(len(stacked), -1)
        outputs = tuple(outputs) if outputs is not None else tuple(f"y{j}" for j in range(values.shape[1]))
    f_a, f_b = values[:n_base], values[n_base : 2 * n_base]
    f_ab = values[2 * n_base :].reshape(d, n_base, -1)
    first, total = saltelli_estimates(f_a, f_b, f_ab)
    first_ci = total_ci = None
    if n_bootstrap:
        rng = np.random.default_rng(seed + 1)
        boots_first, boots_total = [], []
        for _ in range(n_bootstrap):
            idx = rng.integers(0, n_base, n_base)
            s1, st = saltelli_estimates(f_a[idx], f_b[idx], f_ab[:, idx])
            boots_first.append(s1)
            boots_total.append(st)
        tail = 50.0 * (1.0 - confidence)
        first_ci = np.nanpercentile(np.array(boots_first), [tail, 100 - tail], axis=0)
        total_ci = np.nanpercentile(np.array(boots_total), [tail, 100 - tail], axis=0)
    return SobolIndices(
        inputs=names,
        outputs=outputs,
        first=first,
        total=total,
        method="saltelli",
        first_ci=first_ci,
        total_ci=total_ci,
        evaluations=len(stacked),
    )


def pce_indices(
    active: np.ndarray,
    coefficients: np.ndarray,
    inputs: Sequence[str],
    outputs: Sequence[str] | None = None,
    *,
    note: str = "",
) -> SobolIndices:
    """Sobol indices from the coefficients of an orthonormal polynomial chaos expansion.

    Parameters
    ----------
    active : ndarray of bool or int, shape (n_terms, d)
        Which inputs each basis polynomial depends on (its multi-index; nonzero = depends).
    coefficients : ndarray, shape (n_terms,) or (n_terms, k)
        Coefficients of the orthonormal basis polynomials.
    """
    act = np.asarray(active) != 0
    coef = np.asarray(coefficients, dtype=float)
    if coef.ndim == 1:
        coef = coef[:, None]
    if act.ndim != 2 or act.shape[0] != coef.shape[0] or act.shape[1] != len(inputs):
        raise InvalidParameterError(
            f"active must be (n_terms, {len(inputs)}) matching coefficients (n_terms, k); "
            f"got {act.shape} and {coef.shape}"
        )
    c2 = coef**2
    nonconst = act.any(axis=1)
    var = c2[nonconst].sum(axis=0)
    d = act.shape[1]
    first = np.empty((d, coef.shape[1]))
    total = np.empty((d, coef.shape[1]))
    with np.errstate(invalid="ignore", divide="ignore"):
        for i in range(d):
            only_i = act[:, i] & (act.sum(axis=1) == 1)
            first[i] = c2[only_i].sum(axis=0) / var
            total[i] = c2[act[:, i]].sum(axis=0) / var
    outputs = tuple(outputs) if outputs is not None else tuple(f"y{j}" for j in range(coef.shape[1]))
    return SobolIndices(tuple(inputs), outputs, first, total, method="pce", note=note)


def expansion_active(expansion) -> np.ndarray:
    """Which inputs each polynomial of a chaospy expansion depends on. Returns bool (n_terms, d)."""
    rows = []
    for poly in expansion:
        exps = np.asarray(poly.exponents)
        coefs = np.asarray(poly.coefficients)
        live = exps[np.abs(coefs) > 0] if coefs.size else exps
        rows.append(np.any(live > 0, axis=0) if live.size else np.zeros(exps.shape[1], dtype=bool))
    return np.array(rows, dtype=bool)


def pce_fit_indices(
    inputs: pd.DataFrame,
    values: pd.DataFrame,
    parameters: Sequence[UncertainParameter],
    order: int = 4,
) -> SobolIndices:
    """Sobol indices from a least-squares PCE fitted to given samples of the study's own distribution.

    Used when the surrogate is not a PCE, or when its PCE was built for another distribution (a PCE
    surrogate is orthonormal for its training box, not for the study's marginals), and on solver samples
    at no extra solve: the Monte Carlo samples themselves are the regression points. The order is lowered
    until there are at least twice as many samples as basis terms.

    Parameters
    ----------
    inputs : DataFrame, shape (n, d), one column per parameter, drawn from ``parameters``' joint
    values : DataFrame, shape (n, k), the outputs; rows with a non-finite value are dropped
    """
    import chaospy

    check_int("order", order, 1)
    names = tuple(p.name for p in parameters)
    x = inputs[list(names)].to_numpy(dtype=float)
    y = values.to_numpy(dtype=float)
    keep = np.isfinite(y).all(axis=1) & np.isfinite(x).all(axis=1)
    x, y = x[keep], y[keep]
    joint = chaospy.J(*(p.chaospy() for p in parameters))
    while True:
        expansion = chaospy.generate_expansion(order, joint, normed=True)
        if len(x) >= 2 * len(expansion) or order == 1:
            break
        order -= 1
    if len(x) < 2 * len(expansion):
        raise InvalidParameterError(
            f"a PCE of order 1 in {len(names)} inputs needs at least {2 * len(expansion)} valid samples; got {len(x)}"
        )
    basis = np.asarray(expansion(*x.T), dtype=float).T  # (n, n_terms)
    coef, *_ = np.linalg.lstsq(basis, y, rcond=None)
    result = pce_indices(
        expansion_active(expansion),
        coef,
        names,
        tuple(values.columns),
        note=f"least-squares PCE of order {order} in the study's distribution on {len(x)} samples",
    )
    return replace(result, method="pce-fit", evaluations=0)


def fit_pce_indices(
    func: Callable[[pd.DataFrame], np.ndarray | pd.DataFrame],
    parameters: Sequence[UncertainParameter],
    order: int = 4,
    n_samples: int = 1024,
    *,
    seed: int = 0,
) -> SobolIndices:
    """Evaluate ``func`` on ``n_samples`` Sobol' points of the marginals and apply :func:`pce_fit_indices`."""
    names = tuple(p.name for p in parameters)
    rule = "lhs" if n_samples & (n_samples - 1) else "sobol"
    x = pd.DataFrame(to_marginals(unit_samples(n_samples, len(names), rule, seed), parameters), columns=names)
    result = func(x)
    values = (
        result
        if isinstance(result, pd.DataFrame)
        else pd.DataFrame(np.asarray(result, dtype=float).reshape(n_samples, -1)).rename(columns=lambda j: f"y{j}")
    )
    return replace(pce_fit_indices(x, values, parameters, order), evaluations=n_samples)
