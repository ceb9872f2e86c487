"""Input sampling: marginals, stratification, the Gaussian copula, reproducibility, physical ranges."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import special, stats

from hydrobearing.errors import InvalidParameterError
from hydrobearing.uq import sample_inputs, spec_from_dict
from hydrobearing.uq.sampling import unit_samples
from test_uq_fakes import BASE_CASE

PARAMS = {
    "clearance": {"distribution": "normal", "mean": 9e-5, "std": 2e-6},
    "viscosity": {"distribution": "lognormal", "mean": 0.05, "std": 0.01},
    "preload": {"distribution": "truncnormal", "mean": 0.4, "std": 0.1, "lower": 0.3, "upper": 0.45},
    "wear_depth": {"distribution": "uniform", "lower": 0.0, "upper": 2e-5},
}
# KS test at this level: a false alarm once in 10⁴ runs per marginal, with the seeds fixed anyway.
KS_P_MIN = 1e-4


def _spec(sampling="random", n=4096, **over):
    data = {
        "case": BASE_CASE,
        "n_samples": n,
        "sampling": sampling,
        "seed": 5,
        "parameters": PARAMS,
        "evaluator": {"kind": "solver", "workers": 1},
    }
    data.update(over)
    return spec_from_dict(data)


def _reference_cdfs():
    s2 = math.log1p((0.01 / 0.05) ** 2)
    a, b = (0.3 - 0.4) / 0.1, (0.45 - 0.4) / 0.1
    return {
        "clearance": stats.norm(9e-5, 2e-6).cdf,
        "viscosity": stats.lognorm(s=math.sqrt(s2), scale=math.exp(math.log(0.05) - s2 / 2)).cdf,
        "preload": stats.truncnorm(a, b, loc=0.4, scale=0.1).cdf,
        "wear_depth": stats.uniform(0.0, 2e-5).cdf,
    }


@pytest.mark.parametrize("sampling", ["random", "lhs", "sobol"])
def test_marginals_follow_their_distributions(sampling):
    samples = sample_inputs(_spec(sampling))
    for name, cdf in _reference_cdfs().items():
        assert stats.kstest(samples[name], cdf).pvalue > KS_P_MIN, name


def test_lognormal_mean_and_std_are_the_variables_own():
    x = sample_inputs(_spec("sobol", n=1 << 16))["viscosity"]
    # 3 Monte Carlo standard errors (Sobol' points do better); the sample std of a lognormal with CoV 0.2
    # has a standard error ≈ σ √((κ − 1) / 4n) with kurtosis κ ≈ 4.3: 0.9 σ/√n, rounded up to σ/√n.
    band = 3 * 0.01 / math.sqrt(len(x))
    assert abs(x.mean() - 0.05) < band
    assert abs(x.std() - 0.01) < band


def test_lhs_is_stratified():
    n = 200
    u = unit_samples(n, 3, "lhs", seed=1)
    for j in range(3):
        np.testing.assert_array_equal(np.sort(np.floor(u[:, j] * n)), np.arange(n))


def test_same_seed_same_samples_bitwise():
    a, b = sample_inputs(_spec("lhs")), sample_inputs(_spec("lhs"))
    assert a.equals(b)
    assert not a.equals(sample_inputs(_spec("lhs", seed=6)))


def test_sobol_needs_power_of_two():
    with pytest.raises(InvalidParameterError, match="power of two"):
        unit_samples(1000, 2, "sobol", seed=0)


# Standard error of a sample correlation r is (1 − ρ²)/√n; 5 of them with n = 2^14.
CORR_TOL = 5 * (1 - 0.6**2) / math.sqrt(1 << 14)


def test_correlation_of_normal_scores_is_imposed():
    corr = {"parameters": ["clearance", "viscosity"], "matrix": [[1.0, 0.6], [0.6, 1.0]]}
    samples = sample_inputs(_spec("sobol", n=1 << 14, correlation=corr))
    cdfs = _reference_cdfs()
    z = {k: special.ndtri(np.clip(cdfs[k](samples[k]), 1e-15, 1 - 1e-15)) for k in ("clearance", "viscosity")}
    r = np.corrcoef(z["clearance"], z["viscosity"])[0, 1]
    assert abs(r - 0.6) < CORR_TOL
    # The marginals are untouched by the copula.
    for name, cdf in cdfs.items():
        assert stats.kstest(samples[name], cdf).pvalue > KS_P_MIN, name
    # Uncorrelated pairs stay uncorrelated.
    z_p = special.ndtri(np.clip(cdfs["preload"](samples["preload"]), 1e-15, 1 - 1e-15))
    assert abs(np.corrcoef(z["clearance"], z_p)[0, 1]) < 5 / math.sqrt(len(samples))


def test_samples_outside_the_physical_range_refused():
    params = {"preload": {"distribution": "normal", "mean": 0.05, "std": 0.05}}
    with pytest.raises(InvalidParameterError, match=r"samples of preload fall outside its valid range \[0, 1\)"):
        sample_inputs(_spec(parameters=params))
