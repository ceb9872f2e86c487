"""Display names and engineering units of every quantity a figure or a report shows.

The library computes and stores SI (docs/conventions.md); people read µm, MN/m, kN·s/m, MPa and rpm.
This table is the one place that says, for each column name of the datasets, the surrogates and the UQ
studies, which symbol to print, in which unit, and the factor from SI to that unit, so that a figure
never shows an offset such as ``1e7`` and every axis and table column carries its unit.

>>> display("kxx").label
'$K_{xx}$ (MN/m)'
>>> float(to_display("min_film", 2.5e-5))
25.0
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

__all__ = [
    "DISPLAY",
    "RPM_PER_RAD_S",
    "Display",
    "add_rpm_axis",
    "display",
    "label",
    "plain_label",
    "to_display",
]

#: rev/min per rad/s: 60 / (2π).
RPM_PER_RAD_S = 60.0 / (2.0 * math.pi)


@dataclass(frozen=True)
class Display:
    """How one quantity is shown.

    ``symbol`` is matplotlib mathtext (figures), ``text`` the same in plain Unicode (reports, tables),
    ``unit`` the display unit ("" for a dimensionless number) and ``scale`` the factor from the SI value
    to the display value.
    """

    symbol: str
    text: str
    unit: str
    scale: float
    description: str

    @property
    def label(self) -> str:
        """Axis label: symbol and unit in brackets (no unit for a dimensionless number)."""
        return f"{self.symbol} ({self.unit})" if self.unit else self.symbol

    @property
    def plain(self) -> str:
        """The label in plain text, for Markdown tables and printed summaries."""
        return f"{self.text} ({self.unit})" if self.unit else self.text


def _coefficients() -> dict[str, Display]:
    table = {}
    for sub in ("xx", "xy", "yx", "yy"):
        table[f"k{sub}"] = Display(f"$K_{{{sub}}}$", f"K_{sub}", "MN/m", 1e-6, f"stiffness K_{sub}")
        table[f"c{sub}"] = Display(f"$C_{{{sub}}}$", f"C_{sub}", "kN·s/m", 1e-3, f"damping C_{sub}")
        table[f"k{sub}_bar"] = Display(
            rf"$\bar K_{{{sub}}}$", f"K̄_{sub}", "", 1.0, f"dimensionless stiffness K_{sub} F / W"
        )
        table[f"c{sub}_bar"] = Display(
            rf"$\bar C_{{{sub}}}$", f"C̄_{sub}", "", 1.0, f"dimensionless damping C_{sub} F ω / W"
        )
    return table


#: Column name → how it is shown. Inputs, then outputs, then derived groups.
DISPLAY: dict[str, Display] = {
    # inputs
    "speed": Display("speed ω", "speed ω", "rad/s", 1.0, "rotor speed"),
    "load": Display("load W", "load W", "N", 1.0, "static load on the bearing"),
    "preload": Display("preload m", "preload m", "", 1.0, "elliptical preload, ε_p / F"),
    "wear_depth": Display("wear depth $d_0$", "wear depth d0", "µm", 1e6, "deepest wear of the bore"),
    "wear_angle_deg": Display("wear angle γ", "wear angle γ", "°", 1.0, "angle of the wear scar from the bottom"),
    "viscosity": Display("viscosity μ", "viscosity μ", "mPa·s", 1e3, "dynamic viscosity of the oil"),
    "clearance": Display("clearance F", "clearance F", "µm", 1e6, "nominal radial clearance"),
    # equilibrium
    "x": Display("x", "x", "µm", 1e6, "rotor centre, horizontal"),
    "y": Display("y", "y", "µm", 1e6, "rotor centre, vertical (up)"),
    "eccentricity_ratio": Display("eccentricity ratio ε", "ε", "", 1.0, "e / F"),
    "attitude_angle_deg": Display("attitude angle φ", "φ", "°", 1.0, "from the load line to the line of centres"),
    "sommerfeld": Display("Sommerfeld number S", "S", "", 1.0, "μ ω L R³ / (π W F²)"),
    "fx": Display("$f_x$", "f_x", "N", 1.0, "film force on the rotor, x"),
    "fy": Display("$f_y$", "f_y", "N", 1.0, "film force on the rotor, y"),
    **_coefficients(),
    # film and losses
    "min_film": Display("minimum film $h_{min}$", "h_min", "µm", 1e6, "thinnest film"),
    "max_pressure": Display("peak pressure $p_{max}$", "p_max", "MPa", 1e-6, "largest film pressure"),
    "friction_torque": Display("friction torque", "friction torque", "N·m", 1.0, "torque resisting the rotation"),
    "power_loss": Display("power loss", "power loss", "W", 1.0, "friction power"),
    "side_flow": Display("side flow", "side flow", "L/min", 6e4, "oil leaving both ends"),
    # stability
    "whirl_ratio": Display("whirl ratio γ", "whirl ratio", "", 1.0, "whirl frequency / rotor speed at threshold"),
    "critical_mass": Display("critical mass", "critical mass", "kg", 1.0, "Lund's mass per bearing at threshold"),
    "kxx_minus_kxy": Display("$K_{xx} - K_{xy}$", "K_xx − K_xy", "MN/m", 1e-6, "the paper's stability indicator"),
    # dimensionless groups of the design charts (docs/conventions.md, "Dimensionless groups")
    "min_film_ratio": Display("$h_{min} / F$", "h_min / F", "", 1.0, "minimum film over the clearance"),
    "friction_group": Display("$(R/F)\\,f$", "(R/F) f", "", 1.0, "friction coefficient f = T / (W R) times R / F"),
    "flow_group": Display("$Q / (R F ω L)$", "Q / (R F ω L)", "", 1.0, "side flow over R F ω L"),
}


def display(name: str) -> Display:
    """How ``name`` is shown; an unknown name is shown as itself, in SI, unscaled."""
    found = DISPLAY.get(name)
    return found if found is not None else Display(name, name, "", 1.0, name)


def label(name: str) -> str:
    """Axis label of ``name`` with its display unit, e.g. ``'$K_{xx}$ (MN/m)'``."""
    return display(name).label


def plain_label(name: str) -> str:
    """Plain-text label of ``name`` with its display unit, e.g. ``'K_xx (MN/m)'``."""
    return display(name).plain


def to_display(name: str, values: ArrayLike) -> np.ndarray:
    """SI ``values`` of ``name`` converted to its display unit."""
    return np.asarray(values, dtype=float) * display(name).scale


def add_rpm_axis(ax, *, where: str = "top"):
    """A secondary x axis in rpm over an axis in rad/s (a rotordynamics engineer thinks in both)."""
    axis = ax.secondary_xaxis(where, functions=(lambda w: w * RPM_PER_RAD_S, lambda n: n / RPM_PER_RAD_S))
    axis.set_xlabel("speed (rpm)")
    return axis
