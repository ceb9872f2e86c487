"""Stochastic rotordynamics: each Monte Carlo sample's bearings in the rotor, through ROSS.

For every sample (the first ``rotor.n_samples``), each hydrodynamic bearing of the rotor file gets the
sample's uncertain inputs (the same draw for every bearing, except the ``rotor.independent`` ones: see
uq/rotor_spec.py) and its load (the case's, or the rotor's weight
share), K and C come at every analysis speed from the study's surrogate — one ``predict`` call for all
samples and speeds — or, on request, from the solver; ROSS's shaft and disk matrices, built once per
study, with each sample's bearings then give the Campbell table of that rotor (rotor/model.py).
Recorded per sample: the smallest log decrement of the kept modes at the running speed, the first critical
speeds (a forward mode on the 1× line) and the stability threshold (the smallest log decrement through
zero). Reported: their statistics with CLT intervals, and with Wilson intervals P(min log dec < 0) and
P(a critical speed within ±15 % of the running speed, API 684's separation margin, counting as API 684
does only the modes with an amplification factor π/δ ≥ 2.5), and a Campbell
diagram of the nominal rotor over the sampled 5–95 % band.
"""

from __future__ import annotations

import json
import sys
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ..datasets.spec import INPUT_PATHS
from ..errors import HydrobearingError, InvalidParameterError
from ..rotor.analysis import API684_MARGIN, bearing_cases, rotor_verdict
from ..rotor.bearings import fixed_coefficients, predict_coefficients, solve_coefficients
from ..rotor.modal import API684_MIN_AMPLIFICATION, needs_margin
from ..rotor.model import rotor_matrices
from ..rotor.spec import RotorSpec
from ..rotor.weight import weight_share
from .montecarlo import OutputStatistics, Probability, event_probability, output_statistics
from .rotor_spec import RotorStudySpec
from .sampling import physical_inputs

#: Critical speeds recorded per sample (the lowest ones in the speed range).
N_CRITICAL = 2
#: Quantiles of the sampled Campbell band.
BAND_QUANTILES = (0.05, 0.95)


@dataclass(frozen=True, eq=False)
class RotorStudyResult:
    """The rotor level of a UQ study.

    per_sample : DataFrame, one row per sample: ``min_log_decrement`` (at the running speed),
        ``critical_speed_1`` … (rad/s, NaN where none in range), ``threshold_speed`` (rad/s, NaN where the
        rotor is stable over the range), ``critical_within_margin``, ``failed``, ``reason``
    band : (speeds (n,), low (n, modes), high (n, modes)) damped frequencies, rad/s
    timings : s — ``bearings`` (coefficients of every sample), ``ross`` (rotor builds and modal analyses)
    """

    spec: RotorStudySpec
    rotor: RotorSpec
    per_sample: pd.DataFrame
    statistics: tuple[OutputStatistics, ...]
    probabilities: tuple[Probability, ...]
    nominal: Any
    band: tuple[np.ndarray, np.ndarray, np.ndarray]
    evaluator: str
    timings: Mapping[str, float] = field(default_factory=dict)
    notes: tuple[str, ...] = ()

    def metrics(self) -> dict[str, float]:
        """Flat metrics for MLflow (``rotor.<output>.<stat>``, ``rotor.P.<event>``, times)."""
        m: dict[str, float] = {"rotor.n_samples": float(len(self.per_sample))}
        m["rotor.n_failed"] = float(self.per_sample["failed"].sum())
        for s in self.statistics:
            for k in ("mean", "std", "q05", "q50", "q95"):
                m[f"rotor.{s.name}.{k}"] = getattr(s, k)
        for p in self.probabilities:
            m[f"rotor.P.{p.name}"] = p.probability
            m[f"rotor.P.{p.name}.ci_high"] = p.ci[1]
        m.update({f"rotor.time_{k}_s": v for k, v in self.timings.items()})
        return {k: float(v) for k, v in m.items() if np.isfinite(v)}

    def summary(self) -> dict[str, Any]:
        return {
            "rotor_file": str(self.spec.file),
            "running_speed": self.spec.running_speed,
            "evaluator": self.evaluator,
            "n_samples": len(self.per_sample),
            "n_failed": int(self.per_sample["failed"].sum()),
            "nominal_stability_threshold_speed": self.nominal.threshold,
            "nominal_critical_speeds": self.nominal.critical_speeds,
            "statistics": [s.to_dict() for s in self.statistics],
            "probabilities": [p.to_dict() for p in self.probabilities],
            "timings_s": dict(self.timings),
            "notes": list(self.notes),
        }


