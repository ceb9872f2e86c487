"""A rotor-bearing study end to end: weight share, bearing coefficients, ROSS modal analysis, verdicts.

``analyze_rotor(spec)`` → :class:`RotorResult` (``to_dict()`` gives the JSON of ``hydrobearing rotor
--json``). Each hydrodynamic bearing is solved at every analysis speed under its load — the case's own, or
the rotor's weight share at its node when the case gives none — or predicted by its surrogate; ROSS then
gives the damped natural frequencies, log decrements and whirl per speed, the critical speeds (a forward
mode on the 1× line) and the stability threshold (the smallest log decrement through zero).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from .bearings import (
    BearingCase,
    CoefficientTable,
    fixed_coefficients,
    predict_coefficients,
    read_bearing_case,
    solve_coefficients,
)
from .modal import (
    Campbell,
    ModeSet,
    campbell,
    check_within,
    critical_speeds,
    modes_at,
    needs_margin,
    one_blas_thread,
    separation_margins,
    stability_threshold,
)
from .model import RotorMatrices, rotor_matrices
from .spec import COEFFICIENT_KEYS, RotorSpec
from .weight import rotor_mass, weight_share

#: API 684's separation margin as the issue states it: a critical speed within ±15 % of the running speed.
API684_MARGIN = 0.15


def load_surrogate(uri: str) -> Any:
    """A surrogate predictor from a directory or MLflow URI (``hydrobearing.surrogates.load``)."""
    from .. import surrogates

    return surrogates.load(uri)


@dataclass(frozen=True, eq=False)
class BearingReport:
    """One bearing of the rotor: where it sits, what load its film carries and its K, C per speed.

    load : N carried by the film (None for fixed coefficients); weight_share : N, this support's share of
    the rotor's weight; load_given : the case gave its own load (then ``load − weight_share`` is reported).
    """

    node: int
    source: str
    table: CoefficientTable
    weight_share: float
    load: float | None = None
    load_given: bool = False
    case: str | None = None

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {"node": self.node, "source": self.source, "case": self.case}
        d["load"] = self.load
        d["weight_share"] = self.weight_share
        d["load_given"] = self.load_given
        d["load_minus_weight_share"] = None if self.load is None else self.load - self.weight_share
        ecc = self.table.eccentricity_ratio
        d["eccentricity_ratio"] = None if ecc is None else ecc.tolist()
        d.update({k: v.tolist() for k, v in self.table.arrays().items()})
        if self.table.outside_training_box is not None:
            d["outside_training_box"] = self.table.outside_training_box.tolist()
        return d


def bearing_cases(spec: RotorSpec, shares: Sequence[float] | None = None) -> list[BearingCase | None]:
    """Each hydrodynamic bearing's case with its load settled (None for fixed bearings)."""
    shares = weight_share(spec) if shares is None else shares
    return [
        read_bearing_case(b.case, float(w), f"bearings[{k}]") if b.hydrodynamic else None
        for k, (b, w) in enumerate(zip(spec.bearings, shares, strict=True))
    ]


def bearing_reports(
    spec: RotorSpec,
    *,
    cases: Sequence[BearingCase | None] | None = None,
    shares: Sequence[float] | None = None,
    solver: bool = False,
    predictors: Mapping[str, Any] | None = None,
    overrides: Mapping[str, float] | None = None,
    allow_outside: bool = False,
) -> list[BearingReport]:
    """K and C of every bearing at the analysis speeds.

    A case bearing with a ``surrogate`` is predicted by it unless ``solver``; otherwise it is solved.
    ``predictors`` maps a surrogate address to an already loaded predictor; ``overrides`` sets inputs
    (``INPUT_PATHS`` names: clearance, viscosity, …) of every hydrodynamic bearing.
    """
    shares = weight_share(spec) if shares is None else shares
    cases = bearing_cases(spec, shares) if cases is None else cases
    speeds = spec.analysis.speeds
    reports = []
    for b, w, bc in zip(spec.bearings, shares, cases, strict=True):
        if bc is None:
            table = fixed_coefficients(b.stiffness, b.damping, speeds)
            reports.append(BearingReport(b.node, "fixed", table, float(w)))
            continue
        if b.surrogate is not None and not solver:
            predictor = (predictors or {}).get(b.surrogate) or load_surrogate(b.surrogate)
            frame = None if not overrides else pd.DataFrame({k: [v] for k, v in overrides.items()})
            table = predict_coefficients(predictor, bc, speeds, frame, allow_outside=allow_outside)[0]
        else:
            table = solve_coefficients(bc, speeds, overrides)
        reports.append(BearingReport(b.node, table.source, table, float(w), bc.load, bc.load_given, str(b.case)))
    return reports


@dataclass(frozen=True, eq=False)
class RotorVerdict:
    """What one rotor (one set of bearing coefficients) gives: Campbell table, critical speeds, threshold,
    the modes at the running speed, and the work it took (s)."""

    campbell: Campbell
    criticals: tuple[dict[str, Any], ...]
    threshold: float | None
    stability: str
    running: ModeSet
    ross_time: float

    @property
    def critical_speeds(self) -> list[float]:
        return [c["speed"] for c in self.criticals]


