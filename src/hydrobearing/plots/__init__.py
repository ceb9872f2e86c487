"""Figures saved as PNG files (matplotlib, Agg backend: no display needed).

Each function takes a result and a path, writes the figure there and returns the path. The field figures
(:mod:`hydrobearing.plots.field`) take a :class:`~hydrobearing.case.CaseResult` or a
:class:`~hydrobearing.reynolds.pressure.PressureSolution`.
"""

from __future__ import annotations

from .field import (
    FIELD_FIGURES,
    bearing_outlines,
    film_thickness_profile,
    midplane_pressure,
    outline_radii,
    pressure_map,
    pressure_surface,
    save_field_figures,
)

__all__ = [
    "FIELD_FIGURES",
    "bearing_outlines",
    "film_thickness_profile",
    "midplane_pressure",
    "outline_radii",
    "pressure_map",
    "pressure_surface",
    "save_field_figures",
]