def _overrides(samples: pd.DataFrame) -> pd.DataFrame:
    return samples[[c for c in samples.columns if c in INPUT_PATHS]].reset_index(drop=True)


def bearing_samples(spec: Any, samples: pd.DataFrame, k: int) -> pd.DataFrame:
    """The samples bearing ``k`` of the rotor sees: the study's, with each ``rotor.independent`` input
    taken from a permutation of the samples of its own (seeded by the study's seed and ``k``) for k ≥ 1."""
    names = spec.rotor.independent
    if k == 0 or not names:
        return samples
    perm = np.random.default_rng([spec.seed, k]).permutation(len(samples))
    out = samples.copy()
    for name in names:
        out[name] = samples[name].to_numpy()[perm]
    return out


def _progress(total: int, enabled: bool):
    try:
        from tqdm import tqdm
    except ImportError:  # pragma: no cover - tqdm comes with the data extra
        return None
    return tqdm(total=total, desc="rotor samples", unit="rotor", file=sys.stderr, disable=not enabled)


def run_rotor_study(
    spec: Any, evaluator: Any, samples: pd.DataFrame, *, confidence: float | None = None, progress: bool = True
) -> RotorStudyResult:
    """The rotor level of the UQ study ``spec`` (a ``UQSpec`` with ``rotor``) on its ``samples``.

    ``evaluator`` is the study's bearing evaluator: its ``predictor`` (a surrogate) gives the coefficients
    unless ``rotor.evaluator = "solver"``. A sample whose bearings cannot be evaluated (outside the
    surrogate's box, no equilibrium) is recorded as failed with its reason and left out of the statistics.
    """
    study: RotorStudySpec = spec.rotor
    rotor = study.rotor()
    confidence = spec.confidence if confidence is None else confidence
    n = len(samples) if study.n_samples is None else min(study.n_samples, len(samples))
    samples = samples.iloc[:n].reset_index(drop=True)
    predictor = getattr(evaluator, "predictor", None)
    kind = study.evaluator or ("surrogate" if predictor is not None else "solver")
    if kind == "surrogate" and predictor is None:
        raise InvalidParameterError("rotor.evaluator = 'surrogate' needs a surrogate [evaluator] in the UQ spec")
    allow_outside = bool(getattr(evaluator, "allow_outside", False))
    speeds = rotor.analysis.speeds
    per_bearing = [bearing_samples(spec, samples, k) for k in range(len(rotor.bearings))]
    physical = [physical_inputs(spec, s) for s in per_bearing]
    overrides = [_overrides(p) for p in physical]
    notes = []
    # Bearing 0 sees the study's own samples (bearing_samples), so its inputs stand for the study's.
    extra = [c for c in physical[0].columns if c not in overrides[0].columns]
    if extra:
        notes.append(f"rotor level: inputs {', '.join(extra)} do not reach the rotor's bearings")
    if study.independent:
        notes.append(
            f"rotor level: {', '.join(study.independent)} drawn for each bearing on its own; the others shared"
        )

    t0 = time.perf_counter()
    shares = weight_share(rotor)
    cases = bearing_cases(rotor, shares)
    # tables[k][j]: bearing k, sample j (None where the sample failed).
    tables: list[list[Any]] = []
    reasons = [""] * n
    for b, bc, frame in zip(rotor.bearings, cases, overrides, strict=True):
        if bc is None:
            tables.append([fixed_coefficients(b.stiffness, b.damping, speeds)] * n)
        elif kind == "surrogate":
            tables.append(predict_coefficients(predictor, bc, speeds, frame, allow_outside=allow_outside))
        else:
            column = []
            for j in range(n):
                try:
                    column.append(solve_coefficients(bc, speeds, frame.iloc[j].to_dict()))
                except HydrobearingError as exc:
                    column.append(None)
                    reasons[j] = reasons[j] or f"bearing at node {b.node}: {exc}"
            tables.append(column)
    nominal_tables = [
        fixed_coefficients(b.stiffness, b.damping, speeds)
        if bc is None
        else (
            predict_coefficients(predictor, bc, speeds, allow_outside=allow_outside)[0]
            if kind == "surrogate"
            else solve_coefficients(bc, speeds)
        )
        for b, bc in zip(rotor.bearings, cases, strict=True)
    ]
    t_bearings = time.perf_counter() - t0

    t1 = time.perf_counter()
    # ROSS's shaft and disk matrices once for the study; each sample adds its bearings (rotor/model.py).
    matrices = rotor_matrices(rotor)
    nominal = rotor_verdict(rotor, nominal_tables, matrices=matrices)
    min_ld = np.full(n, np.nan)
    crit = np.full((n, N_CRITICAL), np.nan)
    threshold = np.full(n, np.nan)
    near = np.zeros(n, bool)
    below = np.zeros(n, bool)  # unstable already at the lowest analysis speed: threshold below the range
    damped = np.full((n, len(speeds), rotor.analysis.modes), np.nan)
    bar = _progress(n, progress)
    running = study.running_speed
    for j in range(n):
        if not reasons[j]:
            try:
                v = rotor_verdict(rotor, [t[j] for t in tables], matrices=matrices)
                min_ld[j] = float(v.running.log_decrement.min())
                cs = v.critical_speeds
                crit[j, : min(N_CRITICAL, len(cs))] = cs[:N_CRITICAL]
                near[j] = any(
                    abs(c["speed"] - running) <= API684_MARGIN * running for c in v.criticals if needs_margin(c)
                )
                threshold[j] = np.nan if v.threshold is None else v.threshold
                damped[j] = v.campbell.damped
                below[j] = v.threshold is None and v.campbell.min_log_decrement[0] < 0
            except HydrobearingError as exc:
                reasons[j] = f"modal analysis: {exc}"
        if bar is not None:
            bar.update(1)
    if bar is not None:
        bar.close()
    t_ross = time.perf_counter() - t1

    failed = np.array([bool(r) for r in reasons])
    per = pd.DataFrame({"min_log_decrement": min_ld})
    for i in range(N_CRITICAL):
        per[f"critical_speed_{i + 1}"] = crit[:, i]
    per["threshold_speed"] = threshold
    per["critical_within_margin"] = near
    per["unstable_below_range"] = below
    for k, frame in enumerate(per_bearing):
        for name in study.independent:
            per[f"{name}_bearing{k}"] = frame[name].to_numpy()
    per["failed"] = failed
    per["reason"] = reasons
    ok = ~failed
    stats = [output_statistics("min_log_decrement", min_ld[ok], confidence)]
    for i in range(N_CRITICAL):
        c = crit[ok, i]
        stats.append(output_statistics(f"critical_speed_{i + 1}", c, confidence))
        if np.isnan(c).any():
            notes.append(
                f"critical_speed_{i + 1}: {int(np.isnan(c).sum())} of {int(ok.sum())} samples have none in "
                f"{speeds[0]:g}…{speeds[-1]:g} rad/s; its statistics are over the others"
            )
    stats.append(output_statistics("threshold_speed", threshold[ok], confidence))
    n_stable = int((np.isnan(threshold) & ~below)[ok].sum())
    if n_stable:
        notes.append(
            f"threshold_speed: {n_stable} of {int(ok.sum())} samples are stable over the whole speed range; "
            "its statistics are over the others"
        )
    if below[ok].any():
        notes.append(
            f"threshold_speed: {int(below[ok].sum())} samples are unstable already at {speeds[0]:g} rad/s "
            "(threshold below the range): left out of its statistics, counted in threshold_in_range"
        )
    probs = [
        event_probability(
            "min_log_decrement_negative",
            min_ld < 0,
            ok,
            description=f"min log decrement < 0 at {running:g} rad/s",
            confidence=confidence,
        ),
        event_probability(
            "critical_within_api684_margin",
            near,
            ok,
            description=f"a critical speed (amplification factor >= {API684_MIN_AMPLIFICATION:g}) within "
            f"±{100 * API684_MARGIN:.0f} % of {running:g} rad/s (API 684)",
            confidence=confidence,
        ),
        event_probability(
            "threshold_in_range",
            np.isfinite(threshold) | below,
            ok,
            description=f"a stability threshold below {speeds[-1]:g} rad/s",
            confidence=confidence,
        ),
    ]
    if failed.any():
        notes.append(f"rotor level: {int(failed.sum())} of {n} samples failed and are left out")
    band = (
        np.asarray(speeds, float),
        np.nanquantile(damped[ok], BAND_QUANTILES[0], axis=0) if ok.any() else damped[0],
        np.nanquantile(damped[ok], BAND_QUANTILES[1], axis=0) if ok.any() else damped[0],
    )
    timings = {"bearings": t_bearings, "ross": t_ross, "total": time.perf_counter() - t0}
    return RotorStudyResult(study, rotor, per, tuple(stats), tuple(probs), nominal, band, kind, timings, tuple(notes))


