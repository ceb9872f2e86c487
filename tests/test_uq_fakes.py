"""Small stand-ins for the layers below the UQ code, following their contracts exactly (no tests here).

``LinearPredictor`` is a surrogate whose outputs are affine in the inputs, so every Monte Carlo
statistic, threshold probability and Sobol index of a study with normal inputs has a closed form.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from hydrobearing.uq.spec import OUTPUTS as UQ_OUTPUTS

INPUTS = ("speed", "load", "preload", "wear_depth")
OUTPUTS = UQ_OUTPUTS  # ε, φ, the eight coefficients and h_min: what the UQ layer propagates

# y = intercept + slopes @ x, one row per output, columns in INPUTS order (SI).
INTERCEPT = np.array([0.2, 60.0, 2e7, 1e7, -3e7, 3e7, 2e5, -5e4, -5e4, 3e5, 4e-5])
SLOPES = np.array(
    [
        [1e-4, 2e-3, 0.1, 500.0],
        [-0.01, -0.05, 5.0, 1e5],
        [1e4, 2e5, 1e6, 1e11],
        [3e4, 1e5, -2e6, 5e10],
        [-1e4, -2e5, 1e6, 1e10],
        [2e4, 3e5, 2e6, 2e11],
        [-50.0, 500.0, 1e4, 1e9],
        [10.0, -100.0, 1e3, 1e8],
        [10.0, -100.0, 1e3, 1e8],
        [-80.0, 900.0, 2e4, 2e9],
        [-1e-8, -1e-7, -2e-5, -0.3],
    ]
)

BASE_CASE = {
    "bearing": {
        "type": "elliptical",
        "radius": 0.015,
        "length": 0.02,
        "clearance": 9e-5,
        "preload": 0.4,
        "wear_depth": 0.0,
        "wear_angle_deg": 10.0,
    },
    "fluid": {"viscosity": 0.05449},
    "operation": {"speed": 261.8, "load": 100.0},
}


class LinearPredictor:
    """Affine surrogate on INPUTS with a training box; ``predict`` follows hydrobearing.surrogates."""

    input_names = INPUTS
    output_names = OUTPUTS

    def __init__(self, bounds=None, slopes=SLOPES, intercept=INTERCEPT):
        self.bounds = dict(
            bounds or {"speed": (50.0, 550.0), "load": (10.0, 300.0), "preload": (0.0, 0.7), "wear_depth": (0.0, 5e-5)}
        )
        self.slopes = np.asarray(slopes, dtype=float)
        self.intercept = np.asarray(intercept, dtype=float)
        self.calls = 0

    def predict(self, inputs):
        self.calls += 1
        x = inputs[list(INPUTS)].to_numpy(dtype=float) if isinstance(inputs, pd.DataFrame) else np.asarray(inputs)
        y = self.intercept + x @ self.slopes.T
        out = pd.DataFrame(y, columns=list(OUTPUTS))
        low = np.array([self.bounds[n][0] for n in INPUTS])
        high = np.array([self.bounds[n][1] for n in INPUTS])
        out["outside_training_box"] = ~np.all((x >= low) & (x <= high), axis=1)
        return out


def linear_output_moments(means: dict, stds: dict) -> tuple[np.ndarray, np.ndarray]:
    """Exact mean and std of every LinearPredictor output for independent inputs (fixed: std 0)."""
    mu = np.array([means[n] for n in INPUTS])
    sd = np.array([stds.get(n, 0.0) for n in INPUTS])
    mean = INTERCEPT + SLOPES @ mu
    std = np.sqrt((SLOPES**2) @ (sd**2))
    return mean, std
