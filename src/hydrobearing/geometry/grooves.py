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

    It spans the central ``axial_fraction`` of the length (1: all of it between the end planes, which keep
    p_in / p_out). A groove fed above the end pressures that runs into the end planes makes the pressure jump
    at the corners, where the axial flow is singular: its side flow grows without bound as the grid is
    refined (log-like, measured) — real grooves stop short of the ends, so use axial_fraction < 1 there.
    """

    angle: float
    width: float
    pressure: float = 0.0
    axial_fraction: float = 1.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "angle", check_finite("groove.angle", self.angle))
        object.__setattr__(
            self, "width", check_range("groove.width", self.width, 0.0, math.pi, unit="rad", closed="neither")
        )
        object.__setattr__(self, "pressure", check_finite("groove.pressure", self.pressure))
        object.__setattr__(
            self,
            "axial_fraction",
            check_range("groove.axial_fraction", self.axial_fraction, 0.0, 1.0, closed="right"),
        )

    def covers_axially(self, z: np.ndarray, length: float) -> np.ndarray:
        """Boolean mask of the axial positions ``z`` (m) inside the groove."""
        half = 0.5 * self.axial_fraction * length
        return np.abs(np.asarray(z, float) - 0.5 * length) <= half + 1e-12 * length

    def covers(self, theta: np.ndarray) -> np.ndarray:
        """Boolean mask of the angles ``theta`` (rad) inside the groove."""
        d = np.angle(np.exp(1j * (np.asarray(theta, float) - self.angle)))  # wrapped to (-π, π]
        return np.abs(d) <= 0.5 * self.width + 1e-12


def groove_pressure(
    grooves: Sequence[Groove], theta: np.ndarray, z: np.ndarray, length: float
) -> tuple[np.ndarray, np.ndarray]:
    """Mask (n_theta, n_z) of the grid nodes held by a groove and the pressure there (Pa, 0 elsewhere).

    Raises when a groove is narrower than the grid spacing (its effect would depend on the grid, not on its
    width), when it covers no interior plane, or when grooves overlap.
    """
    theta = np.asarray(theta, float)
    z = np.asarray(z, float)
    spacing = 2 * math.pi / theta.size
    mask = np.zeros((theta.size, z.size), bool)
    value = np.zeros((theta.size, z.size))
    for k, g in enumerate(grooves):
        if g.width < spacing * (1 - 1e-9):
            raise InvalidParameterError(
                f"groove {k} width must be at least the grid spacing {spacing:.4g} rad "
                f"({math.degrees(spacing):.3g} deg); got {g.width!r} rad — refine n_theta or widen the groove"
            )
        axial = g.covers_axially(z, length)
        axial[[0, -1]] = False  # the end planes keep p_in / p_out
        if not axial.any():
            raise InvalidParameterError(
                f"groove {k} axial_fraction must cover at least one interior plane; got {g.axial_fraction!r}"
            )
        m = g.covers(theta)[:, None] & axial[None, :]
        if (mask & m).any():
            raise InvalidParameterError(f"grooves must not overlap; groove {k} overlaps an earlier one")
        mask |= m
        value[m] = g.pressure
    return mask, value
