"""A UQ study end to end: sample, evaluate, statistics, thresholds, Sobol, ROSS export, report, MLflow.

``run_uq(spec)`` returns a :class:`UQResult`; ``write_report(result, outdir)`` writes its tables and
figures; ``compare_evaluators`` checks a surrogate study against a solver study on the same samples.
"""

from __future__ import annotations

import json
import math
import tempfile
import time
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ..errors import InvalidParameterError, StudyError
from .evaluators import Evaluation, SurrogateEvaluator, make_evaluator
from .export import RossExport, ross_export, save_ross_export
from .montecarlo import OutputStatistics, Probability, output_statistics
from .sampling import sample_inputs
from .sobol import SobolIndices, pce_fit_indices, saltelli_indices
from .spec import UQSpec
from .thresholds import threshold_probabilities

#: Largest number of Monte Carlo samples used for the PCE regression of the Sobol indices (cost: lstsq).
PCE_FIT_MAX_SAMPLES = 20000


@dataclass(frozen=True, eq=False)
class UQResult:
    """Everything a study produced.

    samples : DataFrame (n, d), the uncertain inputs
    evaluation : Evaluation, the outputs and their flags (outside box, failed)
    statistics : per output, over the valid samples
    probabilities : threshold events with Wilson intervals
    sobol : Sobol index sets (Saltelli MC, PCE from the surrogate's coefficients, PCE fit), may be empty
    export : ROSS export, when the spec asks for it
    notes : what the reader must know (samples left out, indices not computed and why)
    wall_time : s, whole study; ``run_id``: the MLflow run, when tracked
    """

    spec: UQSpec
    samples: pd.DataFrame
    evaluation: Evaluation
    statistics: tuple[OutputStatistics, ...]
    probabilities: tuple[Probability, ...]
    sobol: tuple[SobolIndices, ...] = ()
    export: RossExport | None = None
    notes: tuple[str, ...] = ()
    wall_time: float = 0.0
    run_id: str | None = None
    report_dir: Path | None = None
    timings: Mapping[str, float] = field(default_factory=dict)
    rotor: Any = None  # RotorStudyResult of the [rotor] table (uq/rotor.py)

    @property
    def valid(self) -> np.ndarray:
        """Samples that enter the statistics: not failed."""
        return ~self.evaluation.failed

    def statistics_table(self) -> pd.DataFrame:
        """One row per output; with a surrogate that carries error bars, ``surrogate_error_share`` =
        mean(σ_surrogate²) / var(output), the share of the output's spread its own error could explain."""
        table = pd.DataFrame([s.to_dict() for s in self.statistics])
        share = self.evaluation.surrogate_error_share()
        if share is not None and len(table):
            table["surrogate_error_share"] = [float(share.get(n, np.nan)) for n in table["name"]]
        return table

    def probabilities_table(self) -> pd.DataFrame:
        return pd.DataFrame([p.to_dict() for p in self.probabilities])

    def sobol_table(self) -> pd.DataFrame:
        if not self.sobol:
            return pd.DataFrame(columns=["output", "input", "method", "first", "total"])
        return pd.concat([s.table() for s in self.sobol], ignore_index=True)

    def summary(self) -> dict[str, Any]:
        ev = self.evaluation
        return {
            "name": self.spec.name,
            "evaluator": ev.evaluator,
            "n_samples": len(self.samples),
            "sampling": self.spec.sampling,
            "seed": self.spec.seed,
            "n_valid": int(self.valid.sum()),
            "n_failed": ev.n_failed,
            "n_outside_training_box": ev.n_outside,
            "n_solved_by_solver": ev.n_solved,
            "evaluation_time_s": ev.wall_time,
            "wall_time_s": self.wall_time,
            "timings_s": dict(self.timings),
            "notes": list(self.notes),
            "run_id": self.run_id,
            "surrogate_error_share": None if (share := ev.surrogate_error_share()) is None else share.to_dict(),
        }