def write_rotor_report(result: RotorStudyResult, outdir: str | Path) -> dict[str, Path]:
    """``rotor_samples.csv``, ``rotor_statistics.csv``, ``rotor_probabilities.csv``, ``rotor_summary.json``,
    ``rotor_campbell.png`` (nominal rotor over the sampled band) in ``outdir``; returns role → path."""
    from ..rotor.plots import campbell_figure

    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    paths = {
        "rotor_samples": out / "rotor_samples.csv",
        "rotor_statistics": out / "rotor_statistics.csv",
        "rotor_probabilities": out / "rotor_probabilities.csv",
        "rotor_summary": out / "rotor_summary.json",
    }
    result.per_sample.to_csv(paths["rotor_samples"], index=False)
    pd.DataFrame([s.to_dict() for s in result.statistics]).to_csv(paths["rotor_statistics"], index=False)
    pd.DataFrame([p.to_dict() for p in result.probabilities]).to_csv(paths["rotor_probabilities"], index=False)
    paths["rotor_summary"].write_text(json.dumps(_finite(result.summary()), indent=1, allow_nan=False))
    v = result.nominal
    paths["rotor_campbell"] = campbell_figure(
        v.campbell,
        out / "rotor_campbell.png",
        running_speed=result.spec.running_speed,
        threshold=v.threshold,
        criticals=v.critical_speeds,
        title=f"{result.rotor.name or 'rotor'}: nominal Campbell diagram, {len(result.per_sample)} sampled rotors "
        f"(5–95 % band)",
        band=result.band,
    )
    return paths


