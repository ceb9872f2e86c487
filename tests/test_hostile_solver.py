"""Hostile inputs against the solver, the case reader and the command line (issue 10).

Each test is one defect class and fails on the code before the fix: a non-converged equilibrium printed
as a result, raw library errors for damaged inputs, infinities crashing ``--json``, jobs too large for
memory failing late. Coarse grids (32 × 8) keep each solve to milliseconds.
"""

from __future__ import annotations

import json
import math
import re

import pytest

from hydrobearing.case import run_case, solve_case
from hydrobearing.commands.cli import main
from hydrobearing.datasets.evaluate import evaluate_sample, solve_sample
from hydrobearing.errors import InvalidParameterError

CASE = """
[bearing]
stator_radius = 0.015
clearance = 90e-6
length = 0.02
{bearing_extra}
[fluid]
viscosity = 0.05
[operation]
speed = {speed}
load = {load}
[grid]
n_theta = {n_theta}
n_z = {n_z}
{model}
"""
#: Keys every JSON result of a converged loaded case has and a non-converged one must not.
RESULT_KEYS = ("stiffness", "damping", "critical_mass", "stable", "whirl_ratio", "sommerfeld")


def write_case(tmp_path, name="case.toml", *, speed=261.8, load=100.0, n_theta=32, n_z=8, bearing_extra="", model=""):
    path = tmp_path / name
    path.write_text(
        CASE.format(speed=speed, load=load, n_theta=n_theta, n_z=n_z, bearing_extra=bearing_extra, model=model)
    )
    return path


def solve_cli(capsys, *args):
    code = main(["solve", *map(str, args)])
    out, err = capsys.readouterr()
    return code, out, err


# -- 1: a non-converged equilibrium never looks like a result ---------------------------------------------
@pytest.mark.parametrize("load", [1e30, 1e-12])
def test_a_non_converged_equilibrium_exits_non_zero_with_no_coefficients(tmp_path, capsys, load):
    code, out, err = solve_cli(capsys, write_case(tmp_path, load=load), "--json")
    data = json.loads(out)
    assert code == 3
    assert data["converged"] is False
    assert not any(key in data for key in RESULT_KEYS)
    # What did not converge and by how much.
    assert "equilibrium not converged" in err and "|f + W| / W =" in err and "Traceback" not in err


def test_the_summary_of_a_non_converged_case_says_so_first(tmp_path, capsys):
    code, out, _ = solve_cli(capsys, write_case(tmp_path, load=1e30))
    assert code == 3
    assert out.splitlines()[0].startswith("NOT CONVERGED")
    assert "stable" not in out and "K (MN/m)" not in out


def test_a_non_converged_sample_is_a_failed_row_with_the_reason():
    case = {
        "bearing": {"stator_radius": 0.015, "clearance": 90e-6, "length": 0.02},
        "fluid": {"viscosity": 0.05},
        "operation": {"speed": 261.8, "load": 100.0},
        "grid": {"n_theta": 32, "n_z": 8},
    }
    row, field = evaluate_sample(solve_sample, case, {"load": 1e30}, False)
    assert row["status"] == "failed" and field is None
    assert row["reason"].startswith("not converged") and "|f + W| / W" in row["reason"]
    assert math.isnan(row["kxx"])


def test_a_converged_case_still_has_its_coefficients(tmp_path, capsys):
    code, out, _ = solve_cli(capsys, write_case(tmp_path), "--json")
    data = json.loads(out)
    assert code == 0 and data["converged"] is True
    assert all(key in data for key in RESULT_KEYS)


# -- 11: damaged inputs give one line naming the input ----------------------------------------------------
@pytest.mark.parametrize(
    ("extra", "match"),
    [
        ("grooves = 5", r"\[bearing\] grooves must be a list of tables"),
        (
            "grooves = [{angle_deg = 90.0, width_deg = 20.0, pressure = -1e9}]",
            r"grooves\[0\]\.pressure must be >= p_cav",
        ),
    ],
)
def test_malformed_grooves_are_refused_naming_the_key(tmp_path, capsys, extra, match):
    code, out, err = solve_cli(capsys, write_case(tmp_path, bearing_extra=extra))
    assert code == 2 and out == ""
    assert len(err.strip().splitlines()) == 1
    assert re.search(match, err)


@pytest.mark.parametrize(("speed", "load"), [(1e12, 100.0), (261.8, 1e-12)])
def test_extreme_speed_or_load_gives_a_reported_outcome_not_a_library_error(speed, load):
    case = {
        "bearing": {"stator_radius": 0.015, "clearance": 90e-6, "length": 0.02},
        "fluid": {"viscosity": 0.05},
        "operation": {"speed": speed, "load": load},
        "grid": {"n_theta": 32, "n_z": 8},
    }
    result = run_case(case)  # before the fix: ValueError "f(a) and f(b) must have different signs"
    assert isinstance(result["converged"], bool)
    if not result["converged"]:
        assert "stiffness" not in result


