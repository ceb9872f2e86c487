"""UQ spec: what is accepted, and one test per refused input with its message."""

from __future__ import annotations

import copy
from pathlib import Path

import pytest

from hydrobearing.errors import InvalidParameterError
from hydrobearing.uq import load_spec, spec_from_dict
from test_uq_fakes import BASE_CASE

ROOT = Path(__file__).resolve().parents[1]

GOOD = {
    "name": "t",
    "case": BASE_CASE,
    "n_samples": 1024,
    "sampling": "sobol",
    "parameters": {
        "clearance": {"distribution": "normal", "mean": 9e-5, "std": 2e-6},
        "viscosity": {"distribution": "lognormal", "mean": 0.05, "std": 0.005},
        "preload": {"distribution": "truncnormal", "mean": 0.4, "std": 0.05, "lower": 0.3, "upper": 0.5},
        "wear_depth": {"distribution": "uniform", "lower": 0.0, "upper": 2e-5},
    },
    "correlation": {"parameters": ["clearance", "viscosity"], "matrix": [[1.0, 0.3], [0.3, 1.0]]},
    "evaluator": {"kind": "surrogate", "model": "models:/m@best"},
    "thresholds": {"min_film_limit": 5e-6},
}


def _with(path, value):
    data = copy.deepcopy(GOOD)
    node = data
    *parents, leaf = path
    for k in parents:
        node = node[k]
    if value is _DELETE:
        del node[leaf]
    else:
        node[leaf] = value
    return data


_DELETE = object()


def test_good_spec_and_defaults():
    spec = spec_from_dict(GOOD)
    assert spec.parameter_names == ("clearance", "viscosity", "preload", "wear_depth")
    assert spec.correlation.matrix[0, 1] == 0.3 and not spec.correlation.matrix.flags.writeable
    assert spec.base_value("speed") == BASE_CASE["operation"]["speed"]
    assert spec.rotor_mass_per_bearing is None and spec.sobol is None and spec.confidence == 0.95


def test_shipped_example_specs_load():
    files = sorted((ROOT / "uq").glob("*.toml"))
    assert files, "uq/ ships example specs"
    for f in files:
        load_spec(f)


@pytest.mark.parametrize(
    ("path", "value", "message"),
    [
        (("colour",), "red", r"unknown key\(s\) in the UQ spec: colour"),
        (("parameters", "temperature"), {"distribution": "normal", "mean": 1, "std": 1}, "parameter name must be"),
        (("parameters", "clearance", "sigma"), 1.0, r"unknown key\(s\) in \[parameters.clearance\]: sigma"),
        (("parameters", "clearance", "distribution"), "weibull", "distribution must be one of"),
        (("parameters", "clearance", "std"), _DELETE, "needs mean, std; std is missing"),
        (("parameters", "clearance", "lower"), 1e-5, "takes only mean, std; got lower"),
        (("parameters", "clearance", "std"), -1e-6, r"clearance.std must be in \(0, inf\)"),
        (("parameters", "preload", "upper"), 1.2, r"preload.upper must be in \[0, 1\]"),
        (("parameters", "preload", "mean"), 0.6, r"preload.mean must be in \[lower, upper\]"),
        (("parameters", "wear_depth", "lower"), 3e-5, "lower must be < upper"),
        (("n_samples",), 1000, "n_samples must be a power of two with sampling = 'sobol'"),
        (("n_samples",), 1, r"n_samples must be an integer in \[2, inf\]"),
        (("sampling",), "halton", "sampling must be one of"),
        (("confidence",), 1.0, r"confidence must be in \(0, 1\)"),
        (("evaluator", "model"), _DELETE, "evaluator.model is required"),
        (("evaluator", "kind"), "oracle", "evaluator.kind must be one of"),
        (("evaluator", "workers"), 2, "apply to the solver evaluator only"),
        (("thresholds", "min_film_limit"), 0.0, r"min_film_limit must be in \(0, inf\)"),
        (("thresholds", "max_pressure"), 1e7, r"unknown key\(s\) in \[thresholds\]"),
        (("correlation", "matrix"), [[1.0, 0.3], [0.2, 1.0]], "finite and symmetric"),
        (("correlation", "matrix"), [[1.0, 1.0], [1.0, 1.0]], "positive definite"),
        (("correlation", "matrix"), [[2.0, 0.0], [0.0, 2.0]], "unit diagonal"),
        (("correlation", "parameters"), ["clearance", "load"], "names 'load', which is not under"),
        (("rotor_mass_per_bearing",), -3.0, r"rotor_mass_per_bearing must be in \(0, inf\)"),
        (("outputs",), ["kxx", "stiffness"], "outputs\\[\\] must be one of"),
        (("sobol",), {"n_base": 1024}, "Sobol indices assume independent inputs"),
        (("export",), {"speeds": [300.0, 200.0]}, "export.speeds must be strictly increasing"),
        (("case",), "missing-case.toml", "case file .* does not exist"),
        (("evaluator", "allow_outside"), "yes", "evaluator.allow_outside must be true or false"),
        (("tracking",), {"enabled": 1}, "tracking.enabled must be true or false"),
        (("parameters", "clearance", "mean"), "90e-6", "clearance.mean must be a finite number"),
    ],
)
def test_bad_spec_refused(path, value, message):
    with pytest.raises(InvalidParameterError, match=message):
        spec_from_dict(_with(path, value))


def test_sobol_base_must_be_power_of_two():
    data = _with(("correlation",), _DELETE)
    data["sobol"] = {"n_base": 1000}
    with pytest.raises(InvalidParameterError, match=r"sobol\.n_base must be a power of two"):
        spec_from_dict(data)


def test_solver_workers_and_scheduler_exclusive():
    data = _with(("evaluator",), {"kind": "solver", "workers": 2, "scheduler": "tcp://127.0.0.1:8786"})
    with pytest.raises(InvalidParameterError, match="not both"):
        spec_from_dict(data)


def test_case_file_resolved_next_to_spec(tmp_path):
    (tmp_path / "case.toml").write_text("[operation]\nspeed = 123.0\nload = 50.0\n")
    (tmp_path / "study.toml").write_text(
        'case = "case.toml"\nn_samples = 64\nsampling = "lhs"\n'
        '[parameters.load]\ndistribution = "uniform"\nlower = 40.0\nupper = 60.0\n'
        '[evaluator]\nkind = "solver"\nworkers = 1\n'
    )
    spec = load_spec(tmp_path / "study.toml")
    assert spec.base_value("speed") == 123.0 and spec.evaluator.workers == 1


def test_invalid_toml_refused(tmp_path):
    (tmp_path / "bad.toml").write_text("n_samples = = 3\n")
    with pytest.raises(InvalidParameterError, match="is not valid TOML"):
        load_spec(tmp_path / "bad.toml")
