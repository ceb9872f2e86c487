"""Evaluators: map a batch of input samples to the study's outputs, by a surrogate or by the solver.

Both return an :class:`Evaluation` with the same columns (``spec.OUTPUTS`` that the evaluator provides,
dimensional SI), so nothing above cares which one ran. The surrogate evaluator refuses samples outside
its training box unless told otherwise (then they are flagged); the solver evaluator records a failed
sample (no equilibrium, contact, no convergence) with its reason and never stops the study.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
import pandas as pd

from ..errors import InvalidParameterError
from ..runtime.executor import map_chunks
from .sampling import full_inputs, physical_inputs
from .spec import COEFFICIENTS, OUTPUTS, UQSpec


class Predictor(Protocol):
    """What ``hydrobearing.surrogates.load`` returns."""

    input_names: Sequence[str]
    output_names: Sequence[str]
    bounds: Mapping[str, tuple[float, float]]

    def predict(self, inputs: Any) -> pd.DataFrame: ...


@dataclass(frozen=True, eq=False)
class Evaluation:
    """Outputs of one batch.

    outputs : DataFrame, shape (n, k), the available ``OUTPUTS`` columns, SI (NaN where failed)
    inputs : DataFrame, shape (n, m), every input the evaluator used (uncertain and fixed)
    outside : ndarray of bool, shape (n,), sample outside the surrogate's training box
    failed : ndarray of bool, shape (n,), sample has no result
    reasons : tuple of str, one per sample ("" when ok)
    wall_time : float, s
    """

    outputs: pd.DataFrame
    inputs: pd.DataFrame
    outside: np.ndarray
    failed: np.ndarray
    reasons: tuple[str, ...]
    wall_time: float
    evaluator: str
    uncertainty: pd.DataFrame | None = None  # surrogate's own standard uncertainty, ``<output>_std`` columns
    solved: np.ndarray | None = None  # bool per sample: answered by the solver (``evaluator.refine``)

    def surrogate_error_share(self) -> pd.Series | None:
        """Per output, mean(σ_surrogate²) / var(output): how much of the spread the surrogate's own error
        could explain (None for an evaluator without error bars)."""
        if self.uncertainty is None:
            return None
        ok = ~self.failed
        share = {}
        for column in self.uncertainty.columns:
            name = column.removesuffix("_std")
            variance = float(np.var(self.outputs.loc[ok, name]))
            mean_sq = float(np.mean(self.uncertainty.loc[ok, column] ** 2))
            share[name] = mean_sq / variance if variance > 0 else float("inf")
        return pd.Series(share, name="surrogate_error_share")

    @property
    def n_failed(self) -> int:
        return int(np.count_nonzero(self.failed))

    @property
    def n_outside(self) -> int:
        return int(np.count_nonzero(self.outside))

    @property
    def n_solved(self) -> int:
        """Samples the solver answered because the surrogate's band was too wide (0 without refine)."""
        return 0 if self.solved is None else int(np.count_nonzero(self.solved))


def outside_box_counts(inputs: pd.DataFrame, bounds: Mapping[str, tuple[float, float]]) -> dict[str, int]:
    """Per input, the number of samples outside ``bounds[name] = (low, high)`` (ends included)."""
    counts = {}
    for name, (low, high) in bounds.items():
        if name in inputs.columns:
            v = inputs[name].to_numpy(dtype=float)
            counts[name] = int(np.count_nonzero((v < low) | (v > high)))
    return counts


def outside_box_mask(inputs: pd.DataFrame, bounds: Mapping[str, tuple[float, float]]) -> np.ndarray:
    mask = np.zeros(len(inputs), dtype=bool)
    for name, (low, high) in bounds.items():
        if name in inputs.columns:
            v = inputs[name].to_numpy(dtype=float)
            mask |= (v < low) | (v > high)
    return mask


