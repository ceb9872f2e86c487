"""The bearing a surrogate was trained on, and what in another base case it cannot represent.

A surrogate learns its outputs as functions of its inputs only; everything else about the bearing (the
bore, the clearance unless it is an input, the fluid, the grooves, the grid, the model options, the load
direction) is frozen at the training dataset's base case. :func:`fingerprint` records those frozen values,
resolved with the solver's defaults, and :func:`differences` names the ones another case changes, so a
study on a bearing the surrogate has never seen is refused instead of answered with the trained
bearing's numbers.

A future dimensionless surrogate that represents any bore of one kind narrows what it compares by
listing fewer frozen keys (``exclude``), without changing the callers.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable, Mapping
from typing import Any

from ..errors import HydrobearingError

#: Relative tolerance for "the same value": a float read from TOML, stored as JSON and read again is
#: identical; 1e-9 only absorbs degree/radian round trips of angles.
SAME_VALUE_RTOL = 1e-9


def _filled(case: Mapping[str, Any], fill: Mapping[str, float]) -> dict:
    from ..datasets.spec import INPUT_PATHS

    out = {k: (dict(v) if isinstance(v, Mapping) else v) for k, v in case.items()}
    for name, value in fill.items():
        table, key = INPUT_PATHS[name]
        out.setdefault(table, {})[key] = float(value)
    return out


def fingerprint(case: Mapping[str, Any], fill: Mapping[str, float], exclude: Iterable[str] = ()) -> dict[str, Any]:
    """The frozen description of a base case: ``{"bearing.clearance": 9e-05, "model.cavitation": "gumbel", ...}``.

    Parameters
    ----------
    case : mapping
        Case tables (``bearing``, ``fluid``, ``operation``, ``grid``, ``model``), as in a case file.
    fill : mapping
        Input name -> a valid value for each input the surrogate takes (they are not part of the result;
        they only let the case be resolved with the solver's defaults).
    exclude : iterable of str
        Input names (``"preload"``) whose keys are left out: the surrogate's inputs, and the inputs its
        training dataset varied.

    Raises
    ------
    HydrobearingError
        The case is not a valid case (the solver's own message).
    """
    from ..case import load_case
    from ..datasets.spec import INPUT_PATHS

    data = _filled(case, fill)
    resolved = load_case(data)
    bearing, b, op = resolved.bearing, data.get("bearing", {}), data.get("operation", {})
    fp: dict[str, Any] = {
        "bearing.geometry": b.get("geometry", "cylindrical"),
        "bearing.stator_radius": bearing.stator_radius,
        "bearing.clearance": bearing.clearance,
        "bearing.length": bearing.length,
        "bearing.preload": float(b.get("preload", 0.0)),
        "bearing.wear_depth": float(b.get("wear_depth", 0.0)),
        "bearing.wear_angle_deg": float(b.get("wear_angle_deg", 0.0)),
        "bearing.grooves": [
            [math.degrees(g.angle), math.degrees(g.width), g.pressure, g.axial_fraction] for g in bearing.grooves
        ],
        "fluid.viscosity": resolved.fluid.viscosity,
        "fluid.density": resolved.fluid.density,
        "operation.speed": resolved.speed,
        "operation.load": resolved.load,
        "operation.load_angle_deg": math.degrees(resolved.load_angle),
        "operation.tilt": list(resolved.tilt),
        "grid.n_theta": resolved.grid.n_theta,
        "grid.n_z": resolved.grid.n_z,
        **{f"model.{k}": v for k, v in dataclasses.asdict(resolved.options).items()},
    }
    if op.get("position") is not None:
        fp["operation.position"] = list(op["position"])
    for name in exclude:
        table, key = INPUT_PATHS[name]
        fp.pop(f"{table}.{key}", None)
    return fp


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool):
        return math.isclose(float(a), float(b), rel_tol=SAME_VALUE_RTOL, abs_tol=0.0)
    return a == b


def differences(trained: Mapping[str, Any], given: Mapping[str, Any]) -> list[str]:
    """``"key: trained X, given Y"`` for every frozen key of ``trained`` that ``given`` changes."""
    return [
        f"{key}: trained {trained[key]!r}, given {given.get(key)!r}"
        for key in trained
        if not _same(trained[key], given.get(key))
    ]


def safe_fingerprint(
    case: Mapping[str, Any] | None, fill: Mapping[str, float], exclude: Iterable[str]
) -> dict[str, Any] | None:
    """:func:`fingerprint`, or None when there is no case or it cannot be resolved (a frame without metadata)."""
    if not isinstance(case, Mapping):
        return None
    try:
        return fingerprint(case, fill, exclude)
    except (HydrobearingError, TypeError, KeyError):
        return None
