"""Monte Carlo statistics of sampled outputs, with confidence intervals.

Intervals are asymptotic (CLT), computed in one pass so that 10⁶ samples cost nothing extra:

- mean: x̄ ± z s/√n;
- standard deviation: delta method on the sample variance, se(s²) = √((m₄ − s⁴)/n) with m₄ the fourth
  central moment, se(s) = se(s²)/(2s) — it uses the sample kurtosis, so it holds for non-normal outputs;
- quantiles: distribution-free order-statistic interval, ranks n p ± z √(n p (1 − p));
- probabilities: Wilson score interval, which stays inside [0, 1] and is usable at p̂ = 0.

These intervals assume independent samples. With ``lhs`` or ``sobol`` sampling the estimator variance is
usually smaller, so the intervals are conservative there.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import special

from .._checks import check_range

QUANTILES = (0.05, 0.50, 0.95)


def _z(confidence: float) -> float:
    check_range("confidence", confidence, 0.0, 1.0, closed="neither")
    return float(special.ndtri(0.5 + 0.5 * confidence))


@dataclass(frozen=True)
class OutputStatistics:
    """Statistics of one output over ``n`` valid samples (units of the output; ``cov`` dimensionless).

    ``cov`` = std / |mean| (NaN when the mean is 0). ``*_ci`` are ``(low, high)`` at ``confidence``.
    """

    name: str
    n: int
    mean: float
    std: float
    cov: float
    q05: float
    q50: float
    q95: float
    mean_ci: tuple[float, float]
    std_ci: tuple[float, float]
    q05_ci: tuple[float, float]
    q50_ci: tuple[float, float]
    q95_ci: tuple[float, float]
    confidence: float

    def to_dict(self) -> dict[str, float]:
        d = {k: getattr(self, k) for k in ("name", "n", "mean", "std", "cov", "q05", "q50", "q95")}
        for k in ("mean", "std", "q05", "q50", "q95"):
            lo, hi = getattr(self, f"{k}_ci")
            d[f"{k}_ci_low"], d[f"{k}_ci_high"] = lo, hi
        d["confidence"] = self.confidence
        return d


def output_statistics(name: str, values: np.ndarray, confidence: float = 0.95) -> OutputStatistics:
    """Mean, std, CoV, 5/50/95 % quantiles and their CLT confidence intervals; NaNs are dropped.

    Parameters
    ----------
    values : ndarray, shape (n,)
    """
    z = _z(confidence)
    v = np.asarray(values, dtype=float).ravel()
    v = v[np.isfinite(v)]
    n = v.size
    if n < 2:
        nan2 = (np.nan, np.nan)
        return OutputStatistics(name, n, np.nan, np.nan, np.nan, np.nan, np.nan, np.nan, *(nan2,) * 5, confidence)
    mean = float(v.mean())
    dev = v - mean
    var = float(dev @ dev / (n - 1))
    std = float(np.sqrt(var))
    m4 = float(np.mean(dev**4))
    se_var = np.sqrt(max(m4 - var**2, 0.0) / n)
    se_std = se_var / (2.0 * std) if std > 0 else 0.0
    se_mean = std / np.sqrt(n)
    s = np.sort(v)
    qs, qcis = [], []
    for p in QUANTILES:
        qs.append(float(np.quantile(s, p)))
        half = z * np.sqrt(n * p * (1.0 - p))
        lo = int(np.clip(np.floor(n * p - half), 0, n - 1))
        hi = int(np.clip(np.ceil(n * p + half), 0, n - 1))
        qcis.append((float(s[lo]), float(s[hi])))
    cov = std / abs(mean) if mean != 0 else np.nan
    return OutputStatistics(
        name=name,
        n=n,
        mean=mean,
        std=std,
        cov=float(cov),
        q05=qs[0],
        q50=qs[1],
        q95=qs[2],
        mean_ci=(mean - z * se_mean, mean + z * se_mean),
        std_ci=(max(std - z * se_std, 0.0), std + z * se_std),
        q05_ci=qcis[0],
        q50_ci=qcis[1],
        q95_ci=qcis[2],
        confidence=confidence,
    )


@dataclass(frozen=True)
class Probability:
    """Estimated probability of an event over ``n`` samples where it could be decided.

    ``ci``: Wilson score interval at ``confidence``. ``undecided``: samples where the event could not
    be evaluated (failed sample, missing output), left out of ``n``.
    """

    name: str
    description: str
    count: int
    n: int
    probability: float
    ci: tuple[float, float]
    confidence: float
    undecided: int = 0

    def to_dict(self) -> dict[str, float]:
        return {
            "name": self.name,
            "description": self.description,
            "count": self.count,
            "n": self.n,
            "probability": self.probability,
            "ci_low": self.ci[0],
            "ci_high": self.ci[1],
            "confidence": self.confidence,
            "undecided": self.undecided,
        }


def wilson_interval(count: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """Wilson score interval for a binomial proportion ``count / n``."""
    if n == 0:
        return (np.nan, np.nan)
    z = _z(confidence)
    p = count / n
    denom = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    # At count = 0 (n) the bound is exactly 0 (1); rounding would leave ~1e-18 instead.
    low = 0.0 if count == 0 else max(0.0, centre - half)
    high = 1.0 if count == n else min(1.0, centre + half)
    return (low, high)


def event_probability(
    name: str, event: np.ndarray, decided: np.ndarray | None = None, *, description: str = "", confidence=0.95
) -> Probability:
    """Probability of a boolean ``event`` (shape (n,)) over the samples where ``decided`` is True."""
    event = np.asarray(event, dtype=bool)
    decided = np.ones_like(event) if decided is None else np.asarray(decided, dtype=bool)
    n = int(np.count_nonzero(decided))
    count = int(np.count_nonzero(event & decided))
    p = count / n if n else np.nan
    return Probability(
        name=name,
        description=description,
        count=count,
        n=n,
        probability=float(p),
        ci=wilson_interval(count, n, confidence),
        confidence=confidence,
        undecided=int(event.size - n),
    )


def running_statistics(values: np.ndarray, n_points: int = 200) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Running mean and std against the number of samples, at ~log-spaced N (for the convergence plot).

    Returns
    -------
    n : ndarray of int, shape (m,)
    mean, std : ndarray, shape (m,)
    """
    v = np.asarray(values, dtype=float).ravel()
    v = v[np.isfinite(v)]
    if v.size < 2:
        return np.array([], dtype=int), np.array([]), np.array([])
    # Shift by the first value: running sums of x - x0 avoid cancellation in E[x²] - E[x]².
    d = v - v[0]
    s1 = np.cumsum(d)
    s2 = np.cumsum(d * d)
    n = np.unique(np.geomspace(2, v.size, n_points).astype(int))
    mean = v[0] + s1[n - 1] / n
    var = (s2[n - 1] - s1[n - 1] ** 2 / n) / (n - 1)
    return n, mean, np.sqrt(np.maximum(var, 0.0))
