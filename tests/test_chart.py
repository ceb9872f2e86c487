"""Design charts against the Sommerfeld number: the load inversion, the short-bearing (Ocvirk) limit, failed
points, the surrogate adapter's conversions and band, and the command's files."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from hydrobearing.commands.chart import STD_BAND_FACTOR, surrogate_chart
from hydrobearing.commands.cli import main
from hydrobearing.dynamics import analytic
from hydrobearing.errors import InvalidParameterError
from hydrobearing.plots.chart import CHART_FIGURES
from hydrobearing.studies.chart import design_chart, parse_sommerfeld_range

#: The chart sets W from S and the solver reports S from W: the two agree to rounding.
INVERSION_TOL = 1e-12
#: ε against Ocvirk at L/D = 1/16 on the coarse test grid: measured 0.24–0.30 %, the finite L/D and the grid.
OCVIRK_EPS_TOL = 0.01
#: φ against Ocvirk on the same grid: measured 0.8–2.7 %, the coarse θ grid (it falls to 0.01 % at 256 × 32,
#: tests/test_equilibrium.py::test_ocvirk_limit_equilibrium).
OCVIRK_PHI_TOL = 0.04
#: Conversions of a surrogate's dimensional outputs to the chart's groups are exact up to rounding.
CONVERSION_TOL = 1e-12

RADIUS, CLEARANCE, VISCOSITY, SPEED = 0.05, 1e-4, 0.1, 1500 * math.pi / 30
LENGTH = (1 / 16) * 2 * (RADIUS - CLEARANCE)


def short_case(tmp_path: Path | None = None) -> dict:
    """Friswell's bearing shortened to L/D = 1/16, thin-film model: close to the Ocvirk limit."""
    return {
        "name": "short test bearing",
        "bearing": {"geometry": "cylindrical", "stator_radius": RADIUS, "clearance": CLEARANCE, "length": LENGTH},
        "fluid": {"viscosity": VISCOSITY},
        "operation": {"speed": SPEED, "load": 10.0},
        "grid": {"n_theta": 96, "n_z": 12},
        "model": {"film": "classical", "cavitation": "gumbel"},
    }


def _toml(data: dict) -> str:
    lines = [f'name = "{data["name"]}"']
    for table in ("bearing", "fluid", "operation", "grid", "model"):
        lines.append(f"[{table}]")
        for k, v in data[table].items():
            lines.append(f'{k} = "{v}"' if isinstance(v, str) else f"{k} = {v!r}")
    return "\n".join(lines) + "\n"


def test_sommerfeld_range_is_log_spaced_and_checked():
    s = parse_sommerfeld_range("0.01:10:4")
    assert s == pytest.approx([0.01, 0.1, 1.0, 10.0], rel=1e-12)
    for bad, message in (("0.01:10", "START:STOP:COUNT"), ("0:10:4", "0 < START < STOP"), ("1:10:1", "≥ 2")):
        with pytest.raises(InvalidParameterError, match=message):
            parse_sommerfeld_range(bad)


@pytest.fixture(scope="module")
def chart():
    # S = 0.155 puts this bearing at Friswell's ε ≈ 0.27; 0.05 and 0.6 load it more and less.
    return design_chart(short_case(), [0.05, 0.155, 0.6])


def test_chart_runs_at_the_requested_sommerfeld_numbers(chart):
    assert chart["sommerfeld"] == pytest.approx([0.05, 0.155, 0.6], rel=INVERSION_TOL)
    assert all(m == "" for m in chart.message)


def test_chart_tends_to_the_short_bearing_closed_form(chart):
    for i in range(len(chart)):
        ref = analytic.short_bearing_equilibrium(
            chart["load"][i], RADIUS - CLEARANCE, CLEARANCE, LENGTH, VISCOSITY, SPEED
        )
        assert chart["eccentricity_ratio"][i] == pytest.approx(ref["eccentricity_ratio"], rel=OCVIRK_EPS_TOL)
        phi = math.radians(chart["attitude_angle_deg"][i])
        assert phi == pytest.approx(ref["attitude_angle"], rel=OCVIRK_PHI_TOL)
    # Heavier load (smaller S) sits further from the centre.
    assert np.all(np.diff(chart["eccentricity_ratio"]) < 0)


def test_chart_groups_follow_their_definitions(chart):
    w = chart["load"]
    assert chart["kxy_bar"] == pytest.approx(chart["kxy"] * CLEARANCE / w, rel=CONVERSION_TOL)
    assert chart["cyy_bar"] == pytest.approx(chart["cyy"] * CLEARANCE * SPEED / w, rel=CONVERSION_TOL)
    assert chart["min_film_bar"] == pytest.approx(chart["min_film"] / CLEARANCE, rel=CONVERSION_TOL)
    assert chart["friction_group"] == pytest.approx(chart["friction_torque"] / (w * CLEARANCE), rel=CONVERSION_TOL)


