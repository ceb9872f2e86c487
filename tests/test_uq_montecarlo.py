"""Monte Carlo statistics: estimates, interval coverage, Wilson intervals, running statistics."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats

from hydrobearing.uq.montecarlo import event_probability, output_statistics, running_statistics, wilson_interval

TRIALS = 400
# A 95 % interval covers in 380 of 400 trials on average; binomial std √(400·0.95·0.05) = 4.4, so a
# coverage below 0.95 − 4σ/400 = 0.906 (or above 0.99) means the interval is wrong, not unlucky.
COVERAGE_LOW, COVERAGE_HIGH = 0.906, 0.99


def _coverage(draw, truth, attr, n):
    rng = np.random.default_rng(0)
    hits = 0
    for _ in range(TRIALS):
        lo, hi = getattr(output_statistics("y", draw(rng, n)), attr)
        hits += lo <= truth <= hi
    return hits / TRIALS


@pytest.mark.parametrize(
    ("label", "draw", "mean", "std"),
    [
        ("normal", lambda rng, n: rng.normal(3.0, 2.0, n), 3.0, 2.0),
        # Exponential: skewed and heavy-tailed (kurtosis 9): the std interval must use the sample kurtosis.
        ("exponential", lambda rng, n: rng.exponential(2.0, n), 2.0, 2.0),
    ],
)
def test_mean_and_std_intervals_cover(label, draw, mean, std):
    n = 2000
    assert COVERAGE_LOW <= _coverage(draw, mean, "mean_ci", n) <= COVERAGE_HIGH, label
    assert COVERAGE_LOW <= _coverage(draw, std, "std_ci", n) <= COVERAGE_HIGH, label


def test_quantile_intervals_cover():
    n = 2000
    for p, attr in ((0.05, "q05_ci"), (0.5, "q50_ci"), (0.95, "q95_ci")):
        truth = stats.norm.ppf(p)
        cov = _coverage(lambda rng, n: rng.standard_normal(n), truth, attr, n)
        assert COVERAGE_LOW <= cov <= COVERAGE_HIGH + 0.005, p  # order statistics round outwards


def test_statistics_values():
    v = np.arange(1.0, 101.0)
    s = output_statistics("y", np.concatenate([v, [np.nan]]))
    assert s.n == 100 and s.mean == 50.5
    assert s.std == pytest.approx(np.std(v, ddof=1), rel=1e-14)
    assert s.cov == pytest.approx(s.std / 50.5, rel=1e-14)
    assert (s.q05, s.q50, s.q95) == pytest.approx(tuple(np.quantile(v, [0.05, 0.5, 0.95])))


def test_wilson_interval_closed_forms():
    z = stats.norm.ppf(0.975)
    # 0 events in n: the upper bound is z² / (n + z²).
    lo, hi = wilson_interval(0, 100)
    assert lo == 0.0 and hi == pytest.approx(z * z / (100 + z * z), rel=1e-12)
    lo, hi = wilson_interval(100, 100)
    assert hi == 1.0 and lo == pytest.approx(100 / (100 + z * z), rel=1e-12)
    # Symmetric about 1/2 for count = n/2.
    lo, hi = wilson_interval(50, 100)
    assert lo + hi == pytest.approx(1.0, abs=1e-14)


def test_probability_interval_covers():
    rng = np.random.default_rng(3)
    p_true = 0.02
    hits = 0
    for _ in range(TRIALS):
        pr = event_probability("e", rng.random(500) < p_true)
        hits += pr.ci[0] <= p_true <= pr.ci[1]
    assert COVERAGE_LOW <= hits / TRIALS <= COVERAGE_HIGH


def test_undecided_samples_are_left_out():
    event = np.array([True, False, True, False])
    decided = np.array([True, True, False, True])
    pr = event_probability("e", event, decided)
    assert (pr.count, pr.n, pr.undecided) == (1, 3, 1) and pr.probability == pytest.approx(1 / 3)


def test_running_statistics_match_prefix_statistics():
    rng = np.random.default_rng(1)
    v = 1e6 + rng.normal(0.0, 1.0, 5000)  # a large offset: the running sums must not cancel
    n, mean, std = running_statistics(v, n_points=50)
    assert n[-1] == v.size and np.all(np.diff(n) > 0)
    for k in (0, len(n) // 2, len(n) - 1):
        assert mean[k] == pytest.approx(v[: n[k]].mean(), rel=1e-15, abs=1e-9)
        assert std[k] == pytest.approx(v[: n[k]].std(ddof=1), rel=1e-9)


def test_degenerate_output():
    s = output_statistics("y", np.full(10, 2.0))
    assert s.std == 0.0 and s.mean_ci == (2.0, 2.0) and math.isclose(s.cov, 0.0)
