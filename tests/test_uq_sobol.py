"""Sobol indices on the Ishigami function (exact indices known), by Saltelli MC and from PCE coefficients."""

from __future__ import annotations

from dataclasses import dataclass

import chaospy
import numpy as np
import pandas as pd
import pytest
from scipy import stats

from hydrobearing.uq import pce_fit_indices, pce_indices, run_uq, saltelli_indices, spec_from_dict
from test_uq_fakes import BASE_CASE, LinearPredictor

A, B = 7.0, 0.1
# The agreement criterion between the estimates (and each against the exact values).
AGREE_TOL = 0.02


@dataclass(frozen=True)
class Marginal:
    """Anything with ``name`` and ``chaospy()`` is a marginal for the Sobol estimators."""

    name: str
    dist: object

    def chaospy(self):
        return self.dist


MARGINALS = [Marginal(f"x{i}", chaospy.Uniform(-np.pi, np.pi)) for i in (1, 2, 3)]


def ishigami(frame: pd.DataFrame) -> np.ndarray:
    x1, x2, x3 = frame.to_numpy().T
    return np.sin(x1) + A * np.sin(x2) ** 2 + B * x3**4 * np.sin(x1)


def exact_indices():
    pi = np.pi
    v1 = 0.5 * (1 + B * pi**4 / 5) ** 2
    v2 = A**2 / 8
    v13 = 8 * B**2 * pi**8 / 225
    var = v1 + v2 + v13
    return np.array([v1, v2, 0.0]) / var, np.array([v1 + v13, v2, v13]) / var


def test_saltelli_matches_exact_ishigami():
    first, total = exact_indices()
    s = saltelli_indices(ishigami, MARGINALS, n_base=1 << 14, seed=1, n_bootstrap=50)
    np.testing.assert_allclose(s.first[:, 0], first, atol=AGREE_TOL)
    np.testing.assert_allclose(s.total[:, 0], total, atol=AGREE_TOL)
    assert s.evaluations == (1 << 14) * 5
    # The bootstrap intervals bracket the estimates.
    assert np.all(s.first_ci[0] <= s.first) and np.all(s.first <= s.first_ci[1])


def test_saltelli_agrees_with_scipy():
    dists = [stats.uniform(-np.pi, 2 * np.pi)] * 3
    ref = stats.sobol_indices(
        func=lambda x: ishigami(pd.DataFrame(x.T)), n=1 << 13, dists=dists, rng=np.random.default_rng(2)
    )
    s = saltelli_indices(ishigami, MARGINALS, n_base=1 << 13, seed=2, n_bootstrap=0)
    np.testing.assert_allclose(s.first[:, 0], ref.first_order, atol=AGREE_TOL)
    np.testing.assert_allclose(s.total[:, 0], ref.total_order, atol=AGREE_TOL)


def test_pce_fit_matches_exact_ishigami():
    # Order 8 resolves sin and x⁴ over [-π, π] (measured index error < 1e-3).
    first, total = exact_indices()
    x = pd.DataFrame(np.random.default_rng(4).uniform(-np.pi, np.pi, (2000, 3)), columns=["x1", "x2", "x3"])
    y = pd.DataFrame({"y": ishigami(x)})
    s = pce_fit_indices(x, y, MARGINALS, order=8)
    np.testing.assert_allclose(s.first[:, 0], first, atol=AGREE_TOL)
    np.testing.assert_allclose(s.total[:, 0], total, atol=AGREE_TOL)


