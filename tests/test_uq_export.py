"""Whirl-instability probability (closed form), and the ROSS ST_BearingElement export."""

from __future__ import annotations

import json

import numpy as np
import pytest

from hydrobearing.dynamics.stability import GRAVITY
from hydrobearing.errors import ArtifactError, InvalidParameterError
from hydrobearing.uq import (
    SurrogateEvaluator,
    load_ross_export,
    ross_export,
    run_uq,
    sample_inputs,
    save_ross_export,
    spec_from_dict,
)
from test_uq_fakes import BASE_CASE, INPUTS, OUTPUTS, LinearPredictor

# Isotropic bearing with cross-coupling q = a·W: kxx = kyy = k, kxy = −kyx = q, cxx = cyy = c, no cross
# damping. Lund: K_eq = k, γ² = q²/(ω² c²), m_crit = k c² / q², whatever the speed.
K, C, SLOPE = 1e7, 1e4, 1e5


def _isotropic():
    intercept = np.zeros(len(OUTPUTS))
    slopes = np.zeros((len(OUTPUTS), len(INPUTS)))
    for name, value in (("eccentricity_ratio", 0.3), ("kxx", K), ("kyy", K), ("cxx", C), ("cyy", C)):
        intercept[OUTPUTS.index(name)] = value
    intercept[OUTPUTS.index("min_film")] = 4e-5
    slopes[OUTPUTS.index("kxy"), INPUTS.index("load")] = SLOPE
    slopes[OUTPUTS.index("kyx"), INPUTS.index("load")] = -SLOPE
    return LinearPredictor(slopes=slopes, intercept=intercept)


def _spec(**over):
    data = {
        "case": BASE_CASE,
        "n_samples": 1 << 15,
        "seed": 1,
        "parameters": {"load": {"distribution": "uniform", "lower": 50.0, "upper": 250.0}},
        "evaluator": {"kind": "surrogate", "model": "in-memory"},
        "tracking": {"enabled": False},
    }
    data.update(over)
    return spec_from_dict(data)


# Sobol' points on a uniform input: the empirical fraction is within ~1/n of the exact one.
PROB_TOL = 1e-3


@pytest.mark.parametrize("mass", [10.0, None])
def test_whirl_probability_closed_form(mass):
    spec = _spec(rotor_mass_per_bearing=mass) if mass else _spec()
    result = run_uq(spec, predictor=_isotropic())
    p = {x.name: x for x in result.probabilities}["whirl_unstable"]
    # Unstable where m > k c² / (a W)²: above W* = √(k c² / m) / a, or for m = W / g above W*³ = g k c² / a².
    w_star = np.sqrt(K * C**2 / mass) / SLOPE if mass else (GRAVITY * K * C**2 / SLOPE**2) ** (1 / 3)
    exact = (250.0 - w_star) / 200.0
    assert abs(p.probability - exact) < PROB_TOL
    assert p.ci[0] <= exact <= p.ci[1]
    # kxx − kxy = k − aW < 0 above W = k / a = 100 N.
    q = {x.name: x for x in result.probabilities}["kxx_minus_kxy_negative"]
    assert abs(q.probability - 150.0 / 200.0) < PROB_TOL


SPEEDS = np.array([100.0, 200.0, 300.0, 450.0])


def _export(n=12):
    spec = _spec(
        n_samples=64,
        parameters={
            "load": {"distribution": "uniform", "lower": 50.0, "upper": 250.0},
            "preload": {"distribution": "uniform", "lower": 0.2, "upper": 0.5},
        },
    )
    evaluator = SurrogateEvaluator(LinearPredictor(), spec)
    samples = sample_inputs(spec).iloc[:n]
    return ross_export(evaluator, samples, SPEEDS), samples


def test_export_layout_is_speeds_by_samples():
    export, samples = _export()
    assert export.speeds.tolist() == SPEEDS.tolist()
    for name in ("kxx", "kxy", "kyx", "kyy", "cxx", "cxy", "cyx", "cyy"):
        assert export.coefficients[name].shape == (len(SPEEDS), len(samples))
    # Row i is speed i for every sample: compare one entry with a direct prediction.
    row = samples.iloc[[5]].assign(speed=SPEEDS[2], wear_depth=0.0)
    direct = LinearPredictor().predict(row)
    assert export.coefficients["kxy"][2, 5] == pytest.approx(direct["kxy"].iloc[0], rel=1e-14)


@pytest.mark.parametrize("suffix", ["json", "npz"])
def test_export_round_trip(tmp_path, suffix):
    export, _ = _export()
    path = save_ross_export(export, tmp_path / f"bearing.{suffix}")
    back = load_ross_export(path)
    np.testing.assert_array_equal(back.speeds, export.speeds)
    for k, v in export.coefficients.items():
        np.testing.assert_array_equal(back.coefficients[k], v)
    assert list(back.inputs.columns) == ["load", "preload"]
    if suffix == "json":
        data = json.loads(path.read_text())
        assert len(data["kxx"]) == len(SPEEDS) and len(data["kxx"][0]) == 12


def test_corrupt_export_refused(tmp_path):
    export, _ = _export()
    path = save_ross_export(export, tmp_path / "bearing.json")
    data = json.loads(path.read_text())
    data["cyy"] = data["cyy"][:2]
    path.write_text(json.dumps(data))
    with pytest.raises(ArtifactError, match=r"cyy must be shaped \(n_speeds=4, n_samples\)"):
        load_ross_export(path)
    with pytest.raises(InvalidParameterError, match=r"must end in \.json or \.npz"):
        save_ross_export(export, tmp_path / "bearing.csv")


def test_study_writes_export_for_its_first_samples():
    spec = _spec(n_samples=256, export={"speeds": SPEEDS.tolist(), "n_samples": 32})
    result = run_uq(spec, predictor=LinearPredictor())
    assert result.export.coefficients["cxx"].shape == (4, 32)
    np.testing.assert_array_equal(result.export.inputs["load"], result.samples["load"].iloc[:32])


def test_builds_ross_st_bearing_element():
    pytest.importorskip("ross", reason="ross-rotordynamics (the optional 'ross' extra) is not installed")
    from hydrobearing.uq import st_bearing_element

    export, samples = _export()
    element = st_bearing_element(export, n=0)
    bearings = list(iter(element))
    assert len(bearings) == len(samples)
    # Sample 3 at the second speed: ROSS's K(frequency) is [[kxx, kxy, ...], [kyx, kyy, ...], ...].
    k = np.asarray(bearings[3].K(SPEEDS[1]))
    assert k[0, 0] == pytest.approx(export.coefficients["kxx"][1, 3], rel=1e-9)
    assert k[0, 1] == pytest.approx(export.coefficients["kxy"][1, 3], rel=1e-9)
