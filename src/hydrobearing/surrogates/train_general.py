"""Training of the general surrogate (``surrogates = ["ensemble"]``): fit, calibrate, adaptive rounds, score.

:func:`train_general` is what ``hydrobearing train training/general.toml`` runs:

1. the usable rows of the dataset are split (seeded) into train / validation / test;
2. the deep ensemble is fitted on the train rows, early-stopped and its spread calibrated on the validation
   rows (:class:`~.general.GeneralSurrogate`);
3. ``[adaptive]`` rounds: LHS candidates over the dataset's own box are scored by the members' disagreement
   (the largest spread of a K or C term against its matrix's largest entry, or of ε) or, with ``criterion =
   "disagreement_or_error"``, by the larger of that and the error at the nearest solved row (train or
   validation: where the members agree on a wrong answer), the next samples drawn
   with probability proportional to that score are solved, added to the train rows, and the ensemble refitted
   (the models that only pick samples, all but the last, may be cheaper: ``[adaptive] members``,
   ``max_epochs`` and ``galerkin_terms``); with ``stop_at_goal = true`` the rounds end as soon as a round's
   model meets the accuracy goal (:data:`~.metrics.GOAL`) on the validation rows, and the final model is
   fitted on the rows so far;
4. the test rows are scored per output (R², NRMSE) and per point (:func:`~.metrics.point_errors`), with the
   coverage of the 95 % band; figures and the model directory go to ``output_dir``;
5. the training's CPU seconds are counted per process — the members' fits where they ran (worker processes),
   this process less the adaptive solves (the dataset's work) — logged and kept in ``surrogate.json``
   (``record.cpu_seconds``), the measure of the training budget.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ..errors import DatasetError
from . import groups, metrics, plots
from .config import TrainingConfig, split_indices
from .ensemble import Z95, coverage
from .general import GeneralSurrogate, base_of, query_from_rows
from .solving import solve_rows


def usable(frame: pd.DataFrame) -> tuple[pd.DataFrame, dict[str, int]]:
    """Rows with status ok and finite outputs; counts of what was left out."""
    missing = [c for c in groups.OUTPUTS if c not in frame]
    if missing:
        raise DatasetError(f"dataset lacks output column(s) {missing}")
    ok = (frame["status"] == "ok").to_numpy() if "status" in frame else np.ones(len(frame), bool)
    finite = np.all(np.isfinite(frame[list(groups.OUTPUTS)].to_numpy(dtype=float)), axis=1)
    rows = frame[ok & finite].reset_index(drop=True)
    rows.attrs = dict(frame.attrs)
    counts = {"rows": len(frame), "failed": int((~ok).sum()), "dropped_nonfinite": int((ok & ~finite).sum())}
    counts["usable"] = len(rows)
    return rows, counts


def evaluate(model: GeneralSurrogate, rows: pd.DataFrame, base: Mapping[str, Any]) -> dict[str, Any]:
    """Score ``model`` on solved rows: per-output table, per-point errors, goal summary, band coverage."""
    predicted = model.predict(query_from_rows(rows, base))
    scores = metrics.score_outputs(rows, predicted, groups.OUTPUTS)
    errors = metrics.point_errors(rows, predicted)
    half = Z95 * predicted[[f"{n}_std" for n in groups.OUTPUTS]].to_numpy()
    err = predicted[list(groups.OUTPUTS)].to_numpy() - rows[list(groups.OUTPUTS)].to_numpy(dtype=float)
    cover = pd.Series(coverage(err, half), index=list(groups.OUTPUTS), name="coverage_95")
    return {
        "predicted": predicted,
        "scores": scores,
        "errors": errors,
        "goal": metrics.goal_summary(errors),
        "coverage": cover,
    }


def disagreement(model: GeneralSurrogate, query: pd.DataFrame) -> np.ndarray:
    """Per query row, the members' worst spread: a K or C term's std / the matrix's largest |entry|, or ε's
    std / the goal on ε (so that one unit of score is one unit of the accuracy goal). A row whose Galerkin film
    found no equilibrium scores 0: the model cannot learn it relative to the film."""
    mean, spread = model.mean_and_spread(query)
    out = groups.OUTPUTS
    k = [out.index(n) for n in groups.STIFFNESS]
    c = [out.index(n) for n in groups.DAMPING]
    return _in_goal_units(
        spread[:, k].max(axis=1) / metrics.matrix_scale(mean[:, k]),
        spread[:, c].max(axis=1) / metrics.matrix_scale(mean[:, c]),
        spread[:, out.index("eccentricity_ratio")],
    )


def _in_goal_units(k: np.ndarray, c: np.ndarray, eccentricity: np.ndarray) -> np.ndarray:
    """The adaptive score of a row from its K and C figures (fractions of the matrix's largest |entry|) and its
    ε figure: the largest of them in units of the accuracy goal (K, C its p95, ε its maximum); NaN scores 0."""
    score = np.maximum.reduce(
        [
            k / metrics.GOAL["coefficient_p95"],
            c / metrics.GOAL["coefficient_p95"],
            eccentricity / metrics.GOAL["eccentricity_max"],
        ]
    )
    return np.nan_to_num(score, nan=0.0)


def nearest_error(
    model: GeneralSurrogate, solved: pd.DataFrame, base: Mapping[str, Any], query: pd.DataFrame
) -> np.ndarray:
    """Per query row, the model's error at the nearest solved row, in the units of :func:`disagreement` (a K or
    C term's error / its matrix's largest |entry| / the goal's p95, or ε's error / the goal on ε).

    Nearest in the groups' features (:data:`~.groups.FEATURES`), each scaled to the solved rows' span. Why: the
    members agree where they share a wrong correction (a cavitation zone that opens more sharply in the solver
    than in the film, docs/surrogates-general.md); the rows already solved may show where that is. Measured on
    the general surrogate, it did no better than the disagreement alone (docs/surrogates-general.md,
    "Adaptive sampling"), so the shipped configs keep the default.
    """
    from scipy.spatial import cKDTree

    solved_query = query_from_rows(solved, base)
    errors = metrics.point_errors(solved, model.predict(solved_query))
    worst = _in_goal_units(
        errors["k_worst"].to_numpy(), errors["c_worst"].to_numpy(), errors["eccentricity_ratio"].to_numpy()
    )
    known = groups.features(solved_query)
    low, span = known.min(axis=0), np.ptp(known, axis=0)
    span = np.where(span > 0, span, 1.0)
    _, nearest = cKDTree((known - low) / span).query((groups.features(query) - low) / span)
    return worst[nearest]


def candidates(metadata: Mapping[str, Any], n: int, seed: int) -> pd.DataFrame:
    """``n`` LHS points over the dataset spec's own input box (its inputs, log ones geometric), seed ``seed``."""
    from ..datasets.design import design_inputs
    from ..datasets.spec import load_spec

    spec = load_spec(metadata["spec"], check_cases=False)
    # Plain LHS: the candidates are scored, not solved, so they need no space-filling optimization, whose cost
    # grows faster than n (random-cd: 220 s for 60,000 candidates in six dimensions, 14 s for 8,000).
    design = dataclasses.replace(spec.design, method="lhs", samples=n, seed=seed, optimization="none")
    spec = dataclasses.replace(spec, design=design)
    return design_inputs(spec)


