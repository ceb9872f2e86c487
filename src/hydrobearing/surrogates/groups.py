"""Dimensionless groups of the general surrogate: dimensional query ↔ features, solver outputs ↔ targets.

By similarity (docs/conventions.md, "Dimensionless groups") ε, φ, K̄ = K F / W, C̄ = C F ω / W and h_min / F
depend only on the Sommerfeld number S = μ ω L R_o³ / (π W F²), L/D, the preload m, d0/F and γ, and, for the
curved film, weakly on F/R_o. The surrogate learns them over these **features**:

=====================  =======================  ===========================================
feature                from the query            why this form
=====================  =======================  ===========================================
``log_sommerfeld``     ln S                      S spans two decades; ε, K̄, C̄ are smooth in ln S
``length_to_diameter`` L / (2 R_o)
``log_clearance_ratio`` ln(F / R_o)              the curvature effect is O(F/R); F/R spans a factor 5
``preload``            m
``wear_ratio``         d0 / F
``wear_angle_deg``     γ, degrees
=====================  =======================  ===========================================

and the **targets** are chosen to stay O(1) over the whole box. K̄ grows like 1/ε at light load and by
orders of magnitude near contact, so a matrix is learned as its size and its shape:

- ``log_k_norm`` = ln ‖K̄‖_F and ``k_shape_ij`` = K̄_ij / ‖K̄‖_F (each in [−1, 1]); the same for C̄.
  The accuracy goal is each term's error against the matrix's largest entry, which is ≥ ‖K‖_F / 2, so an error
  δ on a shape term costs at most 2δ of the goal and an error δ on the log norm costs δ.
- ``eccentricity_ratio``, ``attitude_angle_deg`` and ``min_film_ratio`` = h_min / F as they are.

R_o is the stator (bore) radius, F the radial (for the elliptical bore the lobe) clearance, L the length,
μ the viscosity, ω the speed, W the load. SI units; angles in degrees where the name says ``_deg``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
import pandas as pd

from ..errors import InvalidParameterError
from ..names import DAMPING, INPUTS, MATRIX_INDEX, STIFFNESS
from ..names import OUTPUTS as OUTPUT_NAMES

#: Dimensional query columns (SI; the wear angle in degrees), in the order of the CLI flags.
QUERY_COLUMNS = (
    "stator_radius",
    "clearance",
    "length",
    "viscosity",
    "speed",
    "load",
    "preload",
    "wear_depth",
    "wear_angle_deg",
)
QUERY_UNITS = {name: INPUTS[name].unit or "-" for name in QUERY_COLUMNS}
FEATURES = (
    "log_sommerfeld",
    "length_to_diameter",
    "log_clearance_ratio",
    "preload",
    "wear_ratio",
    "wear_angle_deg",
)
#: The groups a user reads (the domain is stated in them; names.GROUPS has the formulas).
GROUPS = ("sommerfeld", "length_to_diameter", "clearance_ratio", "preload", "wear_ratio", "wear_angle_deg")
_IJ = MATRIX_INDEX
#: Dimensional outputs of a prediction (ε -, φ deg, K N/m, C N·s/m, h_min m).
OUTPUTS = ("eccentricity_ratio", "attitude_angle_deg", *STIFFNESS, *DAMPING, "min_film")
OUTPUT_UNITS = {name: OUTPUT_NAMES[name].unit or "-" for name in OUTPUTS}
TARGETS = (
    "eccentricity_ratio",
    "attitude_angle_deg",
    "log_k_norm",
    *(f"k_shape_{ij}" for ij in _IJ),
    "log_c_norm",
    *(f"c_shape_{ij}" for ij in _IJ),
    "min_film_ratio",
)


def sommerfeld(query: Mapping[str, np.ndarray]) -> np.ndarray:
    """S = μ ω L R_o³ / (π W F²) of each row (docs/conventions.md)."""
    q = {k: np.asarray(query[k], dtype=float) for k in ("viscosity", "speed", "length", "stator_radius")}
    load = np.asarray(query["load"], dtype=float)
    clearance = np.asarray(query["clearance"], dtype=float)
    return q["viscosity"] * q["speed"] * q["length"] * q["stator_radius"] ** 3 / (math.pi * load * clearance**2)


def groups(query: Mapping[str, np.ndarray]) -> pd.DataFrame:
    """The dimensionless groups of dimensional queries (columns :data:`GROUPS`)."""
    radius = np.asarray(query["stator_radius"], dtype=float)
    clearance = np.asarray(query["clearance"], dtype=float)
    return pd.DataFrame(
        {
            "sommerfeld": sommerfeld(query),
            "length_to_diameter": np.asarray(query["length"], dtype=float) / (2.0 * radius),
            "clearance_ratio": clearance / radius,
            "preload": np.asarray(query["preload"], dtype=float),
            "wear_ratio": np.asarray(query["wear_depth"], dtype=float) / clearance,
            "wear_angle_deg": np.asarray(query["wear_angle_deg"], dtype=float),
        }
    )


def features(query: Mapping[str, np.ndarray]) -> np.ndarray:
    """Feature matrix, shape (n, 6) in :data:`FEATURES` order, of dimensional queries (all > 0 where logged)."""
    g = groups(query)
    for name in ("sommerfeld", "clearance_ratio"):
        if np.any(~(g[name].to_numpy() > 0)):
            raise InvalidParameterError(f"{name} must be > 0 (check load, clearance, radius); got {g[name].min()!r}")
    return np.column_stack(
        [
            np.log(g["sommerfeld"].to_numpy()),
            g["length_to_diameter"].to_numpy(),
            np.log(g["clearance_ratio"].to_numpy()),
            g["preload"].to_numpy(),
            g["wear_ratio"].to_numpy(),
            g["wear_angle_deg"].to_numpy(),
        ]
    )


def targets(outputs: Mapping[str, np.ndarray], query: Mapping[str, np.ndarray]) -> np.ndarray:
    """Learned targets, shape (n, 13) in :data:`TARGETS` order, from dimensional solver outputs.

    ``outputs`` holds :data:`OUTPUTS` (K N/m, C N·s/m, h_min m); ``query`` the dimensional inputs.
    """
    load = np.asarray(query["load"], dtype=float)
    clearance = np.asarray(query["clearance"], dtype=float)
    speed = np.asarray(query["speed"], dtype=float)
    k_bar = np.column_stack([np.asarray(outputs[n], dtype=float) for n in STIFFNESS]) * (clearance / load)[:, None]
    c_bar = (
        np.column_stack([np.asarray(outputs[n], dtype=float) for n in DAMPING]) * (clearance * speed / load)[:, None]
    )
    return np.column_stack(
        [
            np.asarray(outputs["eccentricity_ratio"], dtype=float),
            np.asarray(outputs["attitude_angle_deg"], dtype=float),
            size_and_shape(k_bar),
            size_and_shape(c_bar),
            np.asarray(outputs["min_film"], dtype=float) / clearance,
        ]
    )


def size_and_shape(matrices: np.ndarray) -> np.ndarray:
    """Rows of 2 × 2 matrices (n, 4: xx, xy, yx, yy) as ln‖M‖_F and M / ‖M‖_F, shape (n, 5)."""
    norm = np.linalg.norm(matrices, axis=1)
    return np.column_stack([np.log(norm), matrices / norm[:, None]])


def outputs(learned: np.ndarray, query: Mapping[str, np.ndarray]) -> np.ndarray:
    """Dimensional outputs, shape (..., n, 11) in :data:`OUTPUTS` order, from learned targets (..., n, 13).

    Leading axes (ensemble members) broadcast; the query columns have shape (n,).
    """
    learned = np.asarray(learned, dtype=float)
    load = np.asarray(query["load"], dtype=float)
    clearance = np.asarray(query["clearance"], dtype=float)
    speed = np.asarray(query["speed"], dtype=float)
    k = np.exp(learned[..., 2:3]) * learned[..., 3:7] * (load / clearance)[:, None]
    c = np.exp(learned[..., 7:8]) * learned[..., 8:12] * (load / (clearance * speed))[:, None]
    return np.concatenate(
        [learned[..., 0:2], k, c, learned[..., 12:13] * clearance[:, None]],
        axis=-1,
    )
