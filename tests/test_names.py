"""The table of names is the one place for keys, units and ranges: every reader takes it from there, and a
bad value is refused naming the key and its range in the key's own unit."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hydrobearing import names
from hydrobearing.case import _KEYS as CASE_KEYS
from hydrobearing.case import CaseResult, load_case, solve_case
from hydrobearing.datasets.evaluate import OUTPUT_COLUMNS, flatten_result, solve_sample
from hydrobearing.datasets.spec import INPUT_PATHS, INPUT_UNITS
from hydrobearing.errors import InvalidParameterError
from hydrobearing.studies.sweep import speed_sweep
from hydrobearing.surrogates.cli import _INPUT_FLAGS
from hydrobearing.uq.spec import PARAMETERS

CASE = {
    "bearing": {"geometry": "elliptical", "stator_radius": 0.015, "clearance": 9e-5, "length": 0.02, "preload": 0.4},
    "fluid": {"viscosity": 0.05449},
    "operation": {"speed": 261.8, "load": 100.0},
    "grid": {"n_theta": 48, "n_z": 12},
}


def _with(table: str, **values) -> dict:
    case = {k: dict(v) for k, v in CASE.items()}
    case[table].update(values)
    return case


def test_every_input_lands_on_a_key_the_case_reader_accepts():
    for name, q in names.INPUTS.items():
        table, key = q.path
        assert key in CASE_KEYS[table], name


def test_readers_take_paths_units_and_ranges_from_the_table():
    # The dataset spec and the UQ spec used to keep their own copies; the wear-angle range disagreed.
    for name, q in names.INPUTS.items():
        assert INPUT_PATHS[name] == q.path
        assert INPUT_UNITS[name] == q.unit
        assert PARAMETERS[name]["range"] == q.range
        assert PARAMETERS[name]["unit"] == q.unit
    for name, (flag, text) in _INPUT_FLAGS.items():
        assert flag == names.INPUTS[name].flag
        assert names.INPUTS[name].description in text


def test_outputs_have_units_and_the_coefficients_their_matrix_place():
    assert set(OUTPUT_COLUMNS) <= set(names.OUTPUTS)
    for k, name in enumerate(names.STIFFNESS):
        q = names.OUTPUTS[name]
        assert (q.matrix, q.index, q.unit) == ("stiffness", (k // 2, k % 2), "N/m")
        assert names.OUTPUTS[q.dimensionless].unit == ""
    assert names.display("kxx").unit == "MN/m" and names.display("min_film").scale == 1e6


@pytest.mark.parametrize(
    ("table", "key", "value"),
    [
        ("bearing", "stator_radius", True),
        ("bearing", "clearance", "9e-5"),
        ("operation", "speed", "261.8"),
        ("operation", "load", False),
        ("fluid", "viscosity", "0.05"),
        ("bearing", "preload", True),
    ],
)
def test_booleans_and_quoted_numbers_are_refused_naming_the_key(table, key, value):
    # float(True) == 1.0 and float("261.8") parses: both were coerced and solved before.
    with pytest.raises(InvalidParameterError, match=rf"^{key} must be .*; got {value!r}".replace("(", r"\(")):
        load_case(_with(table, **{key: value}))


@pytest.mark.parametrize("angle", [400.0, 120.0])
def test_a_degree_key_is_reported_in_degrees(angle):
    """120° passed the key's old range (±180°) and was refused later in radians under another name."""
    with pytest.raises(InvalidParameterError, match=rf"wear_angle_deg must be in \[-90, 90\] deg; got {angle:g}"):
        load_case(_with("bearing", wear_angle_deg=angle, wear_depth=1e-5))


def test_case_file_errors_name_the_file(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text("[bearing]\nstator_radius = 0.015\nclearance = 9e-5\nlength = 0.02\nradius = 1\n")
    with pytest.raises(InvalidParameterError, match=r"^unknown key\(s\) in \[bearing\]: radius.* \(in .*bad\.toml\)$"):
        load_case(path)
    path.write_bytes(b"\xff\xfe[bearing]")
    with pytest.raises(InvalidParameterError, match="is not valid TOML"):
        load_case(path)
    with pytest.raises(InvalidParameterError, match="which is a directory"):
        load_case(tmp_path)


def test_one_row_for_datasets_and_sweeps():
    """The dataset row and the sweep row of the same case come from CaseResult.to_row: equal values."""
    result = solve_case(CASE)
    row = result.to_row()
    assert set(row) == set(names.OUTPUTS)
    data_row = flatten_result(solve_sample(CASE, False)[0])
    sweep = speed_sweep(CASE, [261.8])
    for name in (*names.COEFFICIENTS, "eccentricity_ratio", "attitude_angle_deg", "min_film", "sommerfeld"):
        assert data_row[name] == pytest.approx(row[name], rel=1e-12), name
        assert sweep[name][0] == pytest.approx(row[name], rel=1e-9), name
    # The row is the flattened matrices of the result, row-major.
    np.testing.assert_array_equal([row[n] for n in names.STIFFNESS], result.coefficients.stiffness.ravel())
    assert row["sommerfeld"] == pytest.approx(
        0.05449 * 261.8 * 0.02 * 0.015**3 / (math.pi * 100.0 * (9e-5) ** 2), rel=1e-12
    )


def test_a_position_case_row_has_no_coefficients():
    case = {**CASE, "operation": {"speed": 261.8, "position": [1e-5, -3e-5]}}
    row = CaseResult.to_row(solve_case(case))
    assert math.isnan(row["kxx"]) and row["eccentricity_ratio"] == pytest.approx(math.hypot(1e-5, 3e-5) / 9e-5)
