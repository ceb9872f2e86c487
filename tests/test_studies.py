"""Speed sweeps, the threshold speed, the ROSS export, the sweep / paper-studies commands and the paper's
trends (section 7 of the seed paper)."""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest

from hydrobearing.case import run_case
from hydrobearing.commands import cli
from hydrobearing.dynamics.sweep_table import SweepTable
from hydrobearing.errors import InvalidParameterError
from hydrobearing.export.ross import ROSS_KEYS, ross_bearing_dict, write_ross_json
from hydrobearing.studies.sweep import (
    COMPARISON_SPEEDS,
    PRELOADS,
    WEAR_DEPTHS,
    paper_case,
    paper_studies,
    speed_sweep,
    threshold_speed,
)

#: A warm start changes the Newton path, not the answer: rows agree with cold single-case runs to the
#: equilibrium tolerance (1e-10 W residual ~ 1e-9 relative in K through the position).
WARM_START_TOL = 1e-7
#: Linear interpolation of 1 / m_crit between sweep points 100 rad/s apart: m_crit(ω) ~ ω^-2 here, so the
#: threshold is off by a few percent at most; re-solving at the returned speed must give m_crit = m ± 3 %.
THRESHOLD_TOL = 0.03
#: Coarse grid for the study tests (trends only; the figures of docs/equilibrium-coefficients.md use the default grid).
COARSE = (48, 12)

