"""Threshold events of a sampled study and their probabilities.

- ``min_film_below``: the minimum film thickness is below ``thresholds.min_film_limit``;
- ``kxx_minus_kxy_negative``: k_xx − k_xy < 0, the cross-coupled stiffness exceeds the direct one;
- ``whirl_unstable``: at the running speed the rotor mass per bearing exceeds the bearing's critical
  mass from Lund's stability analysis (``hydrobearing.dynamics.stability.lund_stability``): m > m_crit.

The mass per bearing is ``spec.rotor_mass_per_bearing`` or, when not given, each sample's load / g
(a rigid rotor whose weight is the bearing load).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..dynamics.stability import GRAVITY, lund_stability
from ..names import DAMPING, STIFFNESS
from .montecarlo import Probability, event_probability
from .spec import UQSpec


def stiffness_damping(outputs: pd.DataFrame) -> tuple[np.ndarray, np.ndarray]:
    """K and C as arrays shaped (n, 2, 2) from the flat ``kxx`` ... ``cyy`` columns (N/m, N·s/m)."""
    k = outputs[list(STIFFNESS)].to_numpy(dtype=float).reshape(-1, 2, 2)
    c = outputs[list(DAMPING)].to_numpy(dtype=float).reshape(-1, 2, 2)
    return k, c


def input_values(spec: UQSpec, inputs: pd.DataFrame, name: str) -> np.ndarray | None:
    """Each sample's ``name`` input: sampled, else the base case's value (None when neither)."""
    if name in inputs.columns:
        return inputs[name].to_numpy(dtype=float)
    value = spec.base_value(name)
    return None if value is None else np.full(len(inputs), value)


def rotor_mass(spec: UQSpec, inputs: pd.DataFrame) -> np.ndarray | None:
    """Rotor mass per bearing for each sample, kg: the spec's value, else load / g (None: no load)."""
    if spec.rotor_mass_per_bearing is not None:
        return np.full(len(inputs), spec.rotor_mass_per_bearing)
    load = input_values(spec, inputs, "load")
    return None if load is None else load / GRAVITY


def whirl_unstable(outputs: pd.DataFrame, speed: np.ndarray, mass: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Whirl instability at the running ``speed`` (rad/s) for ``mass`` per bearing (kg), each shaped (n,).

    Returns (unstable, decided), bool arrays shaped (n,).
    """
    k, c = stiffness_damping(outputs)
    finite = np.isfinite(k).all(axis=(1, 2)) & np.isfinite(c).all(axis=(1, 2))
    crit = np.full(len(outputs), np.nan)
    if finite.any():
        res = lund_stability(k[finite], c[finite], speed[finite])
        crit[finite] = np.asarray(res["critical_mass"], dtype=float)
    # An infinite critical mass (no whirl onset) is a decided "stable"; NaN is undecided.
    decided = finite & ~np.isnan(crit)
    with np.errstate(invalid="ignore"):
        unstable = decided & (mass > crit)
    return unstable, decided


def threshold_probabilities(
    spec: UQSpec, outputs: pd.DataFrame, inputs: pd.DataFrame, valid: np.ndarray | None = None
) -> tuple[Probability, ...]:
    """Probabilities (with Wilson intervals) of the study's threshold events over the valid samples.

    Parameters
    ----------
    outputs : DataFrame, the evaluator's outputs
    inputs : DataFrame, every input of the samples (``speed`` and ``load`` are needed for whirl)
    valid : ndarray of bool, shape (n,), samples to count (e.g. not failed)
    """
    n = len(outputs)
    valid = np.ones(n, dtype=bool) if valid is None else np.asarray(valid, dtype=bool)
    conf = spec.confidence
    probs = []
    limit = spec.thresholds.min_film_limit
    if limit is not None and "min_film" in outputs.columns:
        h = outputs["min_film"].to_numpy(dtype=float)
        decided = valid & np.isfinite(h)
        probs.append(
            event_probability(
                "min_film_below",
                h < limit,
                decided,
                description=f"min_film < {limit:g} m",
                confidence=conf,
            )
        )
    k, _ = stiffness_damping(outputs)
    diff = k[:, 0, 0] - k[:, 0, 1]
    probs.append(
        event_probability(
            "kxx_minus_kxy_negative",
            diff < 0,
            valid & np.isfinite(diff),
            description="kxx - kxy < 0",
            confidence=conf,
        )
    )
    speed = input_values(spec, inputs, "speed")
    mass = rotor_mass(spec, inputs)
    if speed is not None and mass is not None:
        unstable, decided = whirl_unstable(outputs, speed, mass)
        what = f"{spec.rotor_mass_per_bearing:g} kg" if spec.rotor_mass_per_bearing is not None else "load / g"
        probs.append(
            event_probability(
                "whirl_unstable",
                unstable,
                valid & decided,
                description=f"rotor mass per bearing ({what}) > Lund critical mass at the running speed",
                confidence=conf,
            )
        )
    return tuple(probs)