def _surrogate_pce_indices(evaluator: Any) -> SobolIndices | None:
    """Indices from a PCE surrogate's own coefficients, when it has them (None for a network).

    ``hydrobearing.surrogates`` returns a long table (``output``, ``target``, ``input``, ``first``,
    ``total``) for its *learned targets* (``kxx_bar`` for ``kxx`` when it learns dimensionless groups) and
    for inputs uniform over its training box (log-uniform for its log inputs): a different distribution
    from the study's, so these indices are reported beside the study's, not in place of them.
    """
    predictor = getattr(evaluator, "predictor", None)
    method = getattr(predictor, "sobol_indices", None)
    if method is None:
        return None
    try:
        table = method()
    except InvalidParameterError:
        return None  # not a PCE
    if not isinstance(table, pd.DataFrame) or not {"input", "first", "total"} <= set(table.columns):
        raise InvalidParameterError(
            "the surrogate's sobol_indices() must return a table with input, first, total columns; "
            f"got {type(table).__name__}"
        )
    key = "target" if "target" in table.columns else "output"
    inputs = tuple(dict.fromkeys(table["input"]))
    targets = tuple(dict.fromkeys(table[key]))
    first = table.pivot(index="input", columns=key, values="first").loc[list(inputs), list(targets)]
    total = table.pivot(index="input", columns=key, values="total").loc[list(inputs), list(targets)]
    return SobolIndices(
        inputs,
        targets,
        first.to_numpy(float),
        total.to_numpy(float),
        method="pce-surrogate",
        note="from the PCE surrogate's coefficients, for its learned targets and inputs uniform over its "
        "training box (log-uniform for log inputs), not the study's distribution",
    )


def run_uq(
    spec: UQSpec,
    *,
    evaluator: Any = None,
    predictor: Any = None,
    allow_outside: bool | None = None,
    outdir: str | Path | None = None,
    tracking: bool | None = None,
    tracking_uri: str | None = None,
) -> UQResult:
    """Run the study ``spec`` describes.

    Parameters
    ----------
    spec : UQSpec
    evaluator : callable, optional
        Use this evaluator instead of the spec's (e.g. an already loaded ``SurrogateEvaluator``).
    predictor : object, optional
        A loaded surrogate predictor for the spec's surrogate evaluator (skips loading ``evaluator.model``).
    allow_outside : bool, optional
        Override ``spec.evaluator.allow_outside``.
    outdir : path, optional
        Write the report there (see :func:`write_report`); with tracking on and no ``outdir``, the report
        is written to a temporary folder and logged.
    tracking : bool, optional
        Override ``spec.tracking.enabled``: log the study as an MLflow run (spec, statistics, figures).
    tracking_uri : str, optional
        Override ``spec.tracking.uri``.

    Raises
    ------
    InvalidParameterError
        Samples outside the surrogate's training box (unless allowed), samples outside a parameter's
        physical range, or a study whose inputs the evaluator cannot take.
    """
    t_start = time.perf_counter()
    timings: dict[str, float] = {}
    track = spec.tracking.enabled if tracking is None else tracking
    if track:
        from .. import tracking as tracking_module

        tracking_module.check_store(tracking_uri or spec.tracking.uri)  # before any sample is evaluated
    if evaluator is None:
        evaluator = make_evaluator(
            spec,
            allow_outside=allow_outside,
            predictor=predictor,
            tracking_uri=tracking_uri or spec.tracking.uri,
        )
    notes: list[str] = []

    t = time.perf_counter()
    samples = sample_inputs(spec)
    timings["sampling"] = time.perf_counter() - t
    evaluation = evaluator(samples)
    timings["evaluation"] = evaluation.wall_time
    outputs = evaluation.outputs
    if spec.outputs is not None:
        missing = [o for o in spec.outputs if o not in outputs.columns]
        if missing:
            raise InvalidParameterError(f"the evaluator does not provide outputs {', '.join(missing)}")
        names = list(spec.outputs)
    else:
        names = list(outputs.columns)
    valid = ~evaluation.failed
    if evaluation.n_failed:
        common = commonest_reasons(evaluation)
        if not valid.any():
            raise StudyError(
                f"all {len(samples)} samples failed, so the study has no statistics; commonest reasons: {common}"
            )
        notes.append(
            f"{evaluation.n_failed} of {len(samples)} samples failed and are left out of the statistics "
            f"(commonest reasons: {common})"
        )
    if evaluation.n_solved:
        notes.append(
            f"{evaluation.n_solved} of {len(samples)} samples were answered by the solver: the surrogate's 95 % "
            "band was wider than the tolerance there (evaluator.refine)"
        )
    if evaluation.n_outside:
        notes.append(
            f"{evaluation.n_outside} of {len(samples)} samples lie outside the surrogate's training box "
            "and were extrapolated (allowed by the spec); they are flagged in samples.parquet"
        )

    t = time.perf_counter()
    stats = tuple(output_statistics(o, outputs[o].to_numpy()[valid], spec.confidence) for o in names)
    probs = threshold_probabilities(spec, outputs, evaluation.inputs, valid)
    if "whirl_unstable" not in {p.name for p in probs}:
        notes.append(
            "whirl instability not evaluated: neither the samples nor the base case give the speed, "
            "or the load for the default rotor mass (set rotor_mass_per_bearing)"
        )
    if spec.thresholds.min_film_limit is not None and "min_film" not in outputs.columns:
        notes.append("min_film_limit is set but the evaluator gives no min_film: no probability for it")
    timings["statistics"] = time.perf_counter() - t

    sobol: list[SobolIndices] = []
    if spec.sobol is not None and spec.sobol.enabled:
        t = time.perf_counter()
        sobol.extend(_sobol(spec, evaluator, samples, outputs, valid, names, notes))
        timings["sobol"] = time.perf_counter() - t

    export = None
    if spec.export is not None:
        t = time.perf_counter()
        export = ross_export(evaluator, samples.iloc[: spec.export.n_samples], spec.export.speeds)
        timings["export"] = time.perf_counter() - t

    # --- [rotor]: the sampled bearings in the rotor, through ROSS (uq/rotor.py) ---
    rotor = None
    if spec.rotor is not None:
        from .rotor import run_rotor_study

        t = time.perf_counter()
        rotor = run_rotor_study(spec, evaluator, samples)
        timings["rotor"] = time.perf_counter() - t
        notes.extend(rotor.notes)
    # --- end [rotor] ---

    result = UQResult(
        spec=spec,
        samples=samples,
        evaluation=evaluation,
        statistics=stats,
        probabilities=probs,
        sobol=tuple(sobol),
        export=export,
        notes=tuple(notes),
        wall_time=time.perf_counter() - t_start,
        timings=timings,
        rotor=rotor,
    )
    if outdir is not None or track:
        folder = Path(outdir) if outdir is not None else Path(tempfile.mkdtemp(prefix="hydrobearing-uq-"))
        write_report(result, folder)
        result = replace(result, report_dir=folder)
        if track:
            run_id = log_study(result, folder, tracking_uri or spec.tracking.uri)
            result = replace(result, run_id=run_id)
            # The summary on disk carries the run id too.
            (folder / "summary.json").write_text(json.dumps(_jsonable(result.summary()), indent=1))
    return result


