"""``hydrobearing rotor ROTOR.toml [--json] [--plot DIR]``: strict JSON with the issue's keys, figures,
one-line errors, and the shipped example rotor."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("ross", reason="ross-rotordynamics (the 'rotor' extra) is not installed")

from hydrobearing.commands.cli import main
from hydrobearing.dynamics.stability import GRAVITY
from hydrobearing.rotor import load_rotor, rotor_mass, weight_share

EXAMPLES = Path(__file__).resolve().parents[1] / "src" / "hydrobearing" / "examples"

ROTOR = """
name = "fixed"
[shaft]
material = { density = 7850.0, youngs_modulus = 2.05e11, poisson_ratio = 0.29 }
elements = [{ length = 0.15, outer_diameter = 0.04 }, { length = 0.15, outer_diameter = 0.04 },
            { length = 0.15, outer_diameter = 0.04 }, { length = 0.15, outer_diameter = 0.04 }]
[[disks]]
node = 2
mass = 20.0
polar_inertia = 0.2
diametral_inertia = 0.1
[[bearings]]
node = 0
kxx = 2e7
kyy = 3e7
kxy = 4e6
kyx = -4e6
cxx = 2e3
cyy = 2e3
[[bearings]]
node = 4
kxx = 2e7
kyy = 3e7
kxy = 4e6
kyx = -4e6
cxx = 2e3
cyy = 2e3
[analysis]
speeds = "100:1500:15"
modes = 4
running_speed = 800.0
"""


@pytest.fixture
def rotor_file(tmp_path):
    path = tmp_path / "rotor.toml"
    path.write_text(ROTOR)
    return path


def test_json_has_the_issue_keys(rotor_file, capsys):
    assert main(["rotor", str(rotor_file), "--json"]) == 0
    out = capsys.readouterr().out
    d = json.loads(out, parse_constant=lambda c: pytest.fail(f"non-strict JSON constant {c}"))
    for key in (
        "speeds",
        "natural_frequencies",
        "log_decrements",
        "whirl",
        "critical_speeds",
        "stability_threshold_speed",
        "bearings",
    ):
        assert key in d
    n = len(d["speeds"])
    assert np.shape(d["natural_frequencies"]) == (n, 4) and np.shape(d["log_decrements"]) == (n, 4)
    assert {w for row in d["whirl"] for w in row} <= {"forward", "backward", "mixed"}
    b = d["bearings"][0]
    assert b["node"] == 0 and b["load"] is None and len(b["kxx"]) == n and b["kxy"][0] == 4e6
    # Weight share: symmetric rotor, half the weight on each support.
    assert b["weight_share"] == pytest.approx(d["rotor_mass"] * GRAVITY / 2, rel=1e-9)
    # Every critical speed is where a forward mode meets the 1× line.
    for c, j in zip(d["critical_speeds"], d["critical_speed_modes"], strict=True):
        wd = np.interp(c, d["speeds"], np.asarray(d["natural_frequencies"])[:, j])
        assert abs(wd - c) / c < 0.02
    # API 684: the amplification factor π/δ at each crossing; the margin applies from AF 2.5 on.
    assert d["critical_speeds"]
    for ld, af, applies in zip(
        d["critical_speed_log_decrements"],
        d["critical_speed_amplification_factors"],
        d["api684_margin_applies"],
        strict=True,
    ):
        assert af == pytest.approx(math.pi / ld, rel=1e-12) and applies == (af >= 2.5)
    near = [
        m < d["api684_margin"] for m, a in zip(d["separation_margins"], d["api684_margin_applies"], strict=True) if a
    ]
    assert d["critical_within_api684_margin"] == any(near)


def test_plot_writes_three_figures(rotor_file, tmp_path, capsys):
    assert main(["rotor", str(rotor_file), "--plot", str(tmp_path / "fig")]) == 0
    out = capsys.readouterr().out
    assert "running speed 800 rad/s" in out and "stability:" in out
    for name in ("campbell.png", "mode_shapes.png", "coefficients.png"):
        assert (tmp_path / "fig" / name).stat().st_size > 10_000


def test_bad_input_is_one_line_and_exit_2(rotor_file, capsys):
    rotor_file.write_text(ROTOR.replace("modes = 4", "modes = 0"))
    assert main(["rotor", str(rotor_file), "--json"]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.strip() == "error: analysis.modes must be an integer in [1, 40]; got 0"


def test_example_rotor_weight_share_and_case_load(tmp_path):
    spec = load_rotor(EXAMPLES / "rig-rotor.toml")
    shares = weight_share(spec)
    assert shares == pytest.approx([rotor_mass(spec) * GRAVITY / 2] * 2, rel=1e-9)
    shaft = 7850.0 * math.pi / 4 * 0.03**2 * 0.6
    assert rotor_mass(spec) == pytest.approx(shaft + 14.8, rel=1e-12)


def test_case_with_a_load_is_used_and_the_difference_reported(tmp_path, capsys):
    case = (EXAMPLES / "rig-bearing.toml").read_text().replace("speed = 261.8", "speed = 261.8\nload = 100.0")
    case = case.replace('cavitation = "gumbel"', 'cavitation = "gumbel"\n[grid]\nn_theta = 32\nn_z = 8')
    (tmp_path / "b.toml").write_text(case)
    rotor = (EXAMPLES / "rig-rotor.toml").read_text().replace("rig-bearing.toml", "b.toml")
    rotor = rotor.replace('speeds = "60:600:19"', "speeds = [200.0, 261.8, 300.0]").replace("modes = 4", "modes = 2")
    (tmp_path / "r.toml").write_text(rotor)
    assert main(["rotor", str(tmp_path / "r.toml"), "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    b = d["bearings"][0]
    assert b["load"] == 100.0 and b["load_given"] and b["source"] == "solver"
    assert b["load_minus_weight_share"] == pytest.approx(100.0 - b["weight_share"], rel=1e-12)
    assert any("gives load 100 N" in note for note in d["notes"])
    assert all(0 < e < 1 for e in b["eccentricity_ratio"])


def test_case_with_a_position_is_refused(tmp_path, capsys):
    case = (
        (EXAMPLES / "rig-bearing.toml").read_text().replace("speed = 261.8", "speed = 261.8\nposition = [0.0, -1e-5]")
    )
    (tmp_path / "b.toml").write_text(case)
    rotor = (EXAMPLES / "rig-rotor.toml").read_text().replace("rig-bearing.toml", "b.toml")
    (tmp_path / "r.toml").write_text(rotor)
    assert main(["rotor", str(tmp_path / "r.toml")]) == 2
    assert "gives [operation] position" in capsys.readouterr().err


def test_modal_analysis_is_rosss_run_modal(rotor_file):
    """Same-code guard: the fast eigen path gives ROSS's own run_modal frequencies, log decrements, whirl."""
    from hydrobearing.rotor.bearings import fixed_coefficients
    from hydrobearing.rotor.modal import LATERAL, WHIRL_NAMES, _lateral_share, modes_at
    from hydrobearing.rotor.model import build_rotor

    spec = load_rotor(rotor_file)
    tables = [fixed_coefficients(b.stiffness, b.damping, spec.analysis.speeds) for b in spec.bearings]
    rotor = build_rotor(spec, tables)
    mine = modes_at(rotor, 800.0, 4)
    modal = rotor.run_modal(800.0, num_modes=2 * rotor.ndof, sparse=False)
    ross = [
        i
        for i, s in enumerate(modal.shapes)
        if s.mode_type == LATERAL and modal.wd[i] > 0 and _lateral_share(modal.evectors[: rotor.ndof, i], 6) > 0.9
    ][:4]
    np.testing.assert_allclose(mine.damped, modal.wd[ross], rtol=1e-9)
    np.testing.assert_allclose(mine.log_decrement, modal.log_dec[ross], rtol=1e-7, atol=1e-9)
    assert list(mine.whirl) == [WHIRL_NAMES[modal.shapes[i].whirl] for i in ross]
    assert {"forward", "backward"} <= set(mine.whirl)