def test_project_pce_indices_agree_with_saltelli_on_the_same_pce():
    # The surrogate layer's PCE fitted to Ishigami: its coefficient indices and a Saltelli MC estimate
    # through its predict() must agree (same function, same uniform distribution over its box).
    from hydrobearing.surrogates.pce import PolynomialChaosRegressor

    rng = np.random.default_rng(5)
    x = rng.uniform(-np.pi, np.pi, (2000, 3))
    x[:2] = [[-np.pi] * 3, [np.pi] * 3]  # the regressor's box is the data's span: make it the full cube
    pce = PolynomialChaosRegressor(orders=(8,), solvers=("lstsq",)).fit(x, ishigami(pd.DataFrame(x))[:, None])
    first_pce, total_pce = pce.sobol_indices()
    s = saltelli_indices(lambda f: pce.predict(f.to_numpy()), MARGINALS, n_base=1 << 14, seed=6, n_bootstrap=0)
    np.testing.assert_allclose(s.first, first_pce, atol=AGREE_TOL)
    np.testing.assert_allclose(s.total, total_pce, atol=AGREE_TOL)
    first, total = exact_indices()
    np.testing.assert_allclose(first_pce[:, 0], first, atol=AGREE_TOL)
    np.testing.assert_allclose(total_pce[:, 0], total, atol=AGREE_TOL)


def test_pce_indices_from_hand_built_coefficients():
    # y = 3 φ_1(x1) + 4 φ_1(x2) + 12 φ_1(x1) φ_1(x2): Var = 9 + 16 + 144 = 169.
    active = np.array([[0, 0], [1, 0], [0, 1], [1, 1]])
    coef = np.array([5.0, 3.0, 4.0, 12.0])
    s = pce_indices(active, coef, ("a", "b"))
    np.testing.assert_allclose(s.first[:, 0], [9 / 169, 16 / 169], rtol=1e-14)
    np.testing.assert_allclose(s.total[:, 0], [153 / 169, 160 / 169], rtol=1e-14)


def test_study_reports_surrogate_pce_indices_beside_saltelli():
    # A PCE BearingSurrogate trained (dimensional outputs, no log inputs) on the affine fake over a box;
    # a study uniform over that same box: its coefficient indices are the study's and match Saltelli.
    from hydrobearing.surrogates.base import BearingSurrogate

    box = {"speed": (100.0, 500.0), "load": (20.0, 280.0)}
    rng = np.random.default_rng(8)
    x = pd.DataFrame({k: rng.uniform(lo, hi, 400) for k, (lo, hi) in box.items()})
    x.iloc[0], x.iloc[1] = [100.0, 20.0], [500.0, 280.0]
    full = x.assign(preload=0.4, wear_depth=0.0)
    y = LinearPredictor().predict(full).drop(columns="outside_training_box")
    model = BearingSurrogate(
        kind="pce",
        params={"orders": (1, 2), "solvers": ("lstsq",)},
        inputs=tuple(box),
        outputs=("kxx", "eccentricity_ratio", "kxy", "kyx", "kyy", "cxx", "cxy", "cyx", "cyy"),
        dimensionless=False,
        log_inputs=(),
    ).fit(pd.concat([x, y], axis=1))
    spec = spec_from_dict(
        {
            "case": BASE_CASE,
            "n_samples": 1024,
            "parameters": {k: {"distribution": "uniform", "lower": lo, "upper": hi} for k, (lo, hi) in box.items()},
            "evaluator": {"kind": "surrogate", "model": "in-memory"},
            "sobol": {"n_base": 4096, "n_bootstrap": 0},
            "tracking": {"enabled": False},
        }
    )
    result = run_uq(spec, predictor=model)
    by = {s.method: s for s in result.sobol}
    assert {"saltelli", "pce-surrogate", "pce-fit"} <= set(by)
    own, mc = by["pce-surrogate"], by["saltelli"]
    assert "training box" in own.note
    for out in ("kxx", "cyy", "eccentricity_ratio"):
        j_own, j_mc = own.outputs.index(out), mc.outputs.index(out)
        np.testing.assert_allclose(own.first[:, j_own], mc.first[:, j_mc], atol=AGREE_TOL, err_msg=out)
        np.testing.assert_allclose(own.total[:, j_own], mc.total[:, j_mc], atol=AGREE_TOL, err_msg=out)


def test_power_of_two_required():
    with pytest.raises(ValueError, match="power of two"):
        saltelli_indices(ishigami, MARGINALS, n_base=1000)