#: Failure reasons quoted in a study's notes and errors, most frequent first.
_REASONS_SHOWN = 3


def commonest_reasons(evaluation: Evaluation) -> str:
    """``"12 × LoadCapacityError: …; 3 × not converged: …"``: the most frequent failure reasons of a batch."""
    from collections import Counter

    counts = Counter(r.split(":", 1)[0] for r, f in zip(evaluation.reasons, evaluation.failed, strict=True) if f)
    examples: dict[str, str] = {}
    for r, f in zip(evaluation.reasons, evaluation.failed, strict=True):
        if f:
            examples.setdefault(r.split(":", 1)[0], " ".join(r.split())[:160])
    return "; ".join(f"{n} × {examples[kind]}" for kind, n in counts.most_common(_REASONS_SHOWN))


def _sobol(
    spec: UQSpec,
    evaluator: Any,
    samples: pd.DataFrame,
    outputs: pd.DataFrame,
    valid: np.ndarray,
    names: list[str],
    notes: list[str],
) -> list[SobolIndices]:
    found = []
    if isinstance(evaluator, SurrogateEvaluator):
        # Saltelli MC on the surrogate in the study's distribution: N (d + 2) cheap evaluations.
        def func(x: pd.DataFrame) -> pd.DataFrame:
            ev = evaluator(x)
            return ev.outputs[names]

        found.append(
            saltelli_indices(
                func,
                spec.parameters,
                spec.sobol.n_base,
                seed=spec.seed + 7919,
                outputs=names,
                n_bootstrap=spec.sobol.n_bootstrap,
                confidence=spec.confidence,
            )
        )
        own = _surrogate_pce_indices(evaluator)
        if own is not None:
            found.append(own)
    else:
        notes.append(
            "Saltelli indices skipped for the solver evaluator (N (d + 2) solves); "
            "PCE-fit indices from the Monte Carlo samples instead"
        )
    n = min(int(valid.sum()), PCE_FIT_MAX_SAMPLES)
    idx = np.flatnonzero(valid)[:n]
    try:
        found.append(pce_fit_indices(samples.iloc[idx], outputs.iloc[idx][names], spec.parameters, order=4))
    except InvalidParameterError as exc:
        notes.append(f"PCE-fit Sobol indices not computed: {exc}")
    return found


