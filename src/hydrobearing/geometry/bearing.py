"""A bearing: stator profile + axial length + supply grooves; the rotor radius follows from the profile."""

from __future__ import annotations

from dataclasses import dataclass

from .._checks import check_positive
from ..errors import InvalidParameterError
from .grooves import Groove
from .profiles import Profile


@dataclass(frozen=True)
class Bearing:
    """Stator ``profile``, axial ``length`` L (m) and ``grooves``. Rotor radius R_i = R_o − F."""

    profile: Profile
    length: float
    grooves: tuple[Groove, ...] = ()

    def __post_init__(self) -> None:
        if not isinstance(self.profile, Profile):
            raise InvalidParameterError(f"profile must be a geometry Profile; got {type(self.profile).__name__}")
        object.__setattr__(self, "length", check_positive("length", self.length, unit="m"))
        object.__setattr__(self, "grooves", tuple(self.grooves))

    @property
    def stator_radius(self) -> float:
        """Nominal stator radius R_o, m."""
        return self.profile.radius

    @property
    def clearance(self) -> float:
        """Nominal radial clearance F, m."""
        return self.profile.clearance

    @property
    def rotor_radius(self) -> float:
        """Rotor radius R_i = R_o − F, m."""
        return self.profile.rotor_radius

    @property
    def slenderness(self) -> float:
        """L / D with D = 2 R_i."""
        return self.length / (2.0 * self.rotor_radius)

    @property
    def projected_area(self) -> float:
        """L · D, m² (for the specific load W / (L D))."""
        return self.length * 2.0 * self.rotor_radius