def _curve_row(stage: str, n_train: int, result: dict[str, Any]) -> dict[str, Any]:
    g = result["goal"]
    return {"stage": stage, "train_size": n_train, **{k: g[k] for k in g if k != "points"}}


def train_general(
    config: TrainingConfig,
    frame: pd.DataFrame,
    output_dir: Path,
    log: Callable[[str], None] = print,
) -> dict[str, Any]:
    """Train the general surrogate of ``config`` on ``frame`` (a loaded dataset); see the module docstring.

    Returns
    -------
    dict
        ``model`` (GeneralSurrogate), ``model_dir``, ``sizes``, ``scores``, ``goal``, ``coverage``,
        ``errors`` (test, per point), ``curve`` (DataFrame: after each round), ``fit_seconds``,
        ``solve_seconds`` (adaptive solves), ``rounds_run``, ``stopped_at_goal`` (whether the rounds ended at
        the goal), ``cpu_seconds`` (the training's CPU: ``fits``, the members' fits in their processes;
        ``main``, this process without the adaptive solves; ``total``).
    """
    # The training budget is counted in CPU seconds, the solves of the adaptive rounds apart (they are the
    # dataset's work: generation's budget): this process's clock, less the solves when they run in it.
    main_start = time.process_time()
    solve_cpu = 0.0
    fit_cpu = 0.0

    metadata = frame.attrs.get("metadata") or {}
    base = base_of(frame)
    rows, counts = usable(frame)
    positions = split_indices(len(rows), config.split)
    parts = {name: rows.iloc[idx].reset_index(drop=True) for name, idx in positions.items()}
    # Rows the train_size cap left out: the plain-LHS comparison of the adaptive rounds draws from them.
    used = np.concatenate(list(positions.values()))
    spare = rows.drop(index=used).reset_index(drop=True)
    sizes = {**counts, **{name: len(idx) for name, idx in positions.items()}, "spare": len(spare)}
    ens = dict(config.ensemble)
    domain = ens.get("domain")

    adaptive = config.adaptive

    def form(selection: bool) -> tuple[int, dict[str, Any], int]:
        """Members, network and base film's axial terms of the final model, or of one that only picks the next
        round's samples."""
        members, network = int(ens.get("members", 5)), dict(config.ensemble_network)
        terms = int(ens.get("galerkin_terms", 1))
        if selection:
            members = adaptive.members or members
            if adaptive.max_epochs is not None:
                network["max_epochs"] = adaptive.max_epochs
            if adaptive.galerkin_terms is not None:
                terms = adaptive.galerkin_terms
        return members, network, terms

    def make(selection: bool) -> GeneralSurrogate:
        members, network, terms = form(selection)
        return GeneralSurrogate(
            members,
            network,
            int(ens.get("seed", 0)),
            domain,
            workers=int(ens.get("workers", 1)),
            short_bearing=bool(ens.get("short_bearing", False)),
            position_members=int(ens.get("position_members", 3)),
            galerkin_film=bool(ens.get("galerkin_film", False)),
            galerkin_terms=terms,
        )

    def fit(model: GeneralSurrogate, train_rows: pd.DataFrame) -> tuple[GeneralSurrogate, float]:
        nonlocal fit_cpu
        start = time.perf_counter()
        model = model.fit(
            train_rows,
            parts["validation"],
            base,
            progress=lambda k, n, m: log(f"  member {k}/{n}: {m.n_epochs_} epochs, best {m.best_epoch_}"),
        )
        fit_cpu += model.fit_cpu_seconds_
        return model, time.perf_counter() - start

    stages = f"{int(ens.get('position_members', 3))} position members, then " if ens.get("short_bearing") else ""
    first = make(selection=adaptive.rounds > 0)
    what = " (the model picking the first round's samples)" if adaptive.rounds > 0 else ""
    log(f"fitting {stages}{first.members} members on {len(parts['train'])} rows{what}")
    train_rows = parts["train"]
    model, fit_seconds = fit(first, train_rows)
    result = evaluate(model, parts["test"], base)
    curve = [_curve_row("initial", len(train_rows), result)]
    log(f"round 0 ({len(train_rows)} rows): {metrics.format_goal(result['goal'])}")
    solve_seconds = 0.0
    plain_rows = train_rows
    added = []
    rounds_run, stopped_at_goal = 0, False
    for r in range(1, adaptive.rounds + 1):
        if adaptive.stop_at_goal:
            check = evaluate(model, parts["validation"], base)["goal"]
            if check["meets_goal"]:
                stopped_at_goal = True
                log(
                    f"round {r - 1}'s model meets the goal on the {len(parts['validation'])} validation rows: "
                    f"no more rounds ({metrics.format_goal(check)})"
                )
                break
        start = time.perf_counter()
        pool = candidates(metadata, adaptive.candidates, adaptive.seed + r)
        pool_query = query_from_rows(pool, base)
        score = disagreement(model, pool_query)
        if adaptive.criterion == "disagreement_or_error":
            solved = pd.concat([train_rows, parts["validation"]], ignore_index=True)
            score = np.maximum(score, nearest_error(model, solved, base, pool_query))
        log(f"round {r}: scored {len(pool)} candidates in {time.perf_counter() - start:.0f} s")
        rng = np.random.default_rng(adaptive.seed + r)
        # Where no candidate scores (every film failed, or the members agree exactly), draw them uniformly.
        weights = score / score.sum() if score.sum() > 0 else None
        pick = rng.choice(len(pool), size=adaptive.samples_per_round, replace=False, p=weights)
        start, start_cpu = time.perf_counter(), time.process_time()
        new = solve_rows(pool.iloc[np.sort(pick)].reset_index(drop=True), base, adaptive.workers)
        solve_seconds += time.perf_counter() - start
        solve_cpu += time.process_time() - start_cpu
        new_ok, _ = usable(new)
        log(
            f"round {r}: solved {len(new)} candidates ({len(new) - len(new_ok)} failed) "
            f"in {time.perf_counter() - start:.0f} s"
        )
        added.append(new)
        train_rows = pd.concat([train_rows, new_ok], ignore_index=True)
        train_rows.attrs = dict(rows.attrs)
        model, seconds = fit(make(selection=r < adaptive.rounds), train_rows)
        fit_seconds += seconds
        rounds_run = r
        result = evaluate(model, parts["test"], base)
        curve.append(_curve_row(f"adaptive {r}", len(train_rows), result))
        log(f"round {r} ({len(train_rows)} rows): {metrics.format_goal(result['goal'])}")
        # Plain LHS with the same number of rows, from the dataset rows the train_size cap left unused.
        extra = len(train_rows) - len(plain_rows)
        if 0 < extra <= len(spare):
            plain_rows = pd.concat(
                [parts["train"], spare.iloc[: len(train_rows) - len(parts["train"])]], ignore_index=True
            )
            plain_rows.attrs = dict(rows.attrs)
            plain, _ = fit(make(selection=False), plain_rows)
            curve.append(_curve_row("plain lhs", len(plain_rows), evaluate(plain, parts["test"], base)))
            log(
                f"plain LHS ({len(plain_rows)} rows): p95 {100 * curve[-1]['coefficient_p95']:.2f} %, "
                f"max {100 * curve[-1]['coefficient_max']:.2f} %"
            )
    # Stopped at the goal with a model that only picked samples: the final one is fitted on the rows so far
    # (unless the picking models are the final form: then the same fit would come out again).
    if rounds_run < adaptive.rounds and form(True) != form(False):
        model, seconds = fit(make(selection=False), train_rows)
        fit_seconds += seconds
        result = evaluate(model, parts["test"], base)
        curve.append(_curve_row("final", len(train_rows), result))
        log(f"final ({len(train_rows)} rows): {metrics.format_goal(result['goal'])}")
    main_cpu = time.process_time() - main_start - solve_cpu
    # Only worker processes' fits run outside this clock; a fit in this process (workers = 1) is in both.
    own_fits = fit_cpu if int(ens.get("workers", 1)) == 1 else 0.0
    cpu = {"fits": fit_cpu, "main": main_cpu - own_fits, "total": fit_cpu + main_cpu - own_fits}
    log(
        f"training CPU: {cpu['total']:.0f} s (the members' fits {cpu['fits']:.0f} s, "
        f"this process {cpu['main']:.0f} s; the adaptive solves apart)"
    )
    output_dir = Path(output_dir)
    output_dir.mkdir(parents=True, exist_ok=True)
    if added:  # the rounds' solved samples (failures too), as the dataset would hold them
        pd.concat(added, ignore_index=True).to_parquet(output_dir / "adaptive_rows.parquet", index=False)
    record = {
        "dataset": {
            "path": config.data.dataset,
            "spec_hash": metadata.get("spec_hash") or metadata.get("hash"),
            "grid": (metadata.get("spec") or {}).get("base", {}).get("grid"),
        },
        "sizes": {**sizes, "train_final": len(train_rows)},
        # Which dataset rows trained and calibrated the model: a dataset still being generated (or resumed
        # later) has more rows than these, and the same ids reproduce the same fit.
        "sample_ids": {
            name: sorted(int(v) for v in part["sample_id"]) for name, part in parts.items() if "sample_id" in part
        },
        "test_goal": result["goal"],
        "test_coverage_95": result["coverage"].to_dict(),
        "fit_seconds": fit_seconds,
        "adaptive_solve_seconds": solve_seconds,
        "adaptive_rounds": {"run": rounds_run, "stopped_at_goal": stopped_at_goal},
        "cpu_seconds": cpu,
    }
    model_dir = model.save(output_dir / "ensemble", extra=record)
    result["scores"].to_csv(output_dir / "ensemble_test_metrics.csv", index_label="output")
    result["errors"].to_csv(output_dir / "ensemble_test_point_errors.csv", index_label="row")
    curve_frame = pd.DataFrame(curve)
    curve_frame.to_csv(output_dir / "adaptive_curve.csv", index=False)
    if len(curve_frame) > 1:
        plots.adaptive_curve_plot(
            curve_frame,
            output_dir / "adaptive_curve.png",
            metrics.GOAL,
            title=f"{config.name}: adaptive rounds against plain LHS ({len(parts['test'])} test rows)",
        )
    plots.parity_plot(
        parts["test"],
        result["predicted"],
        groups.OUTPUTS,
        output_dir / "ensemble_parity.png",
        title=f"{config.name}: ensemble on the test split ({len(parts['test'])} rows)",
        scores=result["scores"],
    )
    return {
        "model": model,
        "model_dir": model_dir,
        "sizes": {**sizes, "train": len(train_rows)},
        "scores": result["scores"],
        "goal": result["goal"],
        "coverage": result["coverage"],
        "errors": result["errors"],
        "curve": curve_frame,
        "fit_seconds": fit_seconds,
        "solve_seconds": solve_seconds,
        "rounds_run": rounds_run,
        "stopped_at_goal": stopped_at_goal,
        "cpu_seconds": cpu,
    }