def _jsonable(obj: Any) -> Any:
    if isinstance(obj, Mapping):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, (np.floating, float)):
        v = float(obj)
        return v if math.isfinite(v) else None
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist())
    if isinstance(obj, Path):
        return str(obj)
    return obj


def _si_unit(name: str) -> str:
    from ..names import INPUTS, OUTPUTS

    q = INPUTS.get(name) or OUTPUTS.get(name)
    return (q.unit or "–") if q is not None else "?"


def markdown_table(frame: pd.DataFrame, floatfmt: str = ".4g") -> str:
    """A DataFrame as a Markdown table (columns only; reset the index first to show it)."""
    cols = list(frame.columns)
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for _, row in frame.iterrows():
        cells = [format(v, floatfmt) if isinstance(v, (float, np.floating)) else str(v) for v in row]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def write_report(result: UQResult, outdir: str | Path) -> dict[str, Path]:
    """Write the study's tables, samples and figures to ``outdir`` (created).

    Files: ``summary.json``, ``statistics.csv``, ``probabilities.csv``, ``sobol.csv`` (when computed),
    ``samples.parquet`` (inputs, outputs, ``outside_training_box``, ``failed``, ``reason``),
    ``convergence.png``, ``histograms.png``, ``distributions/<output>.png`` (one per output, quantiles
    named), ``sobol.png``, ``ross_export.json|npz`` (when asked),
    ``report.md`` (the tables in Markdown), ``spec.json``.

    Returns
    -------
    dict
        File role -> path.
    """
    from .plots import plot_convergence, plot_distribution, plot_histograms, plot_sobol

    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    paths: dict[str, Path] = {}
    ev = result.evaluation
    names = [s.name for s in result.statistics]

    paths["summary"] = out / "summary.json"
    paths["summary"].write_text(json.dumps(_jsonable(result.summary()), indent=1))
    paths["spec"] = out / "spec.json"
    paths["spec"].write_text(json.dumps(_jsonable(result.spec.source), indent=1, default=str))
    stats = result.statistics_table()
    paths["statistics"] = out / "statistics.csv"
    stats.to_csv(paths["statistics"], index=False)
    probs = result.probabilities_table()
    paths["probabilities"] = out / "probabilities.csv"
    probs.to_csv(paths["probabilities"], index=False)
    sobol = result.sobol_table()
    if len(sobol):
        paths["sobol"] = out / "sobol.csv"
        sobol.to_csv(paths["sobol"], index=False)

    frame = pd.concat([ev.inputs, ev.outputs], axis=1)
    frame["outside_training_box"] = ev.outside
    frame["failed"] = ev.failed
    frame["reason"] = list(ev.reasons)
    paths["samples"] = out / "samples.parquet"
    frame.to_parquet(paths["samples"], index=False)

    valid_outputs = ev.outputs.loc[result.valid, names]
    paths["convergence"] = plot_convergence(valid_outputs, out / "convergence.png")
    paths["histograms"] = plot_histograms(valid_outputs, out / "histograms.png")
    for name in names:
        paths[f"distribution_{name}"] = plot_distribution(
            name, valid_outputs[name].to_numpy(dtype=float), out / "distributions" / f"{name}.png"
        )
    if result.sobol:
        # Only index sets in the study's own distribution share the plot's axes (same inputs).
        same = [s for s in result.sobol if s.inputs == result.sobol[0].inputs]
        paths["sobol_plot"] = plot_sobol(same, out / "sobol.png")
    if result.export is not None:
        suffix = result.spec.export.format if result.spec.export is not None else "json"
        paths["ross_export"] = save_ross_export(result.export, out / f"ross_export.{suffix}")

    lines = [f"# UQ study: {result.spec.name}", ""]
    summary = result.summary()
    for key in (
        "evaluator",
        "n_samples",
        "sampling",
        "n_valid",
        "n_failed",
        "n_outside_training_box",
        "n_solved_by_solver",
    ):
        lines.append(f"- {key}: {summary[key]}")
    lines.append(f"- evaluation time: {summary['evaluation_time_s']:.3g} s; study: {summary['wall_time_s']:.3g} s")
    for note in result.notes:
        lines.append(f"- note: {note}")
    conf = round(100 * result.spec.confidence)
    lines += ["", f"## Statistics (CLT {conf} % intervals)", ""]
    cols = ["name", "mean", "mean_ci_low", "mean_ci_high", "std", "std_ci_low", "std_ci_high", "cov"]
    share = ["surrogate_error_share"] if "surrogate_error_share" in stats else []
    shown = stats[[*cols, "q05", "q50", "q95", *share]].copy()
    # SI values, as in statistics.csv: the unit beside each name (the main job's report shows engineering units).
    shown.insert(1, "unit (SI)", [_si_unit(n) for n in shown["name"]])
    lines.append(markdown_table(shown))
    if share:
        lines += [
            "",
            "surrogate_error_share = mean(σ_surrogate²) / var(output): the share of each output's spread that "
            "the surrogate's own error could explain. Near or above 1 the study does not resolve that output; "
            'check it with the solver (evaluator.kind = "solver").',
        ]
        weak = [n for n, v in zip(stats["name"], stats["surrogate_error_share"], strict=True) if v >= 0.25]
        if weak:
            lines.append(f"- outputs whose spread the surrogate's error could explain by ≥ 25 %: {', '.join(weak)}")
    if len(probs):
        lines += ["", f"## Threshold probabilities (Wilson {conf} % intervals)", ""]
        lines.append(markdown_table(probs[["name", "description", "count", "n", "probability", "ci_low", "ci_high"]]))
    if len(sobol):
        lines += ["", "## Sobol indices", ""]
        for s in result.sobol:
            if s.note:
                lines.append(f"- {s.method}: {s.note}")
        lines += ["", markdown_table(sobol[["output", "input", "method", "first", "total"]], ".3f")]
    lines += [
        "",
        "Figures: convergence.png, histograms.png, distributions/<output>.png"
        + (", sobol.png" if result.sobol else ""),
        "",
    ]
    if result.rotor is not None:  # [rotor] (uq/rotor.py)
        from .rotor import rotor_markdown, write_rotor_report

        paths.update(write_rotor_report(result.rotor, out))
        lines += rotor_markdown(result.rotor, markdown_table)
    paths["report"] = out / "report.md"
    paths["report"].write_text("\n".join(lines))
    return paths


