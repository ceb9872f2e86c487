"""The two-dimensional solver's answer for a bearing given by its groups: what the cheap films are tested against."""

from __future__ import annotations

import numpy as np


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