@dataclass(frozen=True, eq=False)
class SurrogateEvaluator:
    """Evaluate samples with a surrogate predictor; inputs not uncertain come from the base case.

    ``allow_outside``: False refuses a batch with any sample outside the training box (an
    :class:`InvalidParameterError` with the count), True evaluates and flags them.
    ``batch_size`` bounds the memory of one ``predict`` call. ``refine``: a surrogate with error bars
    answers where its 95 % band is within ``tolerance`` (K/C term band / matrix max; None: the goal's 3 %)
    and the solver, with ``workers`` processes, elsewhere (:func:`hydrobearing.surrogates.refine.predict_or_solve`).
    """

    predictor: Predictor
    spec: UQSpec
    allow_outside: bool = False
    batch_size: int = 262144
    name: str = "surrogate"
    refine: bool = False
    tolerance: Any = None  # float (the K/C band), a surrogates.refine.Tolerance, or None (the goal's maximum)
    workers: int = 1

    def _predict(self, batch: pd.DataFrame) -> pd.DataFrame:
        if not self.refine:
            return self.predictor.predict(batch)
        from ..surrogates.refine import predict_or_solve

        return predict_or_solve(self.predictor, batch, self.tolerance, workers=self.workers)

    @property
    def input_names(self) -> tuple[str, ...]:
        return tuple(self.predictor.input_names)

    def __call__(self, samples: pd.DataFrame) -> Evaluation:
        t0 = time.perf_counter()
        inputs = full_inputs(self.spec, samples, self.input_names)
        bounds = dict(self.predictor.bounds)
        outside = outside_box_mask(inputs, bounds)
        n_out = int(np.count_nonzero(outside))
        if n_out and not self.allow_outside:
            counts = {k: v for k, v in outside_box_counts(inputs, bounds).items() if v}
            detail = ", ".join(f"{k}: {v} (box [{bounds[k][0]:g}, {bounds[k][1]:g}])" for k, v in counts.items())
            raise InvalidParameterError(
                f"{n_out} of {len(inputs)} samples lie outside the surrogate's training box ({detail}); "
                "narrow the distributions (e.g. truncnormal inside the box), train on a wider dataset, "
                "or set evaluator.allow_outside = true to evaluate them flagged"
            )
        parts = []
        for start in range(0, len(inputs), self.batch_size):
            parts.append(self._predict(inputs.iloc[start : start + self.batch_size]))
        pred = pd.concat(parts, ignore_index=True) if len(parts) > 1 else parts[0].reset_index(drop=True)
        if "outside_training_box" in pred.columns:
            outside = outside | pred["outside_training_box"].to_numpy(dtype=bool)
        if "outside_domain" in pred.columns:  # the general surrogate: its domain is one of the groups
            in_groups = pred["outside_domain"].to_numpy(dtype=bool)
            if in_groups.any() and not self.allow_outside:
                raise InvalidParameterError(
                    f"{int(in_groups.sum())} of {len(inputs)} samples lie outside the surrogate's trained domain "
                    f"{dict(self.predictor.bounds)} (groups S, L/D, F/R, m, d0/F, γ); narrow the distributions or "
                    "set evaluator.allow_outside = true to evaluate them flagged"
                )
            outside = outside | in_groups
        cols = [c for c in OUTPUTS if c in pred.columns]
        missing = [c for c in ("eccentricity_ratio", *COEFFICIENTS) if c not in cols]
        if missing:
            raise InvalidParameterError(f"the surrogate does not predict {', '.join(missing)}")
        outputs = pred[cols].astype(float).reset_index(drop=True)
        stds = [f"{c}_std" for c in cols if f"{c}_std" in pred.columns]
        uncertainty = pred[stds].astype(float).reset_index(drop=True) if stds else None
        failed = ~np.isfinite(outputs.to_numpy()).all(axis=1)
        reasons = tuple("non-finite prediction" if f else "" for f in failed) if failed.any() else ("",) * len(failed)
        solved = None
        if "source" in pred.columns:  # refined: the solver's rows, and its failures with their reasons
            source = pred["source"].to_numpy()
            solved = source == "solver"
            failed = failed | (source == "failed")
            reasons = tuple(str(pred["reason"].iloc[i]) if source[i] == "failed" else r for i, r in enumerate(reasons))
        return Evaluation(
            outputs=outputs,
            inputs=inputs.reset_index(drop=True),
            outside=outside,
            failed=failed,
            reasons=reasons,
            wall_time=time.perf_counter() - t0,
            evaluator=self.name,
            uncertainty=uncertainty,
            solved=solved,
        )