def rotor_markdown(result: RotorStudyResult, table: Any) -> list[str]:
    """Lines of the report's rotor section; ``table`` formats a DataFrame as Markdown."""
    conf = round(100 * result.statistics[0].confidence) if hasattr(result.statistics[0], "confidence") else 95
    lines = ["", f"## Rotor level ({result.evaluator}, {len(result.per_sample)} rotors)", ""]
    lines.append(f"- rotor: {result.spec.file}; running speed {result.spec.running_speed:g} rad/s")
    lines.append(f"- time: bearings {result.timings['bearings']:.3g} s, ROSS {result.timings['ross']:.3g} s")
    for note in result.notes:
        lines.append(f"- note: {note}")
    stats = pd.DataFrame([s.to_dict() for s in result.statistics])
    cols = [c for c in ("name", "mean", "mean_ci_low", "mean_ci_high", "std", "q05", "q50", "q95") if c in stats]
    lines += ["", f"Statistics ({conf} % intervals):", "", table(stats[cols])]
    probs = pd.DataFrame([p.to_dict() for p in result.probabilities])
    lines += ["", "Probabilities (Wilson intervals):", ""]
    lines.append(table(probs[["name", "description", "count", "n", "probability", "ci_low", "ci_high"]]))
    lines += ["", "Figure: rotor_campbell.png"]
    return lines


def _finite(obj: Any) -> Any:
    if isinstance(obj, Mapping):
        return {str(k): _finite(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_finite(v) for v in obj]
    if isinstance(obj, (float, np.floating)):
        return float(obj) if np.isfinite(obj) else None
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, Path):
        return str(obj)
    return obj
