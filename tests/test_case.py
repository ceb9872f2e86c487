"""Case files: parsing and defaults, the JSON result names, the shipped reference cases, refused input."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest

import hydrobearing
from hydrobearing.case import DEFAULT_N_THETA, DEFAULT_N_Z, load_case, run_case, solve_case
from hydrobearing.dynamics import analytic
from hydrobearing.errors import InvalidParameterError
from hydrobearing.geometry import Bearing, Composite, Elliptical, RotorPosition, Worn
from hydrobearing.reynolds.fluid import Fluid
from hydrobearing.reynolds.grid import Grid
from hydrobearing.reynolds.loads import film_loads
from hydrobearing.reynolds.options import ModelOptions
from hydrobearing.reynolds.pressure import solve_pressure
from hydrobearing.reynolds.problem import FilmProblem

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

EXAMPLES_DIR = Path(hydrobearing.__file__).parent / "examples"


def _is_loaded_case(path: Path) -> bool:
    # The examples folder also ships a rotor file and its bearing case, whose load is the rotor's weight
    # share (tests/test_rotor_*.py): only bearing cases that give their own load belong here.
    data = tomllib.loads(path.read_text())
    return "bearing" in data and "load" in data.get("operation", {})


EXAMPLES = [p for p in sorted(EXAMPLES_DIR.glob("*.toml")) if _is_loaded_case(p)]

# The equilibrium's own stopping test is |f + W| / W ≤ 1e-10; the JSON force is that force.
BALANCE_TOL = 1e-8
# The shipped short bearing (L/D = 1/8) against the Ocvirk limit: ε is 1 % larger (a finite bearing carries
# less than the short-bearing theory at the same ε), φ 0.05° apart (measured at the default 96 × 24 grid).
SHORT_EPS_TOL, SHORT_ATTITUDE_TOL_DEG = 0.02, 0.5
# The coarse grid the examples are checked on (fast; the defaults are in the files' own [grid] or case.py).
COARSE = {"n_theta": 48, "n_z": 12}

ELLIPTICAL = {
    "name": "elliptical test case",
    "bearing": {"geometry": "elliptical", "stator_radius": 0.015, "clearance": 9e-5, "length": 0.02, "preload": 0.4},
    "fluid": {"viscosity": 0.05449},
    "operation": {"speed": 261.8, "position": [1e-5, -3e-5]},
    "grid": {"n_theta": 64, "n_z": 17},
}


def _with(base: dict, table: str, **values) -> dict:
    case = {k: (dict(v) if isinstance(v, dict) else v) for k, v in base.items()}
    case.setdefault(table, {})
    case[table].update(values)
    return case


def _without(base: dict, table: str, key: str) -> dict:
    case = {k: (dict(v) if isinstance(v, dict) else v) for k, v in base.items()}
    del case[table][key]
    return case


def test_defaults():
    case = load_case(
        {
            "bearing": {"stator_radius": 0.015, "clearance": 9e-5, "length": 0.02},
            "fluid": {"viscosity": 0.05},
            "operation": {"speed": 100.0, "load": 50.0},
        }
    )
    assert (case.grid.n_theta, case.grid.n_z) == (DEFAULT_N_THETA, DEFAULT_N_Z)
    assert case.options == ModelOptions()
    assert case.fluid.density == 870.0
    assert case.load_angle == pytest.approx(-math.pi / 2)
    assert case.position is None and case.load == 50.0
    assert type(case.bearing.profile).__name__ == "Cylindrical"


def test_a_position_case_solves_what_it_says():
    """run_case at a position is the film loads of solve_pressure with the same inputs, under the JSON names."""
    result = run_case(ELLIPTICAL)
    bearing = Bearing(Elliptical(0.015, 9e-5, 0.4), 0.02)
    sol = solve_pressure(FilmProblem(bearing, Fluid(0.05449), Grid(64, 17, 0.02)), RotorPosition(1e-5, -3e-5), 261.8)
    loads = film_loads(sol)
    assert result["force"] == list(loads.force)
    assert result["max_pressure"] == loads.max_pressure
    assert result["min_film"] == loads.min_film
    assert result["friction_torque"] == loads.friction_torque
    assert result["side_flow"] == loads.side_flow
    assert result["position"] == [1e-5, -3e-5]
    assert result["eccentricity_ratio"] == pytest.approx(math.hypot(1e-5, 3e-5) / 9e-5)
    assert "stiffness" not in result  # no load, no equilibrium, no K and C
    json.dumps(result, allow_nan=False)


def test_toml_and_dict_give_the_same_result(tmp_path):
    path = tmp_path / "case.toml"
    path.write_text(
        'name = "elliptical test case"\n'
        '[bearing]\ngeometry = "elliptical"\nstator_radius = 0.015\nclearance = 9e-5\nlength = 0.02\npreload = 0.4\n'
        "[fluid]\nviscosity = 0.05449\n"
        "[operation]\nspeed = 261.8\nposition = [1e-5, -3e-5]\n"
        "[grid]\nn_theta = 64\nn_z = 17\n"
    )
    assert run_case(path) == run_case(ELLIPTICAL) == hydrobearing.run_case(str(path))


def test_wear_on_an_elliptical_bore_composes():
    case = load_case(_with(ELLIPTICAL, "bearing", wear_depth=2e-5, wear_angle_deg=10.0))
    assert case.bearing.profile == Composite.of(Elliptical(0.015, 9e-5, 0.4), Worn(0.015, 9e-5, 2e-5, math.radians(10)))


def test_grooves_and_model_table():
    case = load_case(
        _with(
            _with(ELLIPTICAL, "bearing", grooves=[{"angle_deg": 90.0, "width_deg": 20.0, "pressure": 1e5}]),
            "model",
            cavitation="reynolds",
            p_in=1e5,
            p_out=1e5,
        )
    )
    (groove,) = case.bearing.grooves
    assert (groove.angle, groove.width, groove.pressure) == (math.radians(90), math.radians(20), 1e5)
    assert case.options == ModelOptions(cavitation="reynolds", p_in=1e5, p_out=1e5)


def test_examples_cover_the_paper_table():
    names = {p.name for p in EXAMPLES}
    for expected in (
        "short-bearing.toml",
        "elliptical-m0.4.toml",
        "worn-d50-g10.toml",
        "comparison-C.toml",
        "comparison-E.toml",
        "comparison-D.toml",
        "friswell-5.5.1.toml",
    ):
        assert expected in names
    # Spot checks of the transcription against docs/conventions.md's table.
    short = load_case(EXAMPLES_DIR / "short-bearing.toml")
    assert short.bearing.rotor_radius == pytest.approx(0.2)
    assert short.bearing.slenderness == pytest.approx(1 / 8)
    assert (short.load, short.fluid.viscosity, short.speed) == (50.0, 0.015, 10.472)
    worn = load_case(EXAMPLES_DIR / "worn-d50-g10.toml")
    assert worn.bearing.profile == Worn(0.015, 9e-5, 50e-6, math.radians(10))
    assert (worn.load, worn.fluid.viscosity, worn.speed) == (18.9, 0.1044, 104.72)


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.stem for p in EXAMPLES])
def test_every_example_reaches_equilibrium(path):
    """Each shipped case parses, and (on a coarse grid, for speed) its film carries its load."""
    with path.open("rb") as fh:
        data = tomllib.load(fh)
    data["grid"] = COARSE
    result = run_case(data)
    assert result["converged"], result["message"]
    w = result["load"]
    direction = np.array([math.cos(math.radians(-90.0)), math.sin(math.radians(-90.0))])
    assert np.linalg.norm(np.array(result["force"]) + w * direction) < BALANCE_TOL * w
    assert result["min_film"] > 0.0
    json.dumps(result, allow_nan=False)


def test_short_bearing_example_is_near_the_ocvirk_limit():
    result = solve_case(EXAMPLES_DIR / "short-bearing.toml").to_dict()
    reference = analytic.short_bearing_equilibrium(50.0, 0.2, 1e-4, 0.05, 0.015, 10.472)
    assert result["eccentricity_ratio"] == pytest.approx(reference["eccentricity_ratio"], rel=SHORT_EPS_TOL)
    assert result["eccentricity_ratio"] > reference["eccentricity_ratio"]
    attitude = math.degrees(reference["attitude_angle"])
    assert abs(result["attitude_angle_deg"] - attitude) < SHORT_ATTITUDE_TOL_DEG


# ---- refused cases: one test each, the message names the key ------------------------------------------


def test_unknown_top_level_key_is_refused():
    with pytest.raises(InvalidParameterError, match=r"unknown key\(s\) in case: solver"):
        load_case({**ELLIPTICAL, "solver": {}})


def test_unknown_bearing_key_is_refused():
    with pytest.raises(InvalidParameterError, match=r"unknown key\(s\) in \[bearing\]: radius"):
        load_case(_with(ELLIPTICAL, "bearing", radius=0.015))


def test_unknown_groove_key_is_refused():
    with pytest.raises(InvalidParameterError, match=r"unknown key\(s\) in grooves\[0\]: depth"):
        load_case(_with(ELLIPTICAL, "bearing", grooves=[{"angle_deg": 90, "width_deg": 20, "depth": 1}]))


def test_missing_clearance_is_refused():
    with pytest.raises(InvalidParameterError, match=r"\[bearing\] clearance is required"):
        load_case(_without(ELLIPTICAL, "bearing", "clearance"))


def test_position_and_load_together_are_refused():
    with pytest.raises(InvalidParameterError, match="exactly one of position"):
        load_case(_with(ELLIPTICAL, "operation", load=100.0))


def test_nan_clearance_in_a_case_is_refused(tmp_path):
    path = tmp_path / "nan.toml"  # TOML has a nan literal
    path.write_text(
        "[bearing]\nstator_radius = 0.015\nclearance = nan\nlength = 0.02\n"
        "[fluid]\nviscosity = 0.05\n[operation]\nspeed = 100.0\nload = 10.0\n"
    )
    with pytest.raises(InvalidParameterError, match="clearance must be a finite number; got nan"):
        load_case(path)


def test_negative_speed_is_refused():
    with pytest.raises(InvalidParameterError, match=r"speed must be in \(0, inf\) rad/s"):
        load_case(_with(ELLIPTICAL, "operation", speed=-10.0))


def test_end_pressure_below_cavitation_pressure_is_refused():
    with pytest.raises(InvalidParameterError, match="p_in and p_out must be >= p_cav"):
        load_case(_with(ELLIPTICAL, "model", p_in=-1e5))


def test_too_coarse_case_grid_is_refused():
    with pytest.raises(InvalidParameterError, match=r"n_theta must be an integer in \[16, inf\]; got 8"):
        load_case(_with(ELLIPTICAL, "grid", n_theta=8))


def test_missing_case_file_is_refused(tmp_path):
    with pytest.raises(InvalidParameterError, match="case file must exist"):
        load_case(tmp_path / "absent.toml")


def test_invalid_toml_is_refused(tmp_path):
    path = tmp_path / "broken.toml"
    path.write_text("[bearing\n")
    with pytest.raises(InvalidParameterError, match="is not valid TOML"):
        load_case(path)