FRISWELL_TOML = """
name = "Friswell 5.5.1 on a coarse grid"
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


@pytest.fixture(scope="module")
def friswell_sweep():
    return speed_sweep(paper_case("cylindrical"), [100.0, 261.8, 500.0])


def test_sweep_rows_equal_single_runs(friswell_sweep):
    table = friswell_sweep
    assert len(table) == 3 and table.stiffness.shape == (3, 2, 2) and table.damping.shape == (3, 2, 2)
    for i, speed in enumerate(table["speed"]):
        d = run_case(paper_case("cylindrical", speed=float(speed)))
        assert table["eccentricity_ratio"][i] == pytest.approx(d["eccentricity_ratio"], rel=WARM_START_TOL)
        np.testing.assert_allclose(table.stiffness[i], d["stiffness"], rtol=WARM_START_TOL, atol=0)
        np.testing.assert_allclose(table.damping[i], d["damping"], rtol=WARM_START_TOL, atol=0)
        assert table["critical_mass"][i] == pytest.approx(d["critical_mass"], rel=WARM_START_TOL)
        assert table["kxx_minus_kxy"][i] == pytest.approx(d["kxx_minus_kxy"], rel=WARM_START_TOL)
    # The Sommerfeld number is linear in the speed; ε falls as the speed rises.
    np.testing.assert_allclose(table["sommerfeld"] / table["speed"], table["sommerfeld"][0] / table["speed"][0])
    assert np.all(np.diff(table["eccentricity_ratio"]) < 0)


def test_sweep_dimensionless_columns(friswell_sweep):
    t = friswell_sweep
    np.testing.assert_allclose(t["kxy_bar"], t["kxy"] * t.clearance / t.load, rtol=1e-14)
    np.testing.assert_allclose(t["cyx_bar"], t["cyx"] * t.clearance * t["speed"] / t.load, rtol=1e-14)


def test_sweep_csv_round_trip(friswell_sweep, tmp_path):
    path = friswell_sweep.to_csv(tmp_path / "s.csv")
    rows = list(csv.DictReader(path.open()))
    assert len(rows) == 3
    for key in ("speed", "eccentricity_ratio", "kxx", "cyy", "critical_mass"):
        np.testing.assert_allclose([float(r[key]) for r in rows], friswell_sweep[key], rtol=1e-15)
    assert rows[0]["stable"] in ("true", "false") and rows[0]["message"] == ""


def test_failed_point_is_a_nan_row_not_an_error():
    """A speed the film cannot carry the load at gives a NaN row with the reason; the others solve."""
    table = speed_sweep(paper_case("cylindrical", load=2e4), [2.0, 2000.0])
    assert "smallest film" in table.message[0] and table.message[1] == ""
    assert np.isnan(table["kxx"][0]) and not table["converged"][0] and not table["stable"][0]
    assert np.isfinite(table["kxx"][1]) and table["converged"][1]
    exported = ross_bearing_dict(table)
    assert exported["frequency"] == [2000.0]


def test_sweep_refuses_bad_input():
    with pytest.raises(InvalidParameterError, match="speeds must be in"):
        speed_sweep(paper_case("cylindrical"), [100.0, -5.0])
    with pytest.raises(InvalidParameterError, match="load"):
        speed_sweep(
            {
                "bearing": {"stator_radius": 0.015, "clearance": 9e-5, "length": 0.02},
                "fluid": {"viscosity": 0.05},
                "operation": {"speed": 100.0, "position": [1e-5, -2e-5]},
            },
            [100.0],
        )


def test_threshold_speed_interpolation_on_a_table():
    """1 / m_crit is interpolated linearly: with 1/m_crit = 0 (no whirl), 1/20, 1/5 at 100, 200, 300 rad/s and
    m = 10 kg the crossing 1/m_crit = 1/10 lies at 200 + 100 · (0.1 − 0.05) / (0.2 − 0.05) = 233.33 rad/s."""
    m_crit = np.array([np.inf, 20.0, 5.0])
    columns = {"speed": np.array([100.0, 200.0, 300.0]), "critical_mass": m_crit}
    table = SweepTable(columns, ("", "", ""), load=98.0665, clearance=1e-4, rotor_mass=10.0)
    assert threshold_speed(table) == pytest.approx(200.0 + 100.0 / 3.0, rel=1e-12)
    assert threshold_speed(table, rotor_mass=1.0) is None  # stable throughout
    assert threshold_speed(table, rotor_mass=50.0) == pytest.approx(100.0 + 100.0 * (1 / 50) / (1 / 20), rel=1e-12)


def test_threshold_speed_on_a_sweep():
    """A rotor mass picked between the critical masses at 300 and 400 rad/s: the interpolated threshold, solved
    again, has m_crit within 3 % of that mass."""
    case = paper_case("cylindrical", grid=COARSE)
    coarse = speed_sweep(case, [300.0, 400.0])
    mass = float(np.sqrt(coarse["critical_mass"][0] * coarse["critical_mass"][1]))
    table = speed_sweep(case, [200.0, 300.0, 400.0, 500.0], rotor_mass=mass)
    assert list(table["stable"]) == [True, True, False, False]
    speed = threshold_speed(table)
    assert 300.0 < speed < 400.0
    again = speed_sweep(case, [speed])
    assert again["critical_mass"][0] == pytest.approx(mass, rel=THRESHOLD_TOL)


def test_ross_layout(friswell_sweep, tmp_path):
    """ROSS BearingElement(kxx=…, …, cyy=…, frequency=…): the same eight arrays over the speeds, rad/s."""
    path = write_ross_json(friswell_sweep, tmp_path / "b.json")
    data = json.loads(path.read_text())
    assert set(ROSS_KEYS) <= set(data)
    assert data["frequency"] == pytest.approx(list(friswell_sweep["speed"]))
    for key in ROSS_KEYS[1:]:
        assert data[key] == pytest.approx(list(friswell_sweep[key]), rel=1e-15)
    assert data["units"]["frequency"] == "rad/s"


def test_sweep_command(tmp_path, capsys):
    case = tmp_path / "friswell.toml"
    case.write_text(FRISWELL_TOML)
    out = tmp_path / "out"
    assert cli.main(["sweep", str(case), "--speeds", "100:300:3", "--out", str(out)]) == 0
    names = {p.name for p in out.iterdir()}
    assert {"friswell_sweep.csv", "friswell_ross.json", "friswell_locus.png", "friswell_coefficients.png"} <= names
    assert {"friswell_eccentricity.png", "friswell_stability.png"} <= names
    assert len(json.loads((out / "friswell_ross.json").read_text())["kxx"]) == 3
    assert "speed" in capsys.readouterr().out


@pytest.mark.parametrize("bad", ["100:50:3", "1:2", "a,b", "100:300:1", "-5,10"])
def test_sweep_command_refuses_bad_speeds(tmp_path, capsys, bad):
    case = tmp_path / "friswell.toml"
    case.write_text(FRISWELL_TOML)
    assert cli.main(["sweep", str(case), f"--speeds={bad}", "--out", str(tmp_path)]) == 2
    assert "speeds must be START:STOP:COUNT" in capsys.readouterr().err


@pytest.fixture(scope="module")
def studies(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper")
    return out, paper_studies(out, grid=COARSE)


def _read(path):
    rows = list(csv.DictReader(path.open()))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0] if k not in ("message", "stable", "converged")}


def test_paper_studies_files(studies):
    out, written = studies
    for name in ("preload.csv", "wear.csv", "comparison_cylindrical.csv", "comparison_worn.csv"):
        assert (out / name).is_file() and name in written
    for name in ("preload_locus.png", "wear_coefficients.png", "comparison_stability.png", "comparison_forces.png"):
        assert (out / name).stat().st_size > 10_000
    assert len(_read(out / "preload.csv")["preload"]) == len(PRELOADS)
    assert len(_read(out / "wear.csv")["wear_depth"]) == len(WEAR_DEPTHS)
    assert len(_read(out / "comparison_elliptical.csv")["speed"]) == len(COMPARISON_SPEEDS)


def test_paper_trend_preload(studies):
    """Paper §7.2: raising the preload moves the rotor towards the centre (ε falls), first vertically (y → 0
    by m ≈ 0.3), then horizontally; k_xy overtakes k_xx from m ≈ 0.3."""
    t = _read(studies[0] / "preload.csv")
    assert np.all(np.diff(t["eccentricity_ratio"]) < 0)
    m = t["preload"]
    f = 9e-5
    assert abs(t["y"][m == 0.3][0]) < 0.05 * f < abs(t["y"][m == 0.0][0])
    assert t["x"][m == 0.8][0] < 0.25 * t["x"][m == 0.3][0]
    assert np.all(t["kxy"][m >= 0.3] > t["kxx"][m >= 0.3])


def test_paper_trend_wear(studies):
    """Paper §7.3: deeper wear moves the rotor away from the centre (ε rises), the radial force grows and
    the tangential one falls; k_yx stays negative."""
    t = _read(studies[0] / "wear.csv")
    assert np.all(np.diff(t["eccentricity_ratio"]) > 0)
    assert np.all(np.diff(-t["force_radial"]) > 0) and np.all(np.diff(t["force_tangential"]) < 0)
    assert np.all(t["kyx"] < 0)


def test_paper_trend_comparison(studies):
    """Paper §7.4: ε falls with speed for all three bores; the worn bore is the most eccentric and the
    elliptical the least; the direct damping terms stay positive."""
    t = {k: _read(studies[0] / f"comparison_{k}.csv") for k in ("cylindrical", "elliptical", "worn")}
    for table in t.values():
        assert np.all(np.diff(table["eccentricity_ratio"]) < 0)
        assert np.all(table["cxx"] > 0) and np.all(table["cyy"] > 0)
    assert np.all(t["worn"]["eccentricity_ratio"] > t["cylindrical"]["eccentricity_ratio"])
    assert np.all(t["elliptical"]["eccentricity_ratio"] < t["cylindrical"]["eccentricity_ratio"])


def test_paper_study_cases_are_the_reference_cases():
    """docs/conventions.md reference cases: the worn case uses F = 90 µm (the paper's 9 µm is a typo)."""
    case = paper_case("worn", wear_depth=50e-6)
    assert case.bearing.clearance == 9e-5 and case.bearing.stator_radius == 0.015 and case.bearing.length == 0.02
    assert math.isclose(case.bearing.profile.angle, math.radians(10.0))
