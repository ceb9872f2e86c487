"""Figure and report labels in engineering units, formatted from the names table.

The library computes and stores SI (docs/conventions.md); people read µm, MN/m, kN·s/m, MPa and rpm. Every
name's description, symbol, display unit and scale come from :mod:`hydrobearing.names`, the one table of
names; this module only formats them: a matplotlib mathtext symbol for figures (``$K_{xx}$``), a plain one
for Markdown tables (``K_xx``), the unit in brackets, and the conversion from SI. So a figure never shows
an offset such as ``1e7`` and every axis and table column carries its unit.

>>> label("kxx")
'stiffness $K_{xx}$ (MN/m)'
>>> float(to_display("min_film", 2.5e-5))
25.0
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from .. import names

__all__ = [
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
#: Units as a reader writes them (the names table keeps the key's own spelling, e.g. "deg").
_UNIT_SHOWN = {"deg": "°"}


@dataclass(frozen=True)
class Display:
    """How one quantity is shown.

    ``symbol`` is matplotlib mathtext (figures), ``text`` the same symbol in plain Unicode (reports),
    ``unit`` the display unit ("" for a pure number), ``scale`` the factor from SI to it, and
    ``description`` the words of the names table.
    """

    symbol: str
    text: str
    unit: str
    scale: float
    description: str

    @property
    def label(self) -> str:
        """Axis label: description, symbol and unit in brackets (no unit for a pure number)."""
        head = f"{self.description} {self.symbol}".strip()
        return f"{head} ({self.unit})" if self.unit else head

    @property
    def plain(self) -> str:
        """Symbol and unit in plain text, for Markdown tables and printed summaries, e.g. ``K_xx (MN/m)``."""
        return f"{self.text} ({self.unit})" if self.unit else self.text

    @property
    def title(self) -> str:
        """Words and symbol, e.g. ``stiffness K_xx``, for figure titles."""
        return f"{self.description} {self.text}".strip()


def _mathtext(text: str) -> str:
    """``K_xx`` → ``$K_{xx}$``, ``K̄_xx`` → ``$\\bar{K}_{xx}$``; text without a subscript is left alone."""
    match = re.fullmatch(r"(.)(\u0304?)_([A-Za-z0-9]+)(.*)", text)
    if not match:
        return text
    base, bar, sub, rest = match.groups()
    base = rf"\bar{{{base}}}" if bar else base
    return f"${base}_{{{sub}}}${rest}"


def display(name: str) -> Display:
    """How ``name`` is shown; a name the table does not know is shown as itself, in SI, unscaled."""
    quantity = names.INPUTS.get(name) or names.OUTPUTS.get(name)
    if quantity is None:
        return Display(name, name, "", 1.0, "")
    shown = names.display(name)
    text = quantity.symbol
    description = quantity.description
    if name.endswith("_bar") and getattr(quantity, "matrix", "").endswith("_dimensionless"):
        # K̄ = K F / W and C̄ = C F ω / W: the symbol carries the bar, the words keep the definition.
        text = f"{text[0]}\u0304{text[1:]}"
    unit = _UNIT_SHOWN.get(shown.unit, shown.unit)
    return Display(_mathtext(text), text, unit, shown.scale, description)


def label(name: str) -> str:
    """Axis label of ``name`` with its display unit, e.g. ``'stiffness $K_{xx}$ (MN/m)'``."""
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