def log_study(result: UQResult, report_dir: Path, tracking_uri: str | None = None) -> str:
    """Log the study as an MLflow run (spec, summary metrics, statistics, figures); return its run id."""
    from .. import tracking

    spec = result.spec
    with tracking.start_run(
        spec.tracking.experiment, tracking_uri, run_name=spec.name, tags={"hydrobearing.kind": "uq"}
    ) as run:
        tracking.log_params(
            {
                "uq": {
                    "name": spec.name,
                    "n_samples": spec.n_samples,
                    "sampling": spec.sampling,
                    "seed": spec.seed,
                    "evaluator": result.evaluation.evaluator,
                    "parameters": {
                        p.name: {k: v for k, v in vars(p).items() if v is not None and k != "name"}
                        for p in spec.parameters
                    },
                    "correlated": spec.correlation is not None,
                    "confidence": spec.confidence,
                }
            }
        )
        tracking.log_dict(_jsonable(spec.source), "spec.json")
        metrics: dict[str, float] = {
            "n_valid": float(result.valid.sum()),
            "n_failed": float(result.evaluation.n_failed),
            "n_outside_training_box": float(result.evaluation.n_outside),
            "n_solved_by_solver": float(result.evaluation.n_solved),
            "wall_time_s": result.wall_time,
            "evaluation_time_s": result.evaluation.wall_time,
        }
        for s in result.statistics:
            for k in ("mean", "std", "cov", "q05", "q50", "q95"):
                metrics[f"{s.name}.{k}"] = getattr(s, k)
        for p in result.probabilities:
            metrics[f"P.{p.name}"] = p.probability
            metrics[f"P.{p.name}.ci_high"] = p.ci[1]
        if result.rotor is not None:  # [rotor] (uq/rotor.py)
            metrics.update(result.rotor.metrics())
        tracking.log_metrics(metrics)
        tracking.log_artifacts([f for f in report_dir.iterdir() if f.suffix != ".parquet"], artifact_path="report")
        return run.info.run_id


