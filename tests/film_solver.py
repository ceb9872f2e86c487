"""What the cheap films' tests share: the two-dimensional solver's answer for a bearing given by its groups
(what the films are tested against), a bore by its groups, and the goal's measure of a matrix's error."""

from __future__ import annotations

import numpy as np

from hydrobearing.dynamics import galerkin_film
from hydrobearing.surrogates.short_bearing import bore_deviation


def bore(m: float = 0.0, wear: float = 0.0, angle: float = 0.0, n: int = 1) -> np.ndarray:
    """n copies of the bore (F/R 1e-3, preload m, wear d0/F, wear angle deg) at the films' sample angles."""
    one = np.ones(n)
    return bore_deviation(1e-3 * one, m * one, wear * one, angle * one, galerkin_film.bore_angles())


def worst(a: np.ndarray, b: np.ndarray) -> float:
    """Largest term difference over the largest |entry| of b."""
    return float(np.abs(np.asarray(a) - np.asarray(b)).max() / np.abs(b).max())


def solver(ld, s, m, wear, angle, cavitation="reynolds"):
    """The 2D solver's ε, φ, K̄ and C̄ of the bearing with these groups (the datasets' rule for them), 128 × 32."""
    from hydrobearing.case import solve_case
    from hydrobearing.datasets.evaluate import case_for_sample

    base = {
        "bearing": {"geometry": "elliptical", "stator_radius": 0.05},
        "fluid": {"viscosity": 0.05},
        "operation": {"speed": 300.0},
        "grid": {"n_theta": 128, "n_z": 32},
        "model": {"film": "curved", "cavitation": cavitation},
    }
    groups = {"clearance_ratio": 1e-3, "length_to_diameter": ld, "preload": m, "wear_ratio": wear}
    case = case_for_sample(base, {**groups, "wear_angle_deg": angle, "sommerfeld_number": s})
    row = solve_case(case).to_row()
    k = np.array([row[f"k{ij}_bar"] for ij in ("xx", "xy", "yx", "yy")])
    c = np.array([row[f"c{ij}_bar"] for ij in ("xx", "xy", "yx", "yy")])
    return row["eccentricity_ratio"], row["attitude_angle_deg"], k, c
