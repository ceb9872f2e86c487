"""Input samples for a UQ study: unit-cube points (random, LHS, Sobol') mapped through the marginals.

Every rule first draws points ``u`` in the unit cube ``[0, 1)^d``; a correlation, when given, is imposed
on their normal scores ``z = Φ⁻¹(u)`` by a Cholesky factor (Gaussian copula, i.e. the Nataf model with
the correlation stated between normal scores), and each column is then mapped through its marginal's
inverse CDF. Doing the copula by hand rather than with ``chaospy.Nataf`` keeps the same code path for
the three rules, so LHS and Sobol' points keep their stratification in the uncorrelated case.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd
from scipy import special, stats

from .._checks import check_choice, check_int
from ..errors import InvalidParameterError
from .spec import PARAMETERS, SAMPLINGS, Correlation, UncertainParameter, UQSpec

# Keep u strictly inside (0, 1): Φ⁻¹ and unbounded inverse CDFs are infinite at the ends.
_U_EPS = 1e-15


def unit_samples(n: int, d: int, rule: str, seed: int) -> np.ndarray:
    """``n`` points in ``(0, 1)^d`` by ``rule`` (``random`` | ``lhs`` | ``sobol``, scrambled, seeded).

    Returns
    -------
    ndarray, shape (n, d)
    """
    check_int("n", n, 1)
    check_int("d", d, 1)
    check_choice("sampling", rule, SAMPLINGS)
    if rule == "random":
        u = np.random.default_rng(seed).random((n, d))
    elif rule == "lhs":
        u = stats.qmc.LatinHypercube(d=d, seed=np.random.default_rng(seed)).random(n)
    else:
        if n & (n - 1):
            raise InvalidParameterError(f"n must be a power of two for Sobol' sampling; got {n}")
        u = stats.qmc.Sobol(d=d, scramble=True, seed=np.random.default_rng(seed)).random(n)
    return np.clip(u, _U_EPS, 1.0 - _U_EPS)


def apply_correlation(u: np.ndarray, names: Sequence[str], correlation: Correlation | None) -> np.ndarray:
    """Impose ``correlation`` on the normal scores of the columns of ``u`` it names (Gaussian copula)."""
    if correlation is None:
        return u
    idx = [list(names).index(p) for p in correlation.parameters]
    z = special.ndtri(u[:, idx])
    chol = np.linalg.cholesky(correlation.matrix)
    out = u.copy()
    out[:, idx] = np.clip(special.ndtr(z @ chol.T), _U_EPS, 1.0 - _U_EPS)
    return out


def to_marginals(u: np.ndarray, parameters: Sequence[UncertainParameter]) -> np.ndarray:
    """Map unit-cube columns through each parameter's inverse CDF. Returns shape (n, d), SI units."""
    x = np.empty_like(u, dtype=float)
    for j, p in enumerate(parameters):
        x[:, j] = np.asarray(p.chaospy().inv(u[:, j]), dtype=float)
    return x


def check_physical(samples: pd.DataFrame) -> None:
    """Refuse samples outside the physical range of their parameter (e.g. a normal preload below 0)."""
    for name in samples.columns:
        low, high, closed = PARAMETERS[name]["range"]
        v = samples[name].to_numpy()
        lo_bad = v < low if closed in ("both", "left") else v <= low
        hi_bad = v > high if closed in ("both", "right") else v >= high
        bad = int(np.count_nonzero(lo_bad | hi_bad))
        if bad:
            unit = PARAMETERS[name]["unit"]
            left = "[" if closed in ("both", "left") else "("
            right = "]" if closed in ("both", "right") else ")"
            raise InvalidParameterError(
                f"{bad} of {len(v)} samples of {name} fall outside its valid range "
                f"{left}{low:g}, {high:g}{right} {unit}; use a truncnormal or uniform distribution inside it"
            )


def sample_inputs(spec: UQSpec, n: int | None = None, seed: int | None = None) -> pd.DataFrame:
    """Draw the study's input samples.

    Parameters
    ----------
    spec : UQSpec
    n, seed : int, optional
        Override ``spec.n_samples`` / ``spec.seed``.

    Returns
    -------
    DataFrame, shape (n, d)
        One column per uncertain parameter, in ``spec.parameters`` order, SI units.
    """
    n = spec.n_samples if n is None else n
    seed = spec.seed if seed is None else seed
    names = spec.parameter_names
    u = unit_samples(n, len(names), spec.sampling, seed)
    u = apply_correlation(u, names, spec.correlation)
    samples = pd.DataFrame(to_marginals(u, spec.parameters), columns=list(names))
    check_physical(samples)
    return samples


def physical_inputs(spec: UQSpec, samples: pd.DataFrame) -> pd.DataFrame:
    """``samples`` with each derived parameter replaced by the input it sets (oil_temperature → viscosity)."""
    if "oil_temperature" not in samples.columns:
        return samples
    out = samples.drop(columns=["oil_temperature"])
    try:
        out["viscosity"] = spec.viscosity_law.viscosity(samples["oil_temperature"].to_numpy(dtype=float))
    except ValueError as exc:
        raise InvalidParameterError(str(exc)) from None
    return out


def full_inputs(spec: UQSpec, samples: pd.DataFrame, input_names: Sequence[str]) -> pd.DataFrame:
    """Complete ``samples`` with the base case's value of every other input in ``input_names``.

    Raises
    ------
    InvalidParameterError
        When an input is neither uncertain nor set by the base case.
    """
    samples = physical_inputs(spec, samples)
    out = {}
    for name in input_names:
        if name in samples.columns:
            out[name] = samples[name].to_numpy(dtype=float)
            continue
        if name not in PARAMETERS:
            raise InvalidParameterError(f"the evaluator needs input {name!r}, which a UQ study cannot set")
        value = spec.base_value(name)
        if value is None:
            path = ".".join(PARAMETERS[name]["path"])
            raise InvalidParameterError(
                f"input {name!r} is neither uncertain nor set by the base case ({path}); add one of them"
            )
        out[name] = np.full(len(samples), value)
    return pd.DataFrame(out, index=samples.index)
