"""The rotor surface R_θ(θ, z) from the rotor centre (docs/conventions.md, "Surfaces").

A :class:`RotorState` holds the centre (x, y) at mid-length, an optional tilt (the centre's slope along z, for
misalignment) and the centre's velocity: the centre at height z is (x + tilt_x (z − L/2), y + tilt_y (z − L/2)).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._checks import check_finite


@dataclass(frozen=True)
class RotorState:
    """Where the rotor is and how it moves: what an equilibrium or a coefficient iteration changes.

    x, y : rotor centre at mid-length, m; tilt_x, tilt_y : its slopes dx/dz, dy/dz (dimensionless,
    misalignment); vx, vy : velocity of the centre ẋ, ẏ, m/s (the squeeze term). Tilt and velocity travel
    with the position, so a displaced state keeps them.
    """

    x: float
    y: float
    tilt_x: float = 0.0
    tilt_y: float = 0.0
    vx: float = 0.0
    vy: float = 0.0

    def __post_init__(self) -> None:
        for name in ("x", "y", "tilt_x", "tilt_y"):
            object.__setattr__(self, name, check_finite(f"position.{name}", getattr(self, name)))
        for name in ("vx", "vy"):
            object.__setattr__(self, name, check_finite(f"velocity.{name}", getattr(self, name)))

    @property
    def eccentricity(self) -> float:
        """Distance of the mid-length centre from the stator centre, m."""
        return math.hypot(self.x, self.y)

    @property
    def angle(self) -> float:
        """Angle α_r = atan2(y, x) of the line of centres, rad."""
        return math.atan2(self.y, self.x)

    @property
    def tilt(self) -> tuple[float, float]:
        """(dx/dz, dy/dz), dimensionless."""
        return (self.tilt_x, self.tilt_y)

    @property
    def velocity(self) -> tuple[float, float]:
        """(ẋ, ẏ), m/s."""
        return (self.vx, self.vy)

    def moved(self, dx: float = 0.0, dy: float = 0.0) -> RotorState:
        """A new state displaced by (dx, dy), m, with the same tilt and velocity (the original is unchanged)."""
        return RotorState(self.x + dx, self.y + dy, self.tilt_x, self.tilt_y, self.vx, self.vy)

    def at(self, x: float, y: float) -> RotorState:
        """The same tilt and velocity with the centre at (x, y), m."""
        return RotorState(x, y, self.tilt_x, self.tilt_y, self.vx, self.vy)

    def with_velocity(self, vx: float = 0.0, vy: float = 0.0) -> RotorState:
        """The same position and tilt moving at (ẋ, ẏ) = (vx, vy), m/s."""
        return RotorState(self.x, self.y, self.tilt_x, self.tilt_y, vx, vy)

    def centre(self, z: np.ndarray, length: float) -> tuple[np.ndarray, np.ndarray]:
        """Rotor centre (x_c(z), y_c(z)), m, at axial positions ``z`` (m) for a bearing of ``length`` (m)."""
        dz = np.asarray(z, float) - 0.5 * length
        return self.x + self.tilt_x * dz, self.y + self.tilt_y * dz


#: The name used before the velocity joined the state; the same class.
RotorPosition = RotorState


def rotor_surface(
    theta: np.ndarray, z: np.ndarray, position: RotorState, rotor_radius: float, length: float
) -> np.ndarray:
    """Rotor surface radius R_θ(θ, z), m, along the ray at angle θ from the stator centre.

    Branch-free form R_θ = e cos(θ − α_r) + √(R_i² − e² sin²(θ − α_r)), written with the centre
    components: e cos(θ − α_r) = x_c cos θ + y_c sin θ and e sin(θ − α_r) = y_c cos θ − x_c sin θ.
    Valid while e < R_i (always true inside a film).
    """
    theta = np.asarray(theta, float)
    xc, yc = position.centre(z, length)
    return rotor_surface_from_trig(np.cos(theta), np.sin(theta), xc, yc, rotor_radius)


def rotor_surface_from_trig(
    cos_theta: np.ndarray, sin_theta: np.ndarray, xc: np.ndarray, yc: np.ndarray, rotor_radius: float
) -> np.ndarray:
    """:func:`rotor_surface` from cos θ, sin θ and the centre (x_c, y_c) at each point (m), broadcast —
    for callers that keep the trigonometry of a fixed grid."""
    along = xc * cos_theta + yc * sin_theta
    across = yc * cos_theta - xc * sin_theta
    return along + np.sqrt(rotor_radius**2 - across**2)


def rotor_surface_gradient(
    theta: np.ndarray, z: np.ndarray, position: RotorState, rotor_radius: float, length: float
) -> tuple[np.ndarray, np.ndarray]:
    """∂R_θ/∂x and ∂R_θ/∂y (dimensionless) for a rigid shift of the rotor centre, on broadcast θ, z.

    From the branch-free form: ∂/∂x = cos θ + a sin θ / √(R_i² − a²), ∂/∂y = sin θ − a cos θ / √(R_i² − a²),
    with a = y_c cos θ − x_c sin θ.
    """
    theta = np.asarray(theta, float)
    xc, yc = position.centre(z, length)
    c, s = np.cos(theta), np.sin(theta)
    across = yc * c - xc * s
    ratio = across / np.sqrt(rotor_radius**2 - across**2)
    return c + ratio * s, s - ratio * c
