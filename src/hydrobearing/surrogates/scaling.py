"""Input scaling, output standardization and the dimensionless form of the learned outputs.

Dimensionless groups (docs/conventions.md): K̄ = K F / W, C̄ = C F ω / W, with F the clearance (m), W the load (N)
and ω the speed (rad/s); the minimum film is learned as h_min / F. The eccentricity ratio and the attitude
angle are dimensionless already.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import ArtifactError, InvalidParameterError
from ..names import COEFFICIENTS, DAMPING, STIFFNESS

DEFAULT_OUTPUTS = ("eccentricity_ratio", "attitude_angle_deg", *COEFFICIENTS)
INPUTS = ("speed", "load", "preload", "wear_depth", "wear_angle_deg", "viscosity", "clearance")
REQUIRED_INPUTS = ("speed", "load")


def learned_name(output: str, dimensionless: bool) -> str:
    """Name of the target the surrogate learns for ``output`` (``kxx`` → ``kxx_bar`` when dimensionless)."""
    if dimensionless and (output in COEFFICIENTS or output == "min_film"):
        return f"{output}_bar"
    return output


def _factor(output: str, speed: np.ndarray, load: np.ndarray, clearance: np.ndarray) -> np.ndarray | None:
    """Dimensional / dimensionless ratio of ``output``, or None when it has no dimensionless form."""
    if output in STIFFNESS:
        return load / clearance
    if output in DAMPING:
        return load / (clearance * speed)
    if output == "min_film":
        return clearance
    return None


def to_learned(
    outputs: Mapping[str, np.ndarray],
    speed: np.ndarray,
    load: np.ndarray,
    clearance: np.ndarray,
    dimensionless: bool,
) -> dict[str, np.ndarray]:
    """Dimensional outputs → learned targets (keyed by :func:`learned_name`)."""
    result = {}
    for name, value in outputs.items():
        factor = _factor(name, speed, load, clearance) if dimensionless else None
        result[learned_name(name, dimensionless)] = value if factor is None else value / factor
    return result


def to_dimensional(
    learned: np.ndarray,
    output_names: Sequence[str],
    speed: np.ndarray,
    load: np.ndarray,
    clearance: np.ndarray,
    dimensionless: bool,
    copy: bool = True,
) -> np.ndarray:
    """Learned targets, shape (n, n_outputs) in ``output_names`` order → dimensional outputs, same shape.

    ``copy=False`` scales ``learned`` in place (a float64 array the caller owns).
    """
    result = np.array(learned, dtype=float, copy=True) if copy else learned
    if not dimensionless:
        return result
    # One factor per group (stiffness, damping, film), applied to its columns together.
    groups: dict[str, list[int]] = {}
    for j, name in enumerate(output_names):
        key = "k" if name in STIFFNESS else "c" if name in DAMPING else name
        if _factor(name, speed[:1], load[:1], clearance[:1]) is not None:
            groups.setdefault(key, []).append(j)
    for columns in groups.values():
        factor = _factor(output_names[columns[0]], speed, load, clearance)
        if columns == list(range(columns[0], columns[-1] + 1)):
            result[:, columns[0] : columns[-1] + 1] *= factor[:, None]  # a view: no temporary copy
        else:
            result[:, columns] *= factor[:, None]
    return result


@dataclass(frozen=True, eq=False)
class InputScaler:
    """Map inputs to [-1, 1] over the training box; ``log`` columns are scaled in log space.

    Attributes
    ----------
    low, high : ndarray, shape (n_inputs,)
        Training box, in the inputs' units.
    log : ndarray of bool, shape (n_inputs,)
        Columns scaled as log(x) (speed and load span decades of the Sommerfeld number).
    """

    low: np.ndarray
    high: np.ndarray
    log: np.ndarray

    @classmethod
    def fit(cls, X: np.ndarray, log: Sequence[bool]) -> InputScaler:
        X = np.asarray(X, dtype=float)
        log = np.asarray(log, dtype=bool)
        low, high = X.min(axis=0), X.max(axis=0)
        if np.any(log & (low <= 0)):
            bad = np.flatnonzero(log & (low <= 0))
            raise InvalidParameterError(
                f"log-scaled input column(s) {bad.tolist()} must be > 0 over the training data; "
                f"got minimum {low[bad].tolist()}"
            )
        return cls(low=low, high=high, log=log)

    def _span(self) -> tuple[np.ndarray, np.ndarray]:
        low = np.where(self.log, np.log(np.where(self.log, self.low, 1.0)), self.low)
        high = np.where(self.log, np.log(np.where(self.log, self.high, 1.0)), self.high)
        # A constant column (range zero) maps to 0 rather than dividing by zero.
        width = np.where(high > low, high - low, 1.0)
        return low, width

    def transform(self, X: np.ndarray) -> np.ndarray:
        """Scaled inputs u in [-1, 1] inside the box (outside it, beyond)."""
        X = np.asarray(X, dtype=float)
        low, width = self._span()
        with np.errstate(divide="ignore", invalid="ignore"):
            Z = np.where(self.log, np.log(np.where(self.log, X, 1.0)), X)
        return 2.0 * (Z - low) / width - 1.0

    def outside(self, X: np.ndarray) -> np.ndarray:
        """Bool per row: some input outside the training box (or not finite)."""
        X = np.asarray(X, dtype=float)
        inside = (X >= self.low) & (X <= self.high)
        return ~np.all(inside, axis=1)

    def to_dict(self) -> dict[str, Any]:
        return {"low": self.low.tolist(), "high": self.high.tolist(), "log": self.log.tolist()}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], n_inputs: int) -> InputScaler:
        try:
            low = np.asarray(data["low"], dtype=float)
            high = np.asarray(data["high"], dtype=float)
            log = np.asarray(data["log"], dtype=bool)
        except (KeyError, TypeError, ValueError) as exc:
            raise ArtifactError(f"input scaler is malformed: {exc}") from None
        if not (low.shape == high.shape == log.shape == (n_inputs,)):
            raise ArtifactError(f"input scaler has the wrong shape for {n_inputs} inputs")
        return cls(low=low, high=high, log=log)


@dataclass(frozen=True, eq=False)
class OutputScaler:
    """Standardize targets: z = (y - mean) / scale (scale = std, 1 for a constant target)."""

    mean: np.ndarray
    scale: np.ndarray

    @classmethod
    def fit(cls, y: np.ndarray) -> OutputScaler:
        y = np.asarray(y, dtype=float)
        std = y.std(axis=0)
        return cls(mean=y.mean(axis=0), scale=np.where(std > 0, std, 1.0))

    def transform(self, y: np.ndarray) -> np.ndarray:
        return (np.asarray(y, dtype=float) - self.mean) / self.scale

    def inverse(self, z: np.ndarray) -> np.ndarray:
        return np.asarray(z) * self.scale + self.mean

    def to_dict(self) -> dict[str, Any]:
        return {"mean": self.mean.tolist(), "scale": self.scale.tolist()}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], n_outputs: int) -> OutputScaler:
        try:
            mean = np.asarray(data["mean"], dtype=float)
            scale = np.asarray(data["scale"], dtype=float)
        except (KeyError, TypeError, ValueError) as exc:
            raise ArtifactError(f"output scaler is malformed: {exc}") from None
        if not (mean.shape == scale.shape == (n_outputs,)):
            raise ArtifactError(f"output scaler has the wrong shape for {n_outputs} outputs")
        return cls(mean=mean, scale=scale)