def test_a_point_the_film_cannot_carry_is_a_nan_row_with_its_reason():
    table = design_chart(short_case(), [1e-7, 0.155])
    assert math.isnan(table["eccentricity_ratio"][0]) and table.message[0]
    assert math.isfinite(table["eccentricity_ratio"][1]) and table.message[1] == ""


class _OcvirkSurrogate:
    """A stand-in surrogate that answers with the short-bearing closed forms (dimensional, SI)."""

    input_names = ("speed", "load", "preload", "wear_depth")
    output_names = ("eccentricity_ratio", "attitude_angle_deg", "kxx", "kxy", "kyx", "kyy", "cxx", "cxy", "cyx", "cyy")

    def predict(self, frame: pd.DataFrame) -> pd.DataFrame:
        rows = []
        for speed, load in zip(frame["speed"], frame["load"], strict=True):
            ref = analytic.short_bearing_equilibrium(load, RADIUS - CLEARANCE, CLEARANCE, LENGTH, VISCOSITY, speed)
            k, c = analytic.short_bearing_coefficients(ref["eccentricity_ratio"], load, CLEARANCE, speed)
            row = {
                "eccentricity_ratio": ref["eccentricity_ratio"],
                "attitude_angle_deg": math.degrees(ref["attitude_angle"]),
            }
            row.update(dict(zip(("kxx", "kxy", "kyx", "kyy"), k.ravel(), strict=True)))
            row.update(dict(zip(("cxx", "cxy", "cyx", "cyy"), c.ravel(), strict=True)))
            rows.append(row)
        out = pd.DataFrame(rows)
        out["outside_training_box"] = False
        return out


def test_surrogate_chart_converts_to_the_groups_and_bands_with_the_test_rmse(tmp_path):
    case = tmp_path / "short.toml"
    case.write_text(_toml(short_case()))
    model_dir = tmp_path / "models" / "nn"
    model_dir.mkdir(parents=True)
    rmse = {"eccentricity_ratio": 0.01, "kxx": 2e5, "cyy": 300.0}
    pd.DataFrame({"rmse": rmse}).to_csv(tmp_path / "models" / "nn_test_metrics.csv", index_label="output")
    s = np.array([0.05, 0.155, 0.6])
    chart = surrogate_chart(case, s, _OcvirkSurrogate(), str(model_dir))
    table = chart.table
    for i, w in enumerate(table["load"]):
        ref = analytic.short_bearing_equilibrium(w, RADIUS - CLEARANCE, CLEARANCE, LENGTH, VISCOSITY, SPEED)
        k, c = analytic.short_bearing_coefficients(ref["eccentricity_ratio"], w, CLEARANCE, SPEED)
        assert table["kxy_bar"][i] == pytest.approx(k[0, 1] * CLEARANCE / w, rel=CONVERSION_TOL)
        assert table["cxx_bar"][i] == pytest.approx(c[0, 0] * CLEARANCE * SPEED / w, rel=CONVERSION_TOL)
        assert chart.band["kxx_bar"][i] == pytest.approx(rmse["kxx"] * CLEARANCE / w, rel=CONVERSION_TOL)
        assert chart.band["cyy_bar"][i] == pytest.approx(rmse["cyy"] * CLEARANCE * SPEED / w, rel=CONVERSION_TOL)
    assert chart.band["eccentricity_ratio"] == pytest.approx(np.full(3, 0.01))
    assert "test RMSE" in chart.band_label and "no uncertainty" in chart.band_label
    assert chart.outside == 0


def test_surrogate_chart_prefers_the_predictive_spread(tmp_path):
    case = tmp_path / "short.toml"
    case.write_text(_toml(short_case()))

    class WithSpread(_OcvirkSurrogate):
        def predict(self, frame):
            out = super().predict(frame)
            out["kxx_std"] = 1e5
            return out

    chart = surrogate_chart(case, np.array([0.155]), WithSpread(), str(tmp_path / "nowhere"))
    w = chart.table["load"][0]
    assert chart.band["kxx_bar"][0] == pytest.approx(STD_BAND_FACTOR * 1e5 * CLEARANCE / w, rel=CONVERSION_TOL)
    assert "predictive" in chart.band_label


def test_chart_command_writes_the_csv_and_the_figures(tmp_path, capsys):
    case = tmp_path / "short.toml"
    data = short_case()
    data["grid"] = {"n_theta": 32, "n_z": 6}  # the files, not the numbers
    case.write_text(_toml(data))
    assert main(["chart", str(case), "--out", str(tmp_path / "out"), "--sommerfeld", "0.05:1:3", "--no-progress"]) == 0
    printed = capsys.readouterr().out
    assert "chart.csv" in printed
    frame = pd.read_csv(tmp_path / "out" / "chart.csv")
    assert len(frame) == 3 and {"sommerfeld", "eccentricity_ratio", "kxx_bar", "cyy_bar", "message"} <= set(frame)
    for name in CHART_FIGURES:
        assert (tmp_path / "out" / name).stat().st_size > 10_000
