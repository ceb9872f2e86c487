"""End-to-end UQ studies on a closed-form surrogate: statistics, thresholds, Sobol, box check, report."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scipy import special

from hydrobearing.errors import InvalidParameterError
from hydrobearing.uq import run_uq, spec_from_dict, write_report
from test_uq_fakes import BASE_CASE, INPUTS, INTERCEPT, OUTPUTS, SLOPES, LinearPredictor, linear_output_moments

# Inputs: normal speed and load, uniform preload, fixed wear depth (from the base case).
MEANS = {"speed": 300.0, "load": 150.0, "preload": 0.35, "wear_depth": 0.0}
STDS = {"speed": 20.0, "load": 15.0, "preload": 0.35 / math.sqrt(3.0)}  # uniform(0, 0.7): std 0.7/√12
N = 1 << 14
# Statistical tolerance: a 5-sigma band of the Monte Carlo estimator; Sobol' points do better.
SIGMAS = 5.0


def _spec(**over):
    data = {
        "name": "linear",
        "case": BASE_CASE,
        "n_samples": N,
        "sampling": "sobol",
        "seed": 3,
        "parameters": {
            "speed": {"distribution": "truncnormal", "mean": 300.0, "std": 20.0, "lower": 50.0, "upper": 550.0},
            "load": {"distribution": "truncnormal", "mean": 150.0, "std": 15.0, "lower": 10.0, "upper": 300.0},
            "preload": {"distribution": "uniform", "lower": 0.0, "upper": 0.7},
        },
        "evaluator": {"kind": "surrogate", "model": "fake"},
        "thresholds": {"min_film_limit": 3e-5},
        "tracking": {"enabled": False},
    }
    data.update(over)
    return spec_from_dict(data)


def test_statistics_match_closed_form():
    # The truncations sit > 7 std away: the inputs are normal to 1e-12.
    result = run_uq(_spec(), predictor=LinearPredictor())
    mean, std = linear_output_moments(MEANS, STDS)
    for k, name in enumerate(OUTPUTS):
        s = result.statistics[k]
        assert s.name == name
        assert abs(s.mean - mean[k]) <= SIGMAS * std[k] / math.sqrt(N) + 1e-12 * abs(mean[k])
        # std of the sample std ≈ std / sqrt(2N) for near-normal outputs; uniform preload is lighter-tailed.
        assert abs(s.std - std[k]) <= SIGMAS * std[k] / math.sqrt(2 * N)
        assert s.mean_ci[0] <= s.mean <= s.mean_ci[1]
        assert s.q05 < s.q50 < s.q95


def test_threshold_probabilities_match_closed_form():
    # kxx - kxy and min_film are affine in independent inputs; min_film is nearly normal (CLT of 3 terms
    # dominated by the normal ones), kxx - kxy too: P = Φ((limit - μ)/σ) to the tolerance below.
    spec = _spec()
    result = run_uq(spec, predictor=LinearPredictor())
    probs = {p.name: p for p in result.probabilities}
    mean, std = linear_output_moments(MEANS, STDS)
    i_h = OUTPUTS.index("min_film")
    a = SLOPES[OUTPUTS.index("kxx")] - SLOPES[OUTPUTS.index("kxy")]
    mu = np.array([MEANS[n] for n in INPUTS])
    sd = np.array([STDS.get(n, 0.0) for n in INPUTS])
    d_mean = INTERCEPT[2] - INTERCEPT[3] + a @ mu
    d_std = math.sqrt((a**2) @ (sd**2))
    # Non-normality of the uniform-preload term bounds how close Φ is; measured by brute force below.
    brute = _brute_force_probabilities(spec)
    assert abs(probs["kxx_minus_kxy_negative"].probability - brute["kxx_minus_kxy_negative"]) < 0.01
    assert abs(probs["min_film_below"].probability - brute["min_film_below"]) < 0.01
    # And the normal approximation is in the right place (checks sign conventions of the events).
    assert abs(probs["kxx_minus_kxy_negative"].probability - special.ndtr(-d_mean / d_std)) < 0.03
    assert abs(probs["min_film_below"].probability - special.ndtr((3e-5 - mean[i_h]) / std[i_h])) < 0.03
    for p in probs.values():
        assert p.ci[0] <= p.probability <= p.ci[1]


def _brute_force_probabilities(spec):
    rng = np.random.default_rng(12345)
    n = 1_000_000  # sampling error of the brute-force fractions ≈ 5e-4
    x = np.column_stack([rng.normal(300, 20, n), rng.normal(150, 15, n), rng.uniform(0, 0.7, n), np.zeros(n)])
    out = LinearPredictor().predict(pd.DataFrame(x, columns=list(INPUTS)))
    return {
        "kxx_minus_kxy_negative": float(np.mean(out["kxx"] - out["kxy"] < 0)),
        "min_film_below": float(np.mean(out["min_film"] < spec.thresholds.min_film_limit)),
    }


def test_outside_training_box_refused_with_count():
    spec = _spec(
        parameters={
            "speed": {"distribution": "normal", "mean": 530.0, "std": 20.0},
            "load": {"distribution": "uniform", "lower": 100.0, "upper": 200.0},
        },
        n_samples=1024,
    )
    pred = LinearPredictor()
    expected = None
    with pytest.raises(InvalidParameterError, match=r"(\d+) of 1024 samples lie outside") as info:
        run_uq(spec, predictor=pred)
    from hydrobearing.uq import sample_inputs

    expected = int((sample_inputs(spec)["speed"] > 550.0).sum())
    assert expected > 0
    assert info.value.args[0].startswith(f"{expected} of 1024")
    assert "speed" in info.value.args[0] and "allow_outside" in info.value.args[0]
    assert pred.calls == 0  # refused before evaluating anything


def test_outside_training_box_allowed_is_flagged():
    spec = _spec(
        parameters={"speed": {"distribution": "normal", "mean": 530.0, "std": 20.0}},
        n_samples=1024,
    )
    result = run_uq(spec, predictor=LinearPredictor(), allow_outside=True)
    outside = result.samples["speed"].to_numpy() > 550.0
    np.testing.assert_array_equal(result.evaluation.outside, outside)
    assert result.summary()["n_outside_training_box"] == int(outside.sum()) > 0
    assert any("outside the surrogate's training box" in n for n in result.notes)


def test_missing_fixed_input_refused():
    case = {"operation": {"speed": 300.0}}  # no load, preload, wear depth
    spec = _spec(case=case, parameters={"speed": {"distribution": "uniform", "lower": 100.0, "upper": 200.0}})
    with pytest.raises(InvalidParameterError, match="'load' is neither uncertain nor set by the base case"):
        run_uq(spec, predictor=LinearPredictor())


# Saltelli with N = 4096 Sobol' base points on an affine function: error well under 0.01 (measured 1e-3).
SOBOL_TOL = 0.02


def test_sobol_indices_of_affine_model():
    # For an affine model S_i = S_Ti = a_i² σ_i² / Σ_j a_j² σ_j².
    spec = _spec(sobol={"n_base": 4096, "n_bootstrap": 20})
    result = run_uq(spec, predictor=LinearPredictor())
    sd = np.array([STDS[n] for n in ("speed", "load", "preload")])
    methods = {s.method: s for s in result.sobol}
    assert set(methods) == {"saltelli", "pce-fit"}
    for s in methods.values():
        for j, out in enumerate(s.outputs):
            a = SLOPES[OUTPUTS.index(out), :3]
            exact = a**2 * sd**2 / np.sum(a**2 * sd**2)
            np.testing.assert_allclose(s.first[:, j], exact, atol=SOBOL_TOL, err_msg=f"{s.method} {out}")
            np.testing.assert_allclose(s.total[:, j], exact, atol=SOBOL_TOL, err_msg=f"{s.method} {out}")


def test_report_files(tmp_path):
    spec = _spec(sobol={"n_base": 1024, "n_bootstrap": 10}, export={"speeds": [100.0, 200.0, 300.0], "n_samples": 16})
    result = run_uq(spec, predictor=LinearPredictor())
    paths = write_report(result, tmp_path / "r")
    for role in (
        "summary",
        "statistics",
        "probabilities",
        "sobol",
        "samples",
        "convergence",
        "histograms",
        "sobol_plot",
        "ross_export",
        "report",
    ):
        assert paths[role].is_file() and paths[role].stat().st_size > 0, role
    stats = pd.read_csv(paths["statistics"])
    assert list(stats["name"]) == list(OUTPUTS)
    frame = pd.read_parquet(paths["samples"])
    assert len(frame) == N and {"speed", "kxx", "outside_training_box", "failed"} <= set(frame.columns)
    summary = json.loads(paths["summary"].read_text())
    assert summary["n_samples"] == N and summary["n_valid"] == N
    text = paths["report"].read_text()
    assert "kxx - kxy < 0" in text and "Sobol" in text


def test_tracked_run(tmp_path, monkeypatch):
    pytest.importorskip("mlflow")
    from hydrobearing import tracking

    monkeypatch.chdir(tmp_path)
    uri = f"sqlite:///{tmp_path / 'mlflow.db'}"
    spec = _spec(
        n_samples=1024,
        outputs=["eccentricity_ratio", "attitude_angle_deg", "kxx"],  # fewer figure panels
        tracking={"enabled": True, "experiment": "uq-test"},
    )
    result = run_uq(spec, predictor=LinearPredictor(), tracking_uri=uri, outdir=tmp_path / "report")
    assert result.run_id
    run = tracking.get_run(result.run_id, tracking_uri=uri)
    assert run.data.params["uq.n_samples"] == "1024"
    assert math.isclose(run.data.metrics["kxx.mean"], result.statistics[2].mean, rel_tol=1e-12)
    assert "P.kxx_minus_kxy_negative" in run.data.metrics
    arts = tracking.list_artifacts(result.run_id, "report", tracking_uri=uri)
    assert {"report/histograms.png", "report/convergence.png", "report/statistics.csv"} <= set(arts)


def test_shipped_paper_comparison_study_runs(tmp_path):
    # The example spec end to end (fewer samples), on the stand-in surrogate that has the same inputs.
    from hydrobearing.uq import load_spec

    root = Path(__file__).resolve().parents[1]
    shipped = load_spec(root / "uq" / "paper-comparison.toml")
    data = {**shipped.source, "case": shipped.case, "n_samples": 1024, "tracking": {"enabled": False}}
    data["sobol"] = {"n_base": 256, "n_bootstrap": 0}
    data["export"] = {**data["export"], "n_samples": 4}
    spec = spec_from_dict(data)
    assert spec.case["grid"] == {"n_theta": 72, "n_z": 18}  # the dataset's base case
    result = run_uq(spec, predictor=LinearPredictor(), outdir=tmp_path)
    assert result.evaluation.n_outside == 0 and result.export.coefficients["kxx"].shape == (5, 4)
    assert {p.name for p in result.probabilities} == {"min_film_below", "kxx_minus_kxy_negative", "whirl_unstable"}
