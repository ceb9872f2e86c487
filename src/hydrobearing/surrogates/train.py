"""Train the surrogates of a configuration, evaluate them on the test split, record everything in MLflow.

:func:`train` is what ``hydrobearing train CONFIG`` runs: load the dataset, split it (seeded), fit every
surrogate the config lists, score each output on the held-out test rows, draw parity plots and the learning
curve, save each model directory, and — tracking on — log a parent MLflow run with one child run per
surrogate (params, per-output metrics, artifacts, the pyfunc model) and register the models under one
name, pointing the alias at the best (highest worst-output R² on its test split).
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import shutil
import tempfile
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ..errors import DatasetError, InvalidParameterError
from ..names import DAMPING, STIFFNESS
from . import metrics, plots
from .base import BearingSurrogate, clearance_from_metadata
from .config import TrainingConfig, split_indices


@dataclass(frozen=True, eq=False)
class SurrogateRun:
    """One trained surrogate: where it is, how good it is on the test split."""

    kind: str
    model_dir: Path
    scores: pd.DataFrame  # rows: outputs; columns: metrics.COLUMNS
    fit_seconds: float
    run_id: str | None = None
    model_uri: str | None = None
    registered_version: str | None = None
    goal: dict[str, Any] | None = None  # per-point accuracy on the test split (metrics.goal_summary)
    coverage: pd.Series | None = None  # share of test errors inside the predicted 95 % band, per output

    @property
    def score(self) -> float:
        """Worst R² over the outputs (the ranking criterion)."""
        return metrics.summary_score(self.scores)


@dataclass(frozen=True, eq=False)
class TrainingResult:
    """Outcome of :func:`train`."""

    config: TrainingConfig
    runs: dict[str, SurrogateRun]
    best: str
    sizes: dict[str, int]  # rows per split, and usable / failed / dropped counts
    output_dir: Path
    learning_curve: pd.DataFrame | None = None
    parent_run_id: str | None = None
    registered_model: str | None = None
    alias: str | None = None
    alias_version: str | None = None

    def table(self) -> str:
        """The per-output table printed by ``hydrobearing train``."""
        return metrics.format_table({kind: run.scores for kind, run in self.runs.items()})


def load_dataset(directory: str) -> pd.DataFrame:
    """Read a dataset directory through ``hydrobearing.datasets.load``."""
    try:
        from .. import datasets
    except ModuleNotFoundError as exc:
        raise DatasetError(f"cannot read {directory}: the datasets layer is not available ({exc})") from None
    return datasets.load(directory)


def spec_hash(metadata: dict[str, Any] | None) -> str:
    """The dataset spec hash from its metadata, else a SHA-256 of the spec as canonical JSON."""
    metadata = metadata or {}
    for key in ("spec_hash", "hash"):
        if isinstance(metadata.get(key), str):
            return metadata[key]
    spec = metadata.get("spec", metadata)
    return hashlib.sha256(json.dumps(spec, sort_keys=True, default=str).encode()).hexdigest()


def usable_rows(frame: pd.DataFrame, config: TrainingConfig) -> tuple[pd.DataFrame, dict[str, int]]:
    """Rows with status ``ok`` and finite inputs and outputs; counts of what was left out."""
    columns = [*config.data.inputs, *config.data.outputs]
    missing = [c for c in columns if c not in frame.columns]
    if missing:
        raise DatasetError(f"dataset {config.data.dataset} lacks column(s) {missing}")
    ok = frame["status"] == "ok" if "status" in frame else pd.Series(True, index=frame.index)
    finite = np.all(np.isfinite(frame[columns].to_numpy(dtype=float)), axis=1)
    usable = frame[ok.to_numpy() & finite].reset_index(drop=True)
    usable.attrs = dict(frame.attrs)
    counts = {"rows": len(frame), "failed": int((~ok).sum()), "dropped_nonfinite": int((ok & ~finite).sum())}
    counts["usable"] = len(usable)
    return usable, counts


def _make_surrogate(config: TrainingConfig, kind: str, clearance: float | None, **overrides) -> BearingSurrogate:
    params = dict(config.nn if kind == "nn" else config.pce)
    params.update(overrides)
    loss_weighting = params.pop("loss_weighting", "none")
    return BearingSurrogate(
        kind=kind,
        params=params,
        inputs=config.data.inputs,
        outputs=config.data.outputs,
        dimensionless=config.data.dimensionless,
        log_inputs=config.data.log_inputs,
        clearance=clearance,
        loss_weighting=loss_weighting,
    )


def check_fittable(config: TrainingConfig, n_train: int, clearance: float | None) -> None:
    """Refuse, before anything is trained, a config whose surrogates cannot be fitted on ``n_train`` rows.

    The learning curve's sizes count too: a size too small for the PCE would otherwise fail after the
    full-size models were saved.
    """
    if "pce" not in config.surrogates:
        return
    from .pce import fit_feasibility

    regressor = _make_surrogate(config, "pce", clearance)._regressor()
    dim = len(config.data.inputs)
    reason = fit_feasibility(n_train, dim, regressor.orders, regressor.solvers, int(regressor.cv))
    if reason:
        raise InvalidParameterError(
            f"{config.name}: {reason}; add samples to the dataset, lower pce.orders, or add a sparse solver "
            "to pce.solvers (nothing was trained)"
        )
    for size in sorted({s for s in config.learning_curve.sizes if s < n_train}):
        reason = fit_feasibility(size, dim, regressor.orders, regressor.solvers, int(regressor.cv))
        if reason:
            raise InvalidParameterError(
                f"{config.name}: learning_curve.sizes has {size}, but {reason}; drop the smaller sizes "
                "(nothing was trained)"
            )


def _learning_curve(
    config: TrainingConfig,
    parts: dict[str, pd.DataFrame],
    clearance: float | None,
    full: dict[str, SurrogateRun],
) -> pd.DataFrame:
    rows = []
    n_train = len(parts["train"])
    sizes = sorted({s for s in config.learning_curve.sizes if s < n_train})
    for kind in (k for k in config.surrogates if k != "ensemble"):  # the ensemble has no learning curve
        overrides = {}
        if kind == "nn" and config.learning_curve.max_epochs is not None:
            overrides["max_epochs"] = config.learning_curve.max_epochs
        for size in sizes:
            # The first rows of the seeded training split: each size's set contains the smaller ones.
            model = _make_surrogate(config, kind, clearance, **overrides)
            model.fit(parts["train"].iloc[:size], parts["validation"])
            table = metrics.score_outputs(parts["test"], model.predict(parts["test"]), config.data.outputs)
            rows.append(_curve_row(kind, size, table))
        rows.append(_curve_row(kind, n_train, full[kind].scores))
    return pd.DataFrame(rows)


def _curve_row(kind: str, size: int, table: pd.DataFrame) -> dict[str, Any]:
    return {
        "surrogate": kind,
        "train_size": size,
        "mean_nrmse": float(table["nrmse"].mean()),
        "max_nrmse": float(table["nrmse"].max()),
        "min_r2": float(table["r2"].min()),
    }


def train(
    config: TrainingConfig,
    *,
    frame: pd.DataFrame | None = None,
    tracking_uri: str | None = None,
    output_dir: str | Path | None = None,
    tracking: bool | None = None,
    config_path: str | Path | None = None,
    progress: Any = None,
) -> TrainingResult:
    """Run a training configuration end to end.

    Parameters
    ----------
    config : TrainingConfig
        What to train (see :mod:`.config`).
    frame : pandas.DataFrame, optional
        The dataset, already loaded (datasets layout); by default read from ``config.data.dataset``.
    tracking_uri : str, optional
        MLflow tracking store; default ``MLFLOW_TRACKING_URI`` or ``sqlite:///mlflow.db``.
    output_dir : path, optional
        Where the model directories and figures go; default ``config.output_dir``.
    tracking : bool, optional
        Override ``config.tracking.enabled``.
    config_path : path, optional
        The TOML file, logged as an artifact when given.
    progress : TrainingProgress, optional
        Told when each surrogate starts and ends and about each network epoch (display only).
    """
    track = config.tracking.enabled if tracking is None else tracking
    if track:
        # Before the dataset is read or anything trained: an unreachable server fails in seconds, and a name
        # MLflow would refuse at registration is refused now, not after the models are fitted.
        from .. import tracking as tracking_module

        tracking_module.check_store(tracking_uri)
        if config.tracking.registered_model:
            tracking_module.check_model_name(config.tracking.registered_model)
    else:
        tracking_module = None
    out = Path(output_dir if output_dir is not None else config.output_dir)
    out.mkdir(parents=True, exist_ok=True)
    if frame is None:
        frame = load_dataset(config.data.dataset)
    if config.surrogates == ("ensemble",):
        return _train_ensemble(config, frame, out, track, tracking_uri, config_path)
    metadata = frame.attrs.get("metadata") or {}
    usable, counts = usable_rows(frame, config)
    clearance = config.data.clearance
    if clearance is None and config.data.dimensionless and "clearance" not in config.data.inputs:
        clearance = clearance_from_metadata(metadata)
        if clearance is None:
            raise DatasetError(
                f"dataset {config.data.dataset} metadata has no base-case clearance; set data.clearance (m)"
            )
    positions = split_indices(len(usable), config.split)
    parts = {name: usable.iloc[idx].reset_index(drop=True) for name, idx in positions.items()}
    sizes = {**counts, **{name: len(idx) for name, idx in positions.items()}}
    id_column = "sample_id" if "sample_id" in usable else None
    split_record = {
        name: (usable[id_column].iloc[idx].tolist() if id_column else idx.tolist()) for name, idx in positions.items()
    }
    split_record["key"] = id_column or "row of the usable (status ok, finite) rows"
    data_hash = spec_hash(metadata)
    check_fittable(config, len(parts["train"]), clearance)

    runs: dict[str, SurrogateRun] = {}
    parent_id = None
    with contextlib.ExitStack() as stack:
        scratch = Path(stack.enter_context(tempfile.TemporaryDirectory(prefix="hydrobearing-train-")))
        (scratch / "split.json").write_text(json.dumps(split_record))
        (scratch / "config.json").write_text(json.dumps(config.to_dict(), indent=2))
        if tracking_module is not None:
            parent = stack.enter_context(
                tracking_module.start_run(config.tracking.experiment, tracking_uri, run_name=config.name)
            )
            parent_id = parent.info.run_id
            tracking_module.log_params(
                {
                    "config": config.to_dict(),
                    "dataset": {"path": config.data.dataset, "spec_hash": data_hash},
                    "sizes": sizes,
                }
            )
            tracking_module.log_artifacts([scratch / "split.json", scratch / "config.json"], "config")
            if config_path is not None:
                tracking_module.log_artifacts(config_path, "config")

        for kind in (k for k in config.surrogates if k != "ensemble"):
            model = _make_surrogate(config, kind, clearance)
            start = time.perf_counter()
            if progress is not None:
                progress.start(kind, len(parts["train"]))
            model.fit(parts["train"], parts["validation"], progress=progress)
            fit_seconds = time.perf_counter() - start
            if progress is not None:
                progress.done(kind, fit_seconds)
            predicted = model.predict(parts["test"])
            scores = metrics.score_outputs(parts["test"], predicted, config.data.outputs)
            model_dir = out / kind
            if (model_dir / "surrogate.json").exists():
                shutil.rmtree(model_dir)  # a previous training of ours: replace it whole
            model.save(model_dir)
            scores.to_csv(out / f"{kind}_test_metrics.csv", index_label="output")
            parity = plots.parity_plot(
                parts["test"],
                predicted,
                config.data.outputs,
                out / f"{kind}_parity.png",
                title=f"{config.name}: {kind} on the test split ({len(parts['test'])} rows)",
                scores=scores,
            )
            run = SurrogateRun(kind, model_dir, scores, fit_seconds, goal=_goal(parts["test"], predicted))
            if tracking_module is not None:
                run = _track_surrogate(tracking_module, config, model, run, parts, parity, out, scratch)
            runs[kind] = run
        if "ensemble" in config.surrogates:
            # Beside the array surrogates: the same split (config.split over the usable rows), its own fit.
            runs["ensemble"] = _ensemble_run(
                config, frame, out, len(parts["train"]), progress, tracking_module, scratch
            )

        best = max(runs, key=lambda k: runs[k].score)
        curve = None
        if config.learning_curve.sizes:
            curve = _learning_curve(config, parts, clearance, runs)
            curve.to_csv(out / "learning_curve.csv", index=False)
            figure = plots.learning_curve_plot(curve, out / "learning_curve.png", title=config.name)
            if tracking_module is not None:
                tracking_module.log_artifacts([figure, out / "learning_curve.csv"], "plots")
        alias_version = None
        registered = config.tracking.registered_model or None
        if tracking_module is not None:
            tracking_module.log_metrics({f"{k}_min_r2": r.score for k, r in runs.items()})
            tracking_module.set_tags({"best_surrogate": best})
            if registered:
                for kind in sorted(runs, key=lambda k: runs[k].score):
                    version = runs[kind].registered_version
                    if version is not None and tracking_module.promote_if_better(
                        registered, version, config.tracking.alias, runs[kind].score, tracking_uri=tracking_uri
                    ):
                        alias_version = version
                if alias_version is None:
                    alias_version = tracking_module.alias_version(registered, config.tracking.alias, tracking_uri)
    (out / "summary.txt").write_text(metrics.format_table({k: r.scores for k, r in runs.items()}) + "\n")
    return TrainingResult(
        config=config,
        runs=runs,
        best=best,
        sizes=sizes,
        output_dir=out,
        learning_curve=curve,
        parent_run_id=parent_id,
        registered_model=registered if track else None,
        alias=config.tracking.alias if (track and registered) else None,
        alias_version=alias_version,
    )


def _goal(test: pd.DataFrame, predicted: pd.DataFrame) -> dict[str, Any] | None:
    """The per-point accuracy on the test split, where the surrogate predicts every term it needs."""
    needed = ("eccentricity_ratio", "attitude_angle_deg", *STIFFNESS, *DAMPING)
    if not all(name in predicted and name in test for name in needed):
        return None
    return metrics.goal_summary(metrics.point_errors(test, predicted))


def _ensemble_run(config, frame, out, n_train, progress, tracking_module, scratch) -> SurrogateRun:
    """Fit the ensemble of ``config`` (:func:`~.train_general.train_general`) beside the array surrogates."""
    from .train_general import train_general

    if progress is not None:
        progress.start("ensemble", n_train)
    result = train_general(config, frame, out)
    if progress is not None:
        progress.done("ensemble", result["fit_seconds"])
    run = _ensemble_result_run(result)
    if tracking_module is not None:
        run = _track_ensemble(tracking_module, config, frame, result, run, out, scratch)
    return run


def _ensemble_result_run(result: dict[str, Any]) -> SurrogateRun:
    """The :class:`SurrogateRun` of a :func:`~.train_general.train_general` result (no MLflow ids yet)."""
    return SurrogateRun(
        "ensemble",
        result["model_dir"],
        result["scores"],
        result["fit_seconds"],
        goal=result["goal"],
        coverage=result["coverage"],
    )


def _track_ensemble(tracking_module, config, frame, result, run, out, scratch) -> SurrogateRun:
    """The ensemble's child run: hyperparameters, test metrics per output and per point, figures, the model."""
    from .general import base_of, query_from_rows

    model = result["model"]
    with tracking_module.start_run(
        config.tracking.experiment, run_name=f"{config.name}-ensemble", nested=True
    ) as child:
        tracking_module.log_params(
            {"surrogate": "ensemble", "ensemble": model.to_dict()["hyperparameters"], "n_train": model.n_train_}
        )
        flat = _test_metrics(run)
        flat.update({f"test_{k}": float(v) for k, v in result["goal"].items()})
        flat.update({f"test_coverage_{k}": float(v) for k, v in result["coverage"].items()})
        tracking_module.log_metrics(flat)
        tracking_module.log_artifacts([out / "ensemble_parity.png", out / "ensemble_test_metrics.csv"], "plots")
        tracking_module.log_artifacts([scratch / "config.json"], "config")
        example = query_from_rows(frame.head(3), base_of(frame)).reset_index(drop=True)
        return _log_model(tracking_module, config, model, run, example, scratch, child.info.run_id)