def rotor_verdict(
    spec: RotorSpec,
    tables: Sequence[CoefficientTable],
    *,
    speeds: Sequence[float] | None = None,
    matrices: RotorMatrices | None = None,
) -> RotorVerdict:
    """The modal analysis of the rotor with ``tables`` at ``speeds`` (default: the analysis speeds) and at
    the running speed; refuses speeds outside the coefficients' speed range.

    ``matrices``: ROSS's shaft and disk matrices of ``spec`` (:func:`~hydrobearing.rotor.model.rotor_matrices`),
    built here when not given; a study of many rotors passes them once.
    """
    speeds = spec.analysis.speeds if speeds is None else np.asarray(speeds, float)
    for t in tables:
        check_within(speeds, t.speeds)
        check_within([spec.analysis.running_speed], t.speeds, "analysis.running_speed")
    t0 = time.perf_counter()
    rotor = (rotor_matrices(spec) if matrices is None else matrices).with_bearings(spec, tables)
    with one_blas_thread():
        table = campbell(rotor, speeds, spec.analysis.modes)
        running = modes_at(rotor, spec.analysis.running_speed, spec.analysis.modes)
    threshold, verdict = stability_threshold(table)
    return RotorVerdict(table, tuple(critical_speeds(table)), threshold, verdict, running, time.perf_counter() - t0)


@dataclass(frozen=True, eq=False)
class RotorResult:
    """A rotor study: the bearings (loads, K, C per speed), the ROSS verdict and timings (s)."""

    spec: RotorSpec
    bearings: tuple[BearingReport, ...]
    verdict: RotorVerdict
    timings: Mapping[str, float] = field(default_factory=dict)
    notes: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        """The JSON of ``hydrobearing rotor --json`` (SI: rad/s, N, N/m, N·s/m)."""
        v, spec = self.verdict, self.spec
        running = spec.analysis.running_speed
        criticals = v.critical_speeds
        margins = separation_margins(criticals, running)
        applies = [needs_margin(c) for c in v.criticals]
        return {
            "name": spec.name,
            "rotor_mass": rotor_mass(spec),
            "speeds": v.campbell.speeds.tolist(),
            "natural_frequencies": v.campbell.damped.tolist(),
            "log_decrements": v.campbell.log_decrement.tolist(),
            "whirl": [list(w) for w in v.campbell.whirl],
            "critical_speeds": criticals,
            "critical_speed_modes": [c["mode"] for c in v.criticals],
            "critical_speed_log_decrements": [c["log_decrement"] for c in v.criticals],
            # π / δ at the crossing; null where δ <= 0 (an unstable mode: unbounded amplification).
            "critical_speed_amplification_factors": [
                c["amplification_factor"] if math.isfinite(c["amplification_factor"]) else None for c in v.criticals
            ],
            "api684_margin_applies": applies,
            "stability_threshold_speed": v.threshold,
            "stability": v.stability,
            "running_speed": running,
            "running_natural_frequencies": v.running.damped.tolist(),
            "running_log_decrements": v.running.log_decrement.tolist(),
            "running_whirl": list(v.running.whirl),
            "min_log_decrement_running": float(v.running.log_decrement.min()),
            "separation_margins": margins,
            "api684_margin": API684_MARGIN,
            # API 684: only modes with an amplification factor >= 2.5 need the separation margin.
            "critical_within_api684_margin": any(m < API684_MARGIN for m, a in zip(margins, applies, strict=True) if a),
            "bearings": [b.to_dict() for b in self.bearings],
            "coefficient_names": list(COEFFICIENT_KEYS),
            "timings_s": dict(self.timings),
            "eigen_solves": v.campbell.eigen_solves + 1,
            "notes": list(self.notes),
        }


def analyze_rotor(
    spec: RotorSpec,
    *,
    solver: bool = False,
    predictors: Mapping[str, Any] | None = None,
    progress: Callable[[str], None] | None = None,
) -> RotorResult:
    """Weight share, bearing coefficients at every analysis speed, then the ROSS modal analysis.

    Raises
    ------
    InvalidParameterError
        A bad rotor or case, a surrogate query outside its training box, too many modes asked.
    HydrobearingError
        A bearing that cannot carry its load at some speed (the message names the case and speed).
    """
    say = progress or (lambda _msg: None)
    t0 = time.perf_counter()
    shares = weight_share(spec)
    cases = bearing_cases(spec, shares)
    say(f"bearings: {sum(c is not None for c in cases)} hydrodynamic, {len(spec.analysis.speeds)} speeds")
    reports = bearing_reports(spec, cases=cases, shares=shares, solver=solver, predictors=predictors)
    t_bearings = time.perf_counter() - t0
    say(f"bearing coefficients in {t_bearings:.3g} s; modal analysis (ROSS)")
    verdict = rotor_verdict(spec, [r.table for r in reports])
    notes = []
    for k, r in enumerate(reports):
        if r.load_given:
            notes.append(
                f"bearings[{k}] (node {r.node}): its case gives load {r.load:.6g} N; the rotor's weight share "
                f"there is {r.weight_share:.6g} N (difference {r.load - r.weight_share:+.6g} N)"
            )
    timings = {"bearings": t_bearings, "ross": verdict.ross_time, "total": time.perf_counter() - t0}
    return RotorResult(spec, tuple(reports), verdict, timings, tuple(notes))
