"""Datasets over the dimensionless groups: derived inputs (S, L/D, F/R, d0/F) and log-spaced design inputs."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hydrobearing.case import run_case
from hydrobearing.datasets.design import design_inputs
from hydrobearing.datasets.evaluate import case_for_sample
from hydrobearing.datasets.spec import load_spec
from hydrobearing.errors import InvalidParameterError

# The derived keys are products and quotients of doubles: equal to a few ulps.
ROUND_OFF = 1e-12
BASE = {
    "bearing": {"geometry": "elliptical", "stator_radius": 0.05},
    "fluid": {"viscosity": 0.05},
    "operation": {"speed": 300.0},
    "grid": {"n_theta": 32, "n_z": 8},
}


def spec(inputs: dict, design: dict | None = None) -> dict:
    return {"base": BASE, "inputs": inputs, "design": design or {"method": "lhs", "samples": 64, "seed": 3}}


GROUP_INPUTS = {
    "speed": 300.0,
    "clearance_ratio": [5e-4, 2.5e-3],
    "length_to_diameter": [0.25, 1.0],
    "preload": [0.0, 0.5],
    "wear_ratio": [0.0, 0.5],
    "sommerfeld_number": [0.03, 3.0],
}


def test_derived_inputs_set_the_dimensional_keys():
    case = case_for_sample(
        BASE, {"clearance_ratio": 1e-3, "length_to_diameter": 0.5, "wear_ratio": 0.2, "sommerfeld_number": 0.4}
    )
    b = case["bearing"]
    assert b["clearance"] == pytest.approx(5e-5, rel=ROUND_OFF)
    assert b["length"] == pytest.approx(0.05, rel=ROUND_OFF)
    assert b["wear_depth"] == pytest.approx(1e-5, rel=ROUND_OFF)
    s = 0.05 * 300.0 * b["length"] * 0.05**3 / (math.pi * case["operation"]["load"] * b["clearance"] ** 2)
    assert s == pytest.approx(0.4, rel=ROUND_OFF)


def test_solver_reports_the_sommerfeld_number_it_was_given():
    # Independent of the formula above: the solver computes S from the case it solves.
    case = case_for_sample(BASE, {"clearance_ratio": 1e-3, "length_to_diameter": 0.5, "sommerfeld_number": 0.4})
    case["bearing"].update(preload=0.0)
    assert run_case(case)["sommerfeld"] == pytest.approx(0.4, rel=ROUND_OFF)


def test_log_input_is_log_uniform():
    s = load_spec(spec(GROUP_INPUTS, {"method": "lhs", "samples": 400, "seed": 3, "log_inputs": ["sommerfeld_number"]}))
    column = design_inputs(s)["sommerfeld_number"].to_numpy()
    u = np.log(column / 0.03) / np.log(100.0)
    assert column.min() >= 0.03 and column.max() <= 3.0
    # A Latin hypercube puts exactly one point in each of n equal strata of u.
    counts = np.bincount(np.minimum((u * 400).astype(int), 399), minlength=400)
    assert np.all(counts == 1)


def test_existing_specs_keep_their_hash():
    # log_inputs is written only when used: a spec without it hashes as before the key existed.
    data = spec({"speed": [100.0, 200.0], "load": [10.0, 20.0], "preload": 0.0, "wear_depth": 0.0})
    assert "log_inputs" not in load_spec(data, check_cases=False).to_dict()["design"]


def test_refuses_an_input_and_its_derived_form_together():
    inputs = {**GROUP_INPUTS, "load": 100.0}
    with pytest.raises(InvalidParameterError, match="load or sommerfeld_number"):
        load_spec(spec(inputs))


def test_refuses_a_log_input_that_is_not_varied():
    with pytest.raises(InvalidParameterError, match=r"design\.log_inputs entry 'speed' must be a varied input"):
        load_spec(spec(GROUP_INPUTS, {"method": "lhs", "samples": 8, "seed": 1, "log_inputs": ["speed"]}))


def test_refuses_a_log_input_reaching_zero():
    inputs = {**GROUP_INPUTS, "preload": [0.0, 0.5]}
    with pytest.raises(InvalidParameterError, match="needs a range > 0"):
        load_spec(spec(inputs, {"method": "lhs", "samples": 8, "seed": 1, "log_inputs": ["preload"]}))


def test_refuses_a_derived_input_without_its_base_key():
    base = {**BASE, "bearing": {"geometry": "elliptical"}}
    with pytest.raises(InvalidParameterError, match="clearance_ratio needs stator_radius"):
        load_spec({**spec(GROUP_INPUTS), "base": base})


def test_clearance_ratio_range_is_checked():
    inputs = {**GROUP_INPUTS, "clearance_ratio": [5e-4, 1.5]}
    with pytest.raises(InvalidParameterError, match="clearance_ratio high"):
        load_spec(spec(inputs))