def _chunks(n: int, n_chunks: int) -> list[range]:
    size = max(1, -(-n // n_chunks))
    return [range(i, min(i + size, n)) for i in range(0, n, size)]


@dataclass(frozen=True, eq=False)
class SolverEvaluator:
    """Evaluate samples with the solver on the spec's base case.

    Each chunk of samples goes through the datasets layer's worker function
    (:func:`hydrobearing.datasets.evaluate.evaluate_chunk` with ``solve_sample``), so a UQ solve is the
    same computation, with the same failure records, as a dataset sample.

    ``workers``: local process pool size (1: in this process; None: the number of cores).
    ``scheduler``: a Dask distributed scheduler address; takes precedence over ``workers``.
    """

    spec: UQSpec
    workers: int | None = None
    scheduler: str | None = None
    name: str = "solver"

    def __call__(self, samples: pd.DataFrame) -> Evaluation:
        from ..datasets.evaluate import evaluate_chunk, solve_sample

        t0 = time.perf_counter()
        samples = physical_inputs(self.spec, samples.reset_index(drop=True))
        n = len(samples)
        workers = 1 if self.scheduler is None and n < 2 else (self.workers or os.cpu_count() or 1)
        # A few chunks per worker balance the load without paying a task per sample.
        chunks = _chunks(n, 4 * workers if (workers > 1 or self.scheduler) else 1)
        base = dict(self.spec.case)
        tasks = [
            (
                solve_sample,
                base,
                k,
                list(r),
                {c: samples[c].to_numpy()[r.start : r.stop].tolist() for c in samples.columns},
                False,
            )
            for k, r in enumerate(chunks)
        ]
        results = self._map(evaluate_chunk, tasks, workers)
        rows = [row for res in sorted(results, key=lambda r: r.index) for row in res.rows]
        frame = pd.DataFrame(rows)
        failed = (frame["status"] != "ok").to_numpy()
        reasons = tuple("" if ok else str(r) for ok, r in zip(~failed, frame["reason"], strict=True))
        cols = [c for c in OUTPUTS if c in frame.columns]
        outputs = frame[cols].astype(float)
        outputs.loc[failed, :] = np.nan
        return Evaluation(
            outputs=outputs.reset_index(drop=True),
            inputs=samples.copy(),
            outside=np.zeros(n, dtype=bool),
            failed=failed,
            reasons=reasons,
            wall_time=time.perf_counter() - t0,
            evaluator=self.name,
        )

    def _map(self, fn: Callable[..., Any], tasks: list[tuple], workers: int) -> list[Any]:
        # The datasets layer's runner is bound to its Parquet store, so this maps the same worker function
        # over the one shared executor.
        return map_chunks(fn, tasks, workers, self.scheduler)


def make_evaluator(
    spec: UQSpec,
    *,
    allow_outside: bool | None = None,
    predictor: Predictor | None = None,
    tracking_uri: str | None = None,
) -> SurrogateEvaluator | SolverEvaluator:
    """The evaluator the spec asks for (the surrogate is loaded with ``hydrobearing.surrogates.load``).

    ``allow_outside`` overrides ``spec.evaluator.allow_outside``; ``predictor`` skips loading the model;
    ``tracking_uri`` is the MLflow store of a ``models:/`` or ``runs:/`` model URI.
    """
    ev = spec.evaluator
    if ev.kind == "solver":
        return SolverEvaluator(spec, workers=ev.workers, scheduler=ev.scheduler)
    if predictor is None:
        from .. import surrogates

        predictor = surrogates.load(ev.model, tracking_uri=tracking_uri)
    check_base_case(predictor, spec, ev.model)
    allow = ev.allow_outside if allow_outside is None else allow_outside
    from ..surrogates.refine import can_resolve

    if ev.refine and not can_resolve(predictor):
        raise InvalidParameterError(
            f"evaluator.refine needs a surrogate with error bars saved with its training case (an ensemble); "
            f"{ev.model!r} is not one"
        )
    name = f"surrogate {ev.model}" + (" refined by the solver" if ev.refine else "")
    return SurrogateEvaluator(
        predictor,
        spec,
        allow_outside=allow,
        name=name,
        refine=ev.refine,
        tolerance=ev.tolerance,
        workers=ev.workers or 1,
    )


def check_base_case(predictor: Any, spec: UQSpec, model: Any = None) -> None:
    """Refuse a study whose base case the surrogate cannot represent, naming every difference.

    A surrogate answers for the bearing it was trained on; a study of another clearance, viscosity or bore
    through it would print the trained bearing's statistics. Predictors that cannot tell (no
    ``base_case_mismatch``, or no recorded training case) pass with a warning on stderr.
    """
    import sys

    mismatch = getattr(predictor, "base_case_mismatch", None)
    if mismatch is None:
        return
    try:
        differences = mismatch(spec.case)
    except InvalidParameterError as exc:
        if "records no training base case" not in str(exc):
            raise
        print(f"warning: the base case of the study is not checked against the surrogate: {exc}", file=sys.stderr)
        return
    if differences:
        raise InvalidParameterError(
            f"the study's base case is not the bearing the surrogate {model or ''} was trained on, in what it "
            f"cannot represent: {'; '.join(differences)}; use evaluator.kind = 'solver', or a surrogate trained "
            "on this bearing"
        )
