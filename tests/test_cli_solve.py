"""``hydrobearing solve``: the summary, the JSON (exactly run_case's dict), the figures, the error exit."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from hydrobearing.case import run_case
from hydrobearing.commands.cli import main
from hydrobearing.plots import FIELD_FIGURES

CASE_AT_POSITION = """
name = "CLI test, fixed position"
[bearing]
geometry = "elliptical"
stator_radius = 0.015
clearance = 9e-5
length = 0.02
preload = 0.4
grooves = [{ angle_deg = 90.0, width_deg = 20.0, pressure = 0.0 }]
[fluid]
viscosity = 0.05449
[operation]
speed = 261.8
position = [1e-5, -3e-5]
[grid]
n_theta = 48
n_z = 12
"""

CASE_UNDER_LOAD = """
name = "CLI test, under load"
[bearing]
geometry = "cylindrical"
stator_radius = 0.05
clearance = 1e-4
length = 0.03
[fluid]
viscosity = 0.1
[operation]
speed = 157.0796
load = 525.0
[grid]
n_theta = 48
n_z = 12
"""


@pytest.fixture
def position_case(tmp_path):
    path = tmp_path / "position.toml"
    path.write_text(CASE_AT_POSITION)
    return path


@pytest.fixture
def load_case_file(tmp_path):
    path = tmp_path / "load.toml"
    path.write_text(CASE_UNDER_LOAD)
    return path


def test_summary_at_a_position(position_case, capsys):
    assert main(["solve", str(position_case)]) == 0
    out = capsys.readouterr().out
    for text in (
        "CLI test, fixed position",
        "elliptical, preload m = 0.4",
        "groove 0",
        "grid (θ × z)      48 × 12",
        "force",
        "p_max",
        "h_min",
        "friction torque",
        "power loss",
        "side flow",
    ):
        assert text in out
    assert "K (MN/m)" not in out  # no load: no coefficients
    assert "φ" not in out


def test_summary_under_a_load_has_the_state_and_coefficients(load_case_file, capsys):
    assert main(["solve", str(load_case_file)]) == 0
    out = capsys.readouterr().out
    expected = run_case(load_case_file)
    assert f"{expected['eccentricity_ratio']:.4f}" in out
    assert f"{expected['attitude_angle_deg']:.2f}°" in out
    for text in ("ε", "φ", "Sommerfeld", "K (MN/m)", "C (kN·s/m)", "K̄ = K F / W", "C̄ = C F ω / W", "stability"):
        assert text in out


@pytest.mark.parametrize("fixture", ["position_case", "load_case_file"])
def test_json_is_run_case(fixture, request, capsys):
    path = request.getfixturevalue(fixture)
    assert main(["solve", str(path), "--json"]) == 0
    printed = json.loads(capsys.readouterr().out)
    assert printed == json.loads(json.dumps(run_case(path)))
    for key in ("force", "max_pressure", "min_film", "friction_torque", "side_flow"):
        assert key in printed


def test_plot_saves_the_field_figures_and_keeps_the_json_clean(position_case, tmp_path, capsys):
    out_dir = tmp_path / "figures"
    assert main(["solve", str(position_case), "--json", "--plot", str(out_dir)]) == 0
    captured = capsys.readouterr()
    json.loads(captured.out)  # the note on the figures goes to stderr, not into the JSON
    assert "saved 5 figures" in captured.err
    for name in FIELD_FIGURES:
        assert (out_dir / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_invalid_case_exits_2_naming_the_key(tmp_path, capsys):
    path = tmp_path / "bad.toml"
    path.write_text(CASE_AT_POSITION.replace("preload = 0.4", "preload = 0.4\nradius = 0.015"))
    assert main(["solve", str(path)]) == 2
    assert "error: unknown key(s) in [bearing]: radius" in capsys.readouterr().err


def test_missing_file_exits_2(tmp_path, capsys):
    assert main(["solve", str(tmp_path / "absent.toml")]) == 2
    assert "error: case file must exist" in capsys.readouterr().err


def test_console_entry_point(position_case):
    """The installed command line end to end, in a fresh interpreter."""
    done = subprocess.run(
        [sys.executable, "-m", "hydrobearing.commands.cli", "solve", str(position_case), "--json"],
        capture_output=True,
        text=True,
        check=False,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["name"] == "CLI test, fixed position"