def _track_surrogate(tracking_module, config, model, run, parts, parity, out, scratch) -> SurrogateRun:
    from . import pyfunc

    with tracking_module.start_run(
        config.tracking.experiment, run_name=f"{config.name}-{run.kind}", nested=True
    ) as child:
        tracking_module.log_params(
            {"surrogate": run.kind, run.kind: model.estimator_.get_params(), "n_train": model.n_train_}
        )
        tracking_module.log_metrics(_test_metrics(run))
        history = getattr(model.estimator_, "history_", None) or {}
        for name in ("train_loss", "validation_loss"):
            if history.get(name):
                tracking_module.log_series(name, history[name])
        selection = getattr(model.estimator_, "selection_", None)
        artifacts = [parity, out / f"{run.kind}_test_metrics.csv"]
        if selection is not None and len(selection):
            path = out / "pce_selection.csv"
            selection.assign(output=[config.data.outputs[j] for j in selection["output"]]).to_csv(path, index=False)
            artifacts.append(path)
        tracking_module.log_artifacts(artifacts, "plots")
        tracking_module.log_artifacts([scratch / "split.json", scratch / "config.json"], "config")
        example = pyfunc.input_example(model, parts["test"])
        return _log_model(tracking_module, config, model, run, example, scratch, child.info.run_id)


