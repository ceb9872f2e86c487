"""Oil viscosity against temperature, so that a UQ study can make the oil temperature uncertain.

Vogel's law (DIN 51563; Vogel 1921): μ(T) = a · exp(b / (T + c)), T the oil temperature in °C, a in Pa·s,
b and c in °C. Fit it to two or three datasheet points of the oil (e.g. ISO VG 32: μ ≈ 0.0276 Pa·s at 40 °C,
0.0046 Pa·s at 100 °C gives a = 8.45e-5 Pa·s, b = 781 °C, c = 95 °C).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._checks import check_choice, check_positive, check_range

LAWS = ("vogel",)


@dataclass(frozen=True)
class ViscosityLaw:
    """μ(T) = a · exp(b / (T + c)): ``a`` Pa·s, ``b`` °C, ``c`` °C (the ``[viscosity_law]`` table)."""

    kind: str = "vogel"
    a: float = 8.45e-5
    b: float = 781.0
    c: float = 95.0

    def __post_init__(self) -> None:
        check_choice("viscosity_law.kind", self.kind, LAWS)
        check_positive("viscosity_law.a", self.a, unit="Pa·s")
        check_positive("viscosity_law.b", self.b, unit="°C")
        check_range("viscosity_law.c", self.c, -273.15, math.inf, unit="°C", closed="neither")

    def viscosity(self, temperature: np.ndarray) -> np.ndarray:
        """Dynamic viscosity, Pa·s, at ``temperature`` (°C; each above −c)."""
        t = np.asarray(temperature, dtype=float)
        if np.any(t + self.c <= 0):
            raise ValueError(f"oil_temperature must be > {-self.c:g} °C for this Vogel law; got {t.min():g}")
        return self.a * np.exp(self.b / (t + self.c))
