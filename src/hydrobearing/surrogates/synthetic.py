"""A smooth synthetic dataset in the layout of ``hydrobearing.datasets.load``, for tests, benchmarks, demos.

The rows come from the short-bearing (Ocvirk) closed forms of docs/conventions.md, evaluated with an
*effective* clearance that preload and wear change smoothly, ``F_eff = F (1 - 0.5 m) + 0.5 d0``. This is not
a bearing model (the solver is): it is a cheap, exactly known function with the same inputs, outputs,
ranges and physical scalings (ε from the Sommerfeld number, K̄ growing like S at light load) as a
paper-comparison dataset, so the surrogates can be trained and checked without running the solver.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

# The paper's comparison bearing (docs/conventions.md, "Reference cases").
RADIUS = 0.015  # m
CLEARANCE = 9e-5  # m
LENGTH = 0.02  # m
VISCOSITY = 0.05449  # Pa·s

DEFAULT_RANGES = {
    "speed": (50.0, 550.0),  # rad/s
    "load": (10.0, 300.0),  # N
    "preload": (0.0, 0.7),  # -
    "wear_depth": (0.0, 50e-6),  # m
}

COEFFICIENTS = ("kxx", "kxy", "kyx", "kyy", "cxx", "cxy", "cyx", "cyy")


def _load_function(eps: np.ndarray) -> np.ndarray:
    # W / (μ ω R L³ / (4 c²)) as a function of ε (short bearing).
    return eps * np.sqrt(np.pi**2 * (1 - eps**2) + 16 * eps**2) / (1 - eps**2) ** 2


def short_bearing_eccentricity(load, speed, clearance, radius=RADIUS, length=LENGTH, viscosity=VISCOSITY):
    """Eccentricity ratio of the short bearing carrying ``load`` (N) at ``speed`` (rad/s); vectorized.

    Bisection on the monotone load function (60 halvings: machine precision on (0, 1)).
    """
    target = np.asarray(load) / (viscosity * np.asarray(speed) * radius * length**3 / (4 * clearance**2))
    low = np.zeros_like(target, dtype=float)
    high = np.ones_like(target, dtype=float)
    for _ in range(60):
        mid = 0.5 * (low + high)
        above = _load_function(mid) > target
        high = np.where(above, mid, high)
        low = np.where(above, low, mid)
    return 0.5 * (low + high)


def short_bearing_coefficients(eps, load, clearance, speed):
    """The eight short-bearing coefficients (N/m, N·s/m) of docs/conventions.md, as a dict of arrays."""
    eps = np.asarray(eps, dtype=float)
    s = np.sqrt(1 - eps**2)
    h0 = 1 / (np.pi**2 * (1 - eps**2) + 16 * eps**2) ** 1.5
    a = load / clearance
    b = load / (clearance * speed)
    pi2 = np.pi**2
    return {
        "kxx": 4 * a * h0 * (pi2 * (2 - eps**2) + 16 * eps**2),
        "kxy": np.pi * a * h0 * (pi2 * (1 - eps**2) ** 2 - 16 * eps**4) / (eps * s),
        "kyx": -np.pi * a * h0 * (pi2 * (1 - eps**2) * (1 + 2 * eps**2) + 32 * eps**2 * (1 + eps**2)) / (eps * s),
        "kyy": 4 * a * h0 * (pi2 * (1 + 2 * eps**2) + 32 * eps**2 * (1 + eps**2) / (1 - eps**2)),
        "cxx": 2 * np.pi * b * h0 * s * (pi2 * (1 + 2 * eps**2) - 16 * eps**2) / eps,
        "cxy": -8 * b * h0 * (pi2 * (1 + 2 * eps**2) - 16 * eps**2),
        "cyx": -8 * b * h0 * (pi2 * (1 + 2 * eps**2) - 16 * eps**2),
        "cyy": 2 * np.pi * b * h0 * (pi2 * (1 - eps**2) ** 2 + 48 * eps**2) / (eps * s),
    }


def synthetic_outputs(inputs: pd.DataFrame, clearance: float = CLEARANCE) -> pd.DataFrame:
    """Outputs (dimensional and dimensionless) of the synthetic bearing at ``inputs`` (speed, load, ...)."""
    speed = inputs["speed"].to_numpy(float)
    load = inputs["load"].to_numpy(float)
    preload = inputs["preload"].to_numpy(float) if "preload" in inputs else np.zeros_like(speed)
    wear = inputs["wear_depth"].to_numpy(float) if "wear_depth" in inputs else np.zeros_like(speed)
    effective = clearance * (1 - 0.5 * preload) + 0.5 * wear
    eps = short_bearing_eccentricity(load, speed, effective)
    coefficients = short_bearing_coefficients(eps, load, effective, speed)
    out = pd.DataFrame(index=inputs.index)
    out["eccentricity_ratio"] = eps * effective / clearance
    out["attitude_angle_deg"] = np.degrees(np.arctan2(np.pi * np.sqrt(1 - eps**2), 4 * eps))
    for name, value in coefficients.items():
        out[name] = value
    for name in COEFFICIENTS:
        scale = clearance / load if name.startswith("k") else clearance * speed / load
        out[f"{name}_bar"] = out[name] * scale
    out["min_film"] = effective * (1 - eps)
    out["sommerfeld"] = VISCOSITY * speed * LENGTH * RADIUS**3 / (np.pi * load * clearance**2)
    return out


def synthetic_frame(n: int, seed: int = 0, ranges: dict | None = None, n_failed: int = 0) -> pd.DataFrame:
    """A dataset frame of ``n`` Latin-hypercube rows (plus ``n_failed`` failed ones) in the datasets layout.

    ``df.attrs["metadata"]`` carries a spec with the base case clearance, like a real dataset.
    """
    from scipy.stats import qmc

    ranges = dict(DEFAULT_RANGES if ranges is None else ranges)
    names = list(ranges)
    unit = qmc.LatinHypercube(d=len(names), seed=seed).random(n + n_failed)
    low = np.array([ranges[k][0] for k in names])
    high = np.array([ranges[k][1] for k in names])
    inputs = pd.DataFrame(low + unit * (high - low), columns=names)
    outputs = synthetic_outputs(inputs)
    frame = pd.concat([inputs, outputs], axis=1)
    frame.insert(0, "sample_id", np.arange(len(frame)))
    frame["status"] = "ok"
    frame["reason"] = ""
    if n_failed:
        failed = frame.index[-n_failed:]
        frame.loc[failed, "status"] = "failed"
        frame.loc[failed, "reason"] = "LoadCapacityError: synthetic failure"
        frame.loc[failed, list(outputs.columns)] = np.nan
    frame.attrs["metadata"] = {
        "spec": {
            "name": "synthetic-short-bearing",
            "base": {
                "bearing": {"radius": RADIUS, "clearance": CLEARANCE, "length": LENGTH},
                "fluid": {"viscosity": VISCOSITY},
            },
            "inputs": {k: list(v) for k, v in ranges.items()},
            "samples": n + n_failed,
            "seed": seed,
        },
        "spec_hash": f"synthetic-{n}-{seed}",
    }
    return frame
