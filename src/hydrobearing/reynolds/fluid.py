"""The lubricant."""

from __future__ import annotations

from dataclasses import dataclass

from .._checks import check_positive


@dataclass(frozen=True)
class Fluid:
    """Newtonian, isoviscous lubricant: ``viscosity`` μ (Pa·s), ``density`` ρ (kg/m³; inertia is neglected)."""

    viscosity: float
    density: float = 870.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "viscosity", check_positive("viscosity", self.viscosity, unit="Pa·s"))
        object.__setattr__(self, "density", check_positive("density", self.density, unit="kg/m³"))