def test_plot_onto_a_file_is_refused_before_solving(tmp_path, capsys):
    target = tmp_path / "figures"
    target.write_text("a file, not a folder")
    code, _, err = solve_cli(capsys, write_case(tmp_path), "--plot", target)
    assert code == 2 and "--plot must name a directory" in err and "Traceback" not in err


# -- 12: stdout JSON is strict; infinities are refused -----------------------------------------------------
def test_an_overflowing_result_is_refused_not_printed(tmp_path, capsys):
    path = write_case(tmp_path, model="[model]\np_in = 1e300")
    code, out, err = solve_cli(capsys, path, "--json")
    assert code == 2 and out == ""
    assert "not finite" in err and "overflowed to infinity" in err


def test_solve_json_is_strict_json(tmp_path, capsys):
    _, out, _ = solve_cli(capsys, write_case(tmp_path), "--json")
    json.loads(out, parse_constant=lambda token: pytest.fail(f"non-strict JSON token {token}"))


# -- 9: memory estimated up front, refused with the estimate and the limit --------------------------------
def test_a_grid_too_large_for_memory_is_refused_with_estimate_and_limit(tmp_path, capsys, monkeypatch):
    from hydrobearing.runtime import memory as _memory

    monkeypatch.setenv(_memory.ENV_VAR, "1G")
    code, _, err = solve_cli(capsys, write_case(tmp_path, n_theta=4000, n_z=1000))
    assert code == 2
    assert "grid n_theta x n_z = 4000 x 1000 needs about" in err and "above the limit of 1 GiB" in err
    assert _memory.ENV_VAR in err


def test_the_memory_limit_is_user_settable(monkeypatch):
    from hydrobearing.runtime import memory as _memory

    monkeypatch.setenv(_memory.ENV_VAR, "none")
    assert _memory.memory_limit() is None
    _memory.check_grid(4000, 1000)  # no limit: accepted
    monkeypatch.setenv(_memory.ENV_VAR, "2.5G")
    assert _memory.memory_limit() == int(2.5 * 2**30)
    monkeypatch.setenv(_memory.ENV_VAR, "lots")
    with pytest.raises(InvalidParameterError, match="HYDROBEARING_MEMORY_LIMIT must be a size"):
        _memory.memory_limit()


def test_the_grid_estimate_bounds_a_measured_solve():
    # The constant is a bound, not a fit: a 64 x 16 solve with K and C runs in far less than its estimate.
    import resource

    from hydrobearing.runtime import memory as _memory

    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    solve_case(
        {
            "bearing": {"stator_radius": 0.015, "clearance": 90e-6, "length": 0.02},
            "fluid": {"viscosity": 0.05},
            "operation": {"speed": 261.8, "load": 100.0},
            "grid": {"n_theta": 64, "n_z": 16},
        }
    )
    grown = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024 - before
    assert grown <= _memory.grid_solve_bytes(64, 16)


def test_a_dataset_of_1e8_samples_is_refused_before_any_work(monkeypatch):
    from hydrobearing.datasets.spec import load_spec
    from hydrobearing.runtime import memory as _memory
    from test_datasets import spec_dict

    monkeypatch.setenv(_memory.ENV_VAR, "4G")
    with pytest.raises(InvalidParameterError, match=r"design\.samples = 100000000 needs about .* above the limit"):
        load_spec(spec_dict(samples=100_000_000), check_cases=False)


def test_a_sweep_of_1e11_speeds_is_refused_before_any_work(monkeypatch):
    from hydrobearing.commands.studies import parse_speeds
    from hydrobearing.runtime import memory as _memory

    monkeypatch.setenv(_memory.ENV_VAR, "4G")
    with pytest.raises(InvalidParameterError, match=r"--speeds count 100000000000 needs about"):
        parse_speeds("50:550:1e11")


@pytest.mark.parametrize(
    "extra",
    ["stator_radius = 1e300", "clearance = 1e-300", "length = 1e-300", "length = 1e300"],
)
def test_unrepresentable_scales_are_refused_not_raised_as_arithmetic_errors(tmp_path, capsys, extra):
    key = extra.split(" =")[0]
    text = write_case(tmp_path).read_text()
    text = re.sub(rf"^{key} = .*$", extra, text, flags=re.MULTILINE)
    path = tmp_path / "scaled.toml"
    path.write_text(text)
    code, out, err = solve_cli(capsys, path)
    assert code == 2 and out == ""
    assert "to be represented in floating point" in err and "Traceback" not in err


def test_a_case_file_of_random_bytes_is_refused_in_one_line(tmp_path, capsys):
    path = tmp_path / "binary.toml"
    path.write_bytes(bytes(range(128, 256)))
    code, _, err = solve_cli(capsys, path)
    assert code == 2 and "is not valid TOML" in err and len(err.strip().splitlines()) == 1
