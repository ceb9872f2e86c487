"""The main job's report: units in every table, the compact UQ table, a sentence per probability, paths
relative to the report folder."""

from __future__ import annotations

import pandas as pd
import pytest

from hydrobearing.commands.report import probability_sentence, surrogate_table, uq_table
from hydrobearing.plots.units import display, label, to_display


def test_display_units_convert_si_to_engineering_units():
    assert to_display("kxx", 2.5e6) == pytest.approx(2.5)  # MN/m
    assert to_display("cyy", 4.1e4) == pytest.approx(41.0)  # kN·s/m
    assert to_display("min_film", 2e-5) == pytest.approx(20.0)  # µm
    assert to_display("max_pressure", 4.8e5) == pytest.approx(0.48)  # MPa
    assert to_display("side_flow", 1e-6) == pytest.approx(0.06)  # l/min
    assert label("kxy") == "stiffness $K_{xy}$ (MN/m)" and label("eccentricity_ratio") == "eccentricity ratio ε"
    assert label("kxy_bar") == r"stiffness K F / W $\bar{K}_{xy}$" and label("attitude_angle_deg").endswith("(°)")
    assert display("not_a_column").label == "not_a_column"


def _scores():
    return pd.DataFrame(
        {
            "r2": [0.999, 0.998],
            "nrmse": [0.01, 0.02],
            "max_error": [0.05, 0.1],
            "rmse": [2e5, 1.5e-6],
            "max_abs_error": [1e6, 5e-6],
            "range": [2e7, 8e-5],
        },
        index=["kxx", "min_film"],
    )


def test_surrogate_table_has_units_and_one_error_column_of_each_kind():
    text = "\n".join(surrogate_table(_scores()))
    assert "| K_xx (MN/m) | 0.99900 | 0.2 MN/m | 1 MN/m | 1.00 % |" in text
    assert "| h_min (µm) | 0.99800 | 1.5 µm | 5 µm | 2.00 % |" in text
    assert "max_abs_error" not in text and "max_error" not in text


def test_uq_table_is_compact_with_units_and_the_surrogate_error():
    stats = pd.DataFrame(
        [
            {
                "name": "kxx",
                "mean": 3e6,
                "mean_ci_low": 2.99e6,
                "mean_ci_high": 3.01e6,
                "std": 4e5,
                "q05": 2.4e6,
                "q95": 3.7e6,
            }
        ]
    )
    lines = uq_table(stats, {"kxx": 2e5})
    assert lines[0] == "| output | mean ± 95 % CI | std | 5 % quantile | 95 % quantile | surrogate test RMSE |"
    assert lines[2] == "| K_xx (MN/m) | 3 ± 0.01 | 0.4 | 2.4 | 3.7 | 0.2 |"
    # A surrogate with error bars: the share of the spread its own error could explain, as a last column.
    lines = uq_table(stats.assign(surrogate_error_share=0.0125), {"kxx": 2e5})
    assert lines[0].endswith("| surrogate test RMSE | surrogate error share |")
    assert lines[2] == "| K_xx (MN/m) | 3 ± 0.01 | 0.4 | 2.4 | 3.7 | 0.2 | 0.013 |"


@pytest.mark.parametrize(
    ("name", "words"),
    [
        ("min_film_below", ("P(h_min < 20 µm)", "contact")),
        ("kxx_minus_kxy_negative", ("P(K_xx − K_xy < 0)", "indicator only")),
        ("whirl_unstable", ("P(whirl unstable)", "Lund", "stability verdict")),
    ],
)
def test_each_probability_says_what_it_means(name, words):
    row = {
        "name": name,
        "probability": 0.0,
        "ci_low": 0.0,
        "ci_high": 0.0058,
        "count": 0,
        "n": 655,
        "confidence": 0.95,
        "description": "rotor mass per bearing (load / g) > Lund critical mass",
    }
    sentence = probability_sentence(row, 20e-6)
    for word in words:
        assert word in sentence
    assert "0 of 655 samples" in sentence and "0 … 0.0058" in sentence
