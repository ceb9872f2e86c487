"""Stator profiles R_o(θ, z): the bore surface along the ray at angle θ (docs/conventions.md, "Surfaces").

Every profile is a frozen dataclass with a nominal ``radius`` R_o (m) and a nominal radial ``clearance`` F (m)
(for an elliptical bore, the pad clearance), and a vectorized ``surface(theta, z)`` that broadcasts its
arguments. Profiles compose: :class:`Composite` adds the deviations ``surface - radius`` of its parts, so an
elliptical bore with wear is ``Composite((Elliptical(...), Worn(...)))``. Any callable is a profile through
:class:`UserProfile`. The solver only ever calls ``surface``, so none of these needs a change to it.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .._checks import check_positive, check_range
from ..errors import InvalidParameterError
from ..names import INPUTS

#: The deepest Dufrane wear, in clearances: the model removes material only within the clearance circle swept
#: by the rotor, and d0 <= 2F keeps the worn arc from wrapping past the top of the bore.
WEAR_DEPTH_LIMIT = 2.0


@dataclass(frozen=True)
class Profile:
    """Base class: a bore of nominal radius ``radius`` (m) and nominal clearance ``clearance`` (m)."""

    radius: float
    clearance: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "radius", check_positive("stator_radius", self.radius, unit="m"))
        object.__setattr__(self, "clearance", check_positive("clearance", self.clearance, unit="m"))
        if self.clearance >= self.radius:
            raise InvalidParameterError(
                f"clearance must be in (0, {self.radius:g}) m (less than the stator radius); got {self.clearance!r}"
            )

    @property
    def rotor_radius(self) -> float:
        """Nominal rotor radius R_i = R_o − F, m."""
        return self.radius - self.clearance

    def surface(self, theta: np.ndarray, z: np.ndarray) -> np.ndarray:
        """Stator radius R_o(θ, z), m. θ in rad (CCW from +x), z in m."""
        theta, z = np.broadcast_arrays(np.asarray(theta, float), np.asarray(z, float))
        return self.radius + self.deviation(theta, z)

    def deviation(self, theta: np.ndarray, z: np.ndarray) -> np.ndarray:
        """R_o(θ, z) − R_o, m."""
        return np.zeros(np.broadcast(np.asarray(theta), np.asarray(z)).shape)


@dataclass(frozen=True)
class Cylindrical(Profile):
    """Plain circular bore: R_o(θ, z) = R_o."""


@dataclass(frozen=True)
class Elliptical(Profile):
    """Two-lobe ("lemon") bore with preload m = ε_p / F in [0, 1).

    Lobe centres at (0, −ε_p) (upper lobe) and (0, +ε_p) (lower lobe), ε_p = m F:
    R_o*(θ) = −ε_p |sin θ| + √(R_o² − ε_p² cos² θ). Clearance F(1 − m) at top and bottom, ≈ F at the split.
    """

    preload: float = 0.0

    def __post_init__(self) -> None:
        super().__post_init__()
        object.__setattr__(self, "preload", check_range("preload", self.preload, 0.0, 1.0, closed="left"))

    def deviation(self, theta: np.ndarray, z: np.ndarray) -> np.ndarray:
        theta = np.asarray(theta, float)
        eps_p = self.preload * self.clearance
        r = -eps_p * np.abs(np.sin(theta)) + np.sqrt(self.radius**2 - (eps_p * np.cos(theta)) ** 2)
        return np.broadcast_to(r - self.radius, np.broadcast(theta, np.asarray(z)).shape)


def unbuildable(radius: np.ndarray, clearance: np.ndarray, wear_depth: np.ndarray) -> tuple[int, str] | None:
    """The first row whose bore cannot be built, and why in the row's own units (m); None if every row can.

    The rules of :class:`Profile` and :class:`Worn`: clearance below the stator radius, wear depth at most
    :data:`WEAR_DEPTH_LIMIT` × clearance. For callers that build many bores from dimensional rows (surrogate
    queries), whose films are built in scaled units and would report those instead.
    """
    depth = np.asarray(wear_depth, dtype=float)
    radius, clearance = (np.broadcast_to(np.asarray(a, dtype=float), depth.shape) for a in (radius, clearance))
    deepest = WEAR_DEPTH_LIMIT * clearance
    if np.any(clearance >= radius):
        r = int(np.flatnonzero(clearance >= radius)[0])
        return r, f"clearance must be in (0, stator_radius) = (0, {radius[r]:.6g}) m; got {float(clearance[r])!r}"
    if np.any(depth > deepest):
        r = int(np.flatnonzero(depth > deepest)[0])
        bounds = f"[0, {WEAR_DEPTH_LIMIT:g} × clearance] = [0, {deepest[r]:.6g}] m"
        return r, f"wear_depth must be in {bounds}; got {float(depth[r])!r}"
    return None


@dataclass(frozen=True)
class Worn(Profile):
    """Dufrane wear of depth ``depth`` (m) at angle ``angle`` (rad) from the bottom towards +x.

    R_o*(θ) = R_o + d(θ), d(θ) = max(0, d0 − F(1 + cos(θ − π/2 − γ))); deepest point d0 at θ = 3π/2 + γ.
    """

    depth: float = 0.0
    angle: float = 0.0

    def __post_init__(self) -> None:
        super().__post_init__()
        limit = WEAR_DEPTH_LIMIT * self.clearance
        object.__setattr__(self, "depth", check_range("wear_depth", self.depth, 0.0, limit, unit="m"))
        low, high = INPUTS["wear_angle_deg"].range[:2]
        object.__setattr__(
            self, "angle", check_range("wear_angle", self.angle, math.radians(low), math.radians(high), unit="rad")
        )

    def deviation(self, theta: np.ndarray, z: np.ndarray) -> np.ndarray:
        theta = np.asarray(theta, float)
        d = np.maximum(0.0, self.depth - self.clearance * (1.0 + np.cos(theta - math.pi / 2 - self.angle)))
        return np.broadcast_to(d, np.broadcast(theta, np.asarray(z)).shape)


@dataclass(frozen=True)
class Composite(Profile):
    """Sum of the deviations of ``parts`` (all with the same radius and clearance)."""

    parts: tuple[Profile, ...] = ()

    def __post_init__(self) -> None:
        super().__post_init__()
        if not self.parts:
            raise InvalidParameterError("parts must hold at least one profile; got none")
        for part in self.parts:
            if not math.isclose(part.radius, self.radius) or not math.isclose(part.clearance, self.clearance):
                raise InvalidParameterError(
                    "parts must share the composite's stator_radius and clearance; "
                    f"got radius {part.radius!r}, clearance {part.clearance!r}"
                )

    @classmethod
    def of(cls, *parts: Profile) -> Composite:
        """Composite of ``parts``, taking radius and clearance from the first."""
        return cls(parts[0].radius, parts[0].clearance, tuple(parts))

    def deviation(self, theta: np.ndarray, z: np.ndarray) -> np.ndarray:
        return sum(part.deviation(theta, z) for part in self.parts)


@dataclass(frozen=True)
class UserProfile(Profile):
    """A user callable ``function(theta, z) -> R_o`` (m), vectorized over numpy arrays."""

    function: Callable[[np.ndarray, np.ndarray], np.ndarray] | None = None

    def __post_init__(self) -> None:
        super().__post_init__()
        if not callable(self.function):
            raise InvalidParameterError(f"function must be callable (theta, z) -> R_o; got {self.function!r}")

    def deviation(self, theta: np.ndarray, z: np.ndarray) -> np.ndarray:
        theta, z = np.broadcast_arrays(np.asarray(theta, float), np.asarray(z, float))
        r = np.asarray(self.function(theta, z), dtype=float)
        if r.shape != theta.shape:
            r = np.broadcast_to(r, theta.shape)
        if not np.all(np.isfinite(r)):
            raise InvalidParameterError("function must return finite stator radii; got NaN or inf")
        return r - self.radius


def make_profile(
    geometry: str,
    radius: float,
    clearance: float,
    preload: float = 0.0,
    wear_depth: float = 0.0,
    wear_angle: float = 0.0,
) -> Profile:
    """The profile a case file names: ``geometry`` plus wear when ``wear_depth`` > 0 (angles in rad)."""
    from .._checks import check_choice

    check_choice("geometry", geometry, ("cylindrical", "elliptical", "worn"))
    if geometry == "cylindrical" and preload != 0.0:
        raise InvalidParameterError(f"preload must be 0 for geometry 'cylindrical' (use 'elliptical'); got {preload!r}")
    if geometry == "elliptical":
        base: Profile = Elliptical(radius, clearance, preload)
    else:
        base = Cylindrical(radius, clearance)
        if preload != 0.0:
            raise InvalidParameterError(f"preload must be 0 for geometry {geometry!r}; got {preload!r}")
    if geometry == "worn" or wear_depth != 0.0:
        wear = Worn(radius, clearance, wear_depth, wear_angle)
        if isinstance(base, Cylindrical):
            return wear
        return Composite.of(base, wear)
    return base
