"""Geometry: stator profiles R_o(θ, z), the rotor surface R_θ(θ, z), grooves, the bearing."""

from .bearing import Bearing
from .grooves import Groove, groove_pressure
from .profiles import Composite, Cylindrical, Elliptical, Profile, UserProfile, Worn, make_profile
from .rotor import RotorPosition, RotorState, rotor_surface, rotor_surface_gradient

__all__ = [
    "Bearing",
    "Composite",
    "Cylindrical",
    "Elliptical",
    "Groove",
    "Profile",
    "RotorPosition",
    "RotorState",
    "UserProfile",
    "Worn",
    "groove_pressure",
    "make_profile",
    "rotor_surface",
    "rotor_surface_gradient",
]