@dataclass(frozen=True, eq=False)
class Comparison:
    """Surrogate vs solver Monte Carlo on the same samples.

    table : DataFrame, one row per output: reference and candidate mean/std, their absolute differences,
        the tolerance and whether both differences are within it
    wall_time_ratio : reference (solver) time / candidate (surrogate) time
    """

    table: pd.DataFrame
    wall_time_reference: float
    wall_time_candidate: float

    @property
    def wall_time_ratio(self) -> float:
        return self.wall_time_reference / self.wall_time_candidate

    @property
    def passed(self) -> bool:
        return bool(self.table["within"].all())


def compare_evaluators(reference: Evaluation, candidate: Evaluation, tolerances: Mapping[str, float]) -> Comparison:
    """Compare the mean and std of every output of two evaluations of the same samples.

    For each output with a tolerance τ (the surrogate's measured test RMSE, in the output's unit), the
    check is |mean_c − mean_r| ≤ τ and |std_c − std_r| ≤ τ, over the samples valid in both. The bound
    holds by construction for a surrogate whose error on these samples has RMS ≤ τ:
    |mean(e)| ≤ rms(e) and, by the triangle inequality for the standard deviation, |std(c) − std(r)| ≤
    std(e) ≤ rms(e), with e = c − r. So τ is the test RMSE, valid when the test split covers the study's
    inputs.
    """
    if len(reference.outputs) != len(candidate.outputs):
        raise InvalidParameterError("the two evaluations must be of the same samples")
    both = ~reference.failed & ~candidate.failed
    rows = []
    for name, tol in tolerances.items():
        r = reference.outputs[name].to_numpy()[both]
        c = candidate.outputs[name].to_numpy()[both]
        rm, cm, rs, cs = r.mean(), c.mean(), r.std(ddof=1), c.std(ddof=1)
        rows.append(
            {
                "output": name,
                "n": int(both.sum()),
                "mean_reference": rm,
                "mean_candidate": cm,
                "mean_diff": abs(cm - rm),
                "std_reference": rs,
                "std_candidate": cs,
                "std_diff": abs(cs - rs),
                "rms_error": float(np.sqrt(np.mean((c - r) ** 2))),
                "tolerance": float(tol),
                "within": bool(abs(cm - rm) <= tol and abs(cs - rs) <= tol),
            }
        )
    return Comparison(pd.DataFrame(rows), reference.wall_time, candidate.wall_time)


def compare_with_solver(
    spec: UQSpec,
    surrogate: SurrogateEvaluator,
    tolerances: Mapping[str, float],
    n_samples: int = 256,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
) -> Comparison:
    """Surrogate Monte Carlo against solver Monte Carlo on the study's first ``n_samples`` samples.

    Parameters
    ----------
    spec : UQSpec
        The study (its base case is what the solver runs; it must match the surrogate's dataset).
    surrogate : SurrogateEvaluator
    tolerances : mapping
        Output -> allowed difference of mean and of std, in the output's unit: the surrogate's measured
        test RMSE (see :func:`compare_evaluators` for why that bound applies).
    n_samples : int
        Solver samples (each a full equilibrium + coefficient solve).
    """
    from .evaluators import SolverEvaluator

    samples = sample_inputs(spec).iloc[:n_samples]
    candidate = surrogate(samples)
    full = candidate.inputs[[c for c in candidate.inputs.columns if c in samples.columns]]
    reference = SolverEvaluator(spec, workers=workers, scheduler=scheduler)(full)
    return compare_evaluators(reference, candidate, tolerances)


def tolerances_from_metrics(metrics: str | Path | pd.DataFrame, factor: float = 1.0) -> dict[str, float]:
    """Per-output tolerances = ``factor`` × test RMSE, from the training's ``<kind>_test_metrics.csv``.

    ``metrics`` is that file (columns ``output``, ``rmse``, ...) or the DataFrame (index: outputs).
    """
    if not isinstance(metrics, pd.DataFrame):
        path = Path(metrics)
        if not path.is_file():
            raise InvalidParameterError(f"test metrics file {str(path)!r} does not exist")
        metrics = pd.read_csv(path, index_col=0)
    if "rmse" not in metrics.columns:
        raise InvalidParameterError("test metrics must have an 'rmse' column (one row per output)")
    return {str(k): factor * float(v) for k, v in metrics["rmse"].items()}
