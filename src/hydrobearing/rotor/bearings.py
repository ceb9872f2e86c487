"""Bearing coefficients per analysis speed: from a case (the solver) or a surrogate, behind narrow adapters.

The rotor layer needs, for each hydrodynamic bearing, K (N/m) and C (N·s/m) at each analysis speed under
the bearing's static load. Two sources, each reached through one small function so that the solver's and
the surrogates' internal APIs can change without touching the rotor code:

- :func:`solve_coefficients` — the case solved at each speed with :func:`hydrobearing.case.solve_case`
  (equilibrium under the load, then K and C by the case's method);
- :func:`predict_coefficients` — a surrogate's ``predict`` on a frame of its inputs, the fixed ones taken
  from the case file (:data:`hydrobearing.datasets.spec.INPUT_PATHS` says where each input lives).

A case that gives no ``[operation] load`` takes the rotor's weight share at its node
(:mod:`hydrobearing.rotor.weight`); one that gives a position is refused (a rotor needs the equilibrium).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from .._checks import readonly
from ..case import Case, load_case, solve_case
from ..datasets.spec import INPUT_PATHS
from ..errors import ConvergenceError, HydrobearingError, InvalidParameterError
from ..fileio.toml import read_toml
from .spec import COEFFICIENT_KEYS, DAMPING_KEYS, STIFFNESS_KEYS

#: Values load_case uses when a case file leaves an input out (its own defaults), for the surrogate's inputs.
_CASE_DEFAULTS = {"preload": 0.0, "wear_depth": 0.0, "wear_angle_deg": 0.0}


@dataclass(frozen=True)
class BearingCase:
    """A bearing's case file, read once: the raw tables (for a surrogate's inputs) and the load it carries.

    ``data`` is the parsed TOML with ``[operation] load`` set; ``load_given`` says whether the file gave it
    (otherwise it is the weight share, N).
    """

    path: Path
    data: Mapping[str, Any]
    load: float
    load_given: bool

    def case(self, speed: float, overrides: Mapping[str, float] | None = None) -> Case:
        """The validated case at ``speed`` (rad/s), with inputs ``overrides`` (names of INPUT_PATHS) set."""
        data = {k: dict(v) if isinstance(v, Mapping) else v for k, v in self.data.items()}
        data.setdefault("operation", {})["speed"] = float(speed)
        for name, value in (overrides or {}).items():
            table, key = INPUT_PATHS[name]
            data.setdefault(table, {})[key] = float(value)
        return load_case(data)

    def input_value(self, name: str) -> float:
        """The case's value of surrogate input ``name`` (its default when the file leaves it out)."""
        table, key = INPUT_PATHS[name]
        value = self.data.get(table, {}).get(key, _CASE_DEFAULTS.get(name))
        if value is None:
            raise InvalidParameterError(f"case {str(self.path)!r} must give [{table}] {key} (a surrogate input)")
        return float(value)


def read_bearing_case(path: Path, weight_share: float, where: str) -> BearingCase:
    """Read ``path`` and settle its load: the case's own ``[operation] load``, or ``weight_share`` (N).

    Raises
    ------
    InvalidParameterError
        The case gives a fixed position, or gives no load while the bearing carries no weight.
    """
    data = read_toml(path, f"{where}.case file")
    op = dict(data.get("operation", {})) if isinstance(data.get("operation", {}), Mapping) else {}
    if "position" in op:
        raise InvalidParameterError(
            f"{where}.case {str(path)!r} gives [operation] position; a rotor bearing needs the equilibrium "
            "under its load: give load, or no load to take the rotor's weight share"
        )
    given = "load" in op
    if not given:
        if not weight_share > 0.0:
            raise InvalidParameterError(
                f"{where} carries no share of the rotor's weight ({weight_share:.4g} N: the rotor lifts it); "
                f"give [operation] load (N, > 0) in its case {str(path)!r}"
            )
        op["load"] = float(weight_share)
    op.setdefault("speed", 1.0)  # replaced by each analysis speed; load_case needs one to validate
    data = {**data, "operation": op}
    bearing_case = BearingCase(Path(path), data, float(op["load"]), given)
    bearing_case.case(op["speed"])  # validate every table before any solve
    return bearing_case