def _test_metrics(run: SurrogateRun) -> dict[str, float]:
    """A child run's test metrics: fit time, worst R², and R², NRMSE and max error per output."""
    flat = {"fit_seconds": run.fit_seconds, "min_r2": run.score}
    for output, row in run.scores.iterrows():
        for column in ("r2", "nrmse", "max_error"):
            flat[f"test_{column}_{output}"] = row[column]
    return flat


def _log_model(tracking_module, config, model, run, example, scratch, run_id) -> SurrogateRun:
    """Log ``model`` as a pyfunc model in the open child run (registered under the config's name), and
    return ``run`` with its MLflow ids."""
    from . import pyfunc

    info = tracking_module.log_model_from_code(
        pyfunc.write_model_code(scratch),
        {pyfunc.ARTIFACT_KEY: str(run.model_dir)},
        example,
        model.predict(example).reset_index(drop=True),
        registered_model_name=config.tracking.registered_model or None,
        pip_requirements=pyfunc.requirements(),
    )
    version = getattr(info, "registered_model_version", None)
    return replace(
        run, run_id=run_id, model_uri=info.model_uri, registered_version=None if version is None else str(version)
    )


def _train_ensemble(
    config: TrainingConfig,
    frame: pd.DataFrame,
    out: Path,
    track: bool,
    tracking_uri: str | None,
    config_path: str | Path | None,
) -> TrainingResult:
    from .train_general import train_general

    parent_id = None
    with contextlib.ExitStack() as stack:
        if track:
            from .. import tracking as tracking_module

            parent = stack.enter_context(
                tracking_module.start_run(config.tracking.experiment, tracking_uri, run_name=config.name)
            )
            parent_id = parent.info.run_id
            tracking_module.log_params({"config": config.to_dict()})
        result = train_general(config, frame, out)
        if track:
            flat = {f"test_{k}": float(v) for k, v in result["goal"].items()}
            flat.update({f"test_r2_{k}": float(v) for k, v in result["scores"]["r2"].items()})
            flat.update({f"test_coverage_{k}": float(v) for k, v in result["coverage"].items()})
            tracking_module.log_metrics({**flat, "fit_seconds": result["fit_seconds"]})
            tracking_module.log_artifacts(
                [out / "ensemble_parity.png", out / "ensemble_test_metrics.csv", out / "adaptive_curve.csv"], "plots"
            )
            if config_path is not None:
                tracking_module.log_artifacts(config_path, "config")
    (out / "summary.txt").write_text(metrics.format_table({"ensemble": result["scores"]}) + "\n")
    run = _ensemble_result_run(result)
    return TrainingResult(
        config=config,
        runs={"ensemble": run},
        best="ensemble",
        sizes=result["sizes"],
        output_dir=out,
        learning_curve=result["curve"],
        parent_run_id=parent_id,
    )
