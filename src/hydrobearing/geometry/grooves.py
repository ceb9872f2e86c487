"""Axial supply grooves: angular bands of the bore held at a supply pressure (prescribed-pressure regions)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .._checks import check_finite, check_range
from ..errors import InvalidParameterError


@dataclass(frozen=True)
class Groove:
    """An axial groove centred at ``angle`` (rad, CCW from +x), ``width`` wide (rad), fed at ``pressure`` (Pa).

    It spans the whole length between the end planes (which keep p_in / p_out).
    """

    angle: float
    width: float
    pressure: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "angle", check_finite("groove.angle", self.angle))
        object.__setattr__(
            self, "width", check_range("groove.width", self.width, 0.0, math.pi, unit="rad", closed="neither")
        )
        object.__setattr__(self, "pressure", check_finite("groove.pressure", self.pressure))

    def covers(self, theta: np.ndarray) -> np.ndarray:
        """Boolean mask of the angles ``theta`` (rad) inside the groove."""
        d = np.angle(np.exp(1j * (np.asarray(theta, float) - self.angle)))  # wrapped to (-π, π]
        return np.abs(d) <= 0.5 * self.width + 1e-12


def groove_pressure(grooves: Sequence[Groove], theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Mask (n_theta,) of the grid angles held by a groove and the pressure there (Pa, 0 elsewhere).

    Raises when a groove covers no grid node (the grid is too coarse to see it) or grooves overlap.
    """
    theta = np.asarray(theta, float)
    mask = np.zeros(theta.shape, bool)
    value = np.zeros(theta.shape)
    for k, g in enumerate(grooves):
        m = g.covers(theta)
        if not m.any():
            raise InvalidParameterError(
                f"groove {k} width must cover at least one grid node (spacing "
                f"{2 * math.pi / theta.size:.4g} rad); got {g.width!r} rad — refine n_theta or widen the groove"
            )
        if (mask & m).any():
            raise InvalidParameterError(f"grooves must not overlap; groove {k} overlaps an earlier one")
        mask |= m
        value[m] = g.pressure
    return mask, value