@dataclass(frozen=True, eq=False)
class CoefficientTable:
    """K and C of one bearing over the analysis speeds.

    speeds : (n,) rad/s; stiffness : (n, 2, 2) N/m; damping : (n, 2, 2) N·s/m;
    eccentricity_ratio : (n,) or None (fixed bearing); outside_training_box : (n,) bool (surrogate only)
    pressure_solves : solver work (0 for a surrogate or a fixed bearing).
    """

    speeds: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray
    source: str
    eccentricity_ratio: np.ndarray | None = None
    outside_training_box: np.ndarray | None = None
    pressure_solves: int = 0

    def __post_init__(self) -> None:
        for name in ("speeds", "stiffness", "damping", "eccentricity_ratio", "outside_training_box"):
            value = getattr(self, name)
            if value is not None:
                object.__setattr__(self, name, readonly(value, bool if name == "outside_training_box" else float))

    def arrays(self) -> dict[str, np.ndarray]:
        """The eight coefficients by name (``kxx`` … ``cyy``), each (n,)."""
        k, c = self.stiffness, self.damping
        out = {name: k[:, i // 2, i % 2] for i, name in enumerate(STIFFNESS_KEYS)}
        out.update({name: c[:, i // 2, i % 2] for i, name in enumerate(DAMPING_KEYS)})
        return out


def fixed_coefficients(stiffness: np.ndarray, damping: np.ndarray, speeds: np.ndarray) -> CoefficientTable:
    """A bearing with constant K, C at every speed."""
    n = len(speeds)
    return CoefficientTable(
        speeds, np.broadcast_to(stiffness, (n, 2, 2)), np.broadcast_to(damping, (n, 2, 2)), source="fixed"
    )


def solve_coefficients(
    bearing_case: BearingCase, speeds: Sequence[float], overrides: Mapping[str, float] | None = None
) -> CoefficientTable:
    """K, C and ε of the case at each speed by the solver (equilibrium under the case's load).

    Raises
    ------
    ConvergenceError
        The equilibrium did not converge at some speed (the message names it).
    HydrobearingError
        The film cannot carry the load, or touches, at some speed (re-raised naming the speed).
    """
    k, c, ecc, solves = [], [], [], 0
    for speed in speeds:
        try:
            d = solve_case(bearing_case.case(speed, overrides)).to_dict()
        except HydrobearingError as exc:
            raise type(exc)(f"case {bearing_case.path.name} at {speed:g} rad/s: {exc}") from None
        if not d["converged"]:
            raise ConvergenceError(f"case {bearing_case.path.name} at {speed:g} rad/s did not converge: {d['message']}")
        k.append(d["stiffness"])
        c.append(d["damping"])
        ecc.append(d["eccentricity_ratio"])
        solves += int(d["pressure_solves"])
    return CoefficientTable(np.asarray(speeds, float), k, c, "solver", ecc, pressure_solves=solves)


def surrogate_inputs(
    predictor: Any, bearing_case: BearingCase, speeds: Sequence[float], overrides: pd.DataFrame | None = None
) -> pd.DataFrame:
    """The predictor's input frame: every (sample, speed) pair, speed fastest, shape (n_samples·n_speeds, d).

    ``overrides`` holds per-sample values of some inputs (one row per sample); the others come from the
    case, the load from the bearing (weight share or the case's), the speed from ``speeds``.
    """
    speeds = np.asarray(speeds, float)
    n_samples = 1 if overrides is None else len(overrides)
    columns = {}
    for name in predictor.input_names:
        if name not in INPUT_PATHS:
            raise InvalidParameterError(f"the surrogate needs input {name!r}, which a case cannot set")
        if name == "speed":
            columns[name] = np.tile(speeds, n_samples)
        elif overrides is not None and name in overrides.columns:
            columns[name] = np.repeat(overrides[name].to_numpy(float), len(speeds))
        elif name == "load":
            columns[name] = np.full(n_samples * len(speeds), bearing_case.load)
        else:
            columns[name] = np.full(n_samples * len(speeds), bearing_case.input_value(name))
    return pd.DataFrame(columns)


def predict_coefficients(
    predictor: Any,
    bearing_case: BearingCase,
    speeds: Sequence[float],
    overrides: pd.DataFrame | None = None,
    *,
    allow_outside: bool = False,
) -> list[CoefficientTable]:
    """K, C and ε of the case at each speed by a surrogate, one table per sample (one without overrides).

    Raises
    ------
    InvalidParameterError
        A query lies outside the surrogate's training box (unless ``allow_outside``: then flagged), or the
        surrogate predicts no coefficients, or a prediction is not finite.
    """
    speeds = np.asarray(speeds, float)
    frame = surrogate_inputs(predictor, bearing_case, speeds, overrides)
    pred = predictor.predict(frame)
    missing = [k for k in (*COEFFICIENT_KEYS, "eccentricity_ratio") if k not in pred.columns]
    if missing:
        raise InvalidParameterError(f"the surrogate does not predict {', '.join(missing)}")
    outside = pred["outside_training_box"].to_numpy(bool) if "outside_training_box" in pred else np.zeros(len(pred))
    if outside.any() and not allow_outside:
        bounds = dict(getattr(predictor, "bounds", {}))
        first = int(np.flatnonzero(outside)[0])
        detail = ", ".join(
            f"{n} = {frame[n].iloc[first]:.4g} (box [{lo:g}, {hi:g}])"
            for n, (lo, hi) in bounds.items()
            if n in frame and not lo <= frame[n].iloc[first] <= hi
        )
        raise InvalidParameterError(
            f"{int(outside.sum())} of {len(frame)} bearing queries of case {bearing_case.path.name} lie outside "
            f"the surrogate's training box (first: {detail}); narrow analysis.speeds or train on a wider dataset"
        )
    values = pred[list(COEFFICIENT_KEYS)].to_numpy(float)
    ecc = pred["eccentricity_ratio"].to_numpy(float)
    if not (np.isfinite(values).all() and np.isfinite(ecc).all()):
        raise InvalidParameterError(
            f"the surrogate predicted non-finite coefficients for case {bearing_case.path.name}"
        )
    n_speeds = len(speeds)
    n_samples = len(frame) // n_speeds
    k = values[:, :4].reshape(n_samples, n_speeds, 2, 2)
    c = values[:, 4:].reshape(n_samples, n_speeds, 2, 2)
    ecc = ecc.reshape(n_samples, n_speeds)
    outside = outside.reshape(n_samples, n_speeds)
    return [
        CoefficientTable(speeds, k[j], c[j], "surrogate", ecc[j], outside_training_box=outside[j])
        for j in range(n_samples)
    ]


__all__ = [
    "BearingCase",
    "CoefficientTable",
    "fixed_coefficients",
    "predict_coefficients",
    "read_bearing_case",
    "solve_coefficients",
    "surrogate_inputs",
]
