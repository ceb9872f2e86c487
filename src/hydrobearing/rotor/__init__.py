"""Rotor level: a rotor on hydrodynamic bearings, analysed with ROSS (ross-rotordynamics, ``rotor`` extra).

Modules (each imports only those above it):

- ``spec``: the rotor TOML -> :class:`RotorSpec` (shaft, disks, bearings, analysis)
- ``bearings``: K and C per analysis speed, from a case (solver) or a surrogate, behind narrow adapters
- ``model``: the ``ross.Rotor`` (ShaftElement, DiskElement, BearingElement with K(ω), C(ω))
- ``weight``: each bearing's static share of the rotor's weight (gravity −y)
- ``modal``: modal analysis per speed, whirl, critical speeds, stability threshold
- ``analysis``: :func:`analyze_rotor` -> :class:`RotorResult` (``to_dict`` is the CLI's JSON)
- ``plots``: Campbell diagram with log decrements, mode shapes, coefficients vs speed

Typical use::

    from hydrobearing import rotor
    result = rotor.analyze_rotor(rotor.load_rotor("rig.toml"))
    result.to_dict()["stability_threshold_speed"]
"""

from __future__ import annotations

from .analysis import API684_MARGIN, BearingReport, RotorResult, RotorVerdict, analyze_rotor, rotor_verdict
from .spec import RotorSpec, load_rotor, rotor_from_dict
from .weight import rotor_mass, weight_share

__all__ = [
    "API684_MARGIN",
    "BearingReport",
    "RotorResult",
    "RotorSpec",
    "RotorVerdict",
    "analyze_rotor",
    "load_rotor",
    "rotor_from_dict",
    "rotor_mass",
    "rotor_verdict",
    "weight_share",
]
