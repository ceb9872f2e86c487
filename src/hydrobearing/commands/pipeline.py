"""The end-to-end main job: dataset → the surrogates → UQ study → report folder, all tracked in MLflow.

:func:`run_demo` chains the library functions of the layers below — nothing here solves, trains or samples
by itself — and writes ``OUT/README.md``, a one-page report that points at every table and figure.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, replace
from pathlib import Path

from ..errors import InvalidParameterError

#: Default inputs of the main job, relative to the repository root (where the README runs it).
DEFAULT_DATASET_SPEC = Path("datasets/demo.toml")
DEFAULT_TRAINING = Path("training/demo.toml")
DEFAULT_UQ = Path("uq/demo.toml")


@dataclass(frozen=True)
class DemoResult:
    """Where the main job put things, and how long each stage took (s)."""

    out: Path
    report: Path
    tracking_uri: str
    best_surrogate: str
    timings: dict[str, float]


def _require(path: Path, what: str) -> Path:
    if not path.is_file():
        raise InvalidParameterError(
            f"{what} must be an existing file (run from the repository root, or pass its path); got {str(path)!r}"
        )
    return path


def run_demo(
    out: str | Path,
    *,
    dataset_spec: str | Path = DEFAULT_DATASET_SPEC,
    training: str | Path = DEFAULT_TRAINING,
    uq_spec: str | Path = DEFAULT_UQ,
    workers: int | None = None,
    tracking_uri: str | None = None,
    progress: bool = True,
    log=print,
) -> DemoResult:
    """Generate the dataset, train the config's surrogates, run the UQ study through the best, write a report.

    Re-running resumes the dataset (finished chunks are kept) and starts new MLflow runs.
    """
    from .. import datasets, surrogates, uq
    from ..surrogates.config import load_config
    from ..surrogates.train import train

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    dataset_spec = _require(Path(dataset_spec), "dataset_spec")
    training = _require(Path(training), "training")
    uq_spec = _require(Path(uq_spec), "uq_spec")
    uri = tracking_uri or os.environ.get("MLFLOW_TRACKING_URI") or "sqlite:///mlflow.db"
    timings: dict[str, float] = {}

    log(f"[1/3] dataset {dataset_spec} -> {out / 'data'}")
    t0 = time.perf_counter()
    summary = datasets.generate(dataset_spec, out / "data", workers=workers, progress=progress)
    log(summary.format())
    datasets.plot_dataset(out / "data", out / "figures" / "dataset")
    timings["dataset"] = time.perf_counter() - t0

    log(f"[2/3] surrogates {training}")
    t0 = time.perf_counter()
    config = load_config(training)
    frame = datasets.load(out / "data")
    from ..surrogates.progress import TrainingProgress

    trained = train(
        config,
        frame=frame,
        tracking_uri=uri,
        output_dir=out / "models",
        config_path=training,
        progress=TrainingProgress() if progress else None,
    )
    log(trained.table())
    log(f"best surrogate: {trained.best}")
    timings["surrogates"] = time.perf_counter() - t0

    log(f"[3/3] uncertainty study {uq_spec}")
    t0 = time.perf_counter()
    spec = uq.load_spec(uq_spec)
    predictor = surrogates.load(trained.runs[trained.best].model_dir)
    from ..surrogates.refine import can_resolve

    if spec.evaluator.refine and not can_resolve(predictor):
        # The spec asks the solver to answer where the surrogate's band is wide; a best surrogate without
        # error bars cannot say where, so the study runs on its answers alone and says so.
        log(f"note: evaluator.refine needs error bars; the best surrogate ({trained.best}) has none: not refined")
        spec = replace(spec, evaluator=replace(spec.evaluator, refine=False, tolerance=None, workers=None))
    result = uq.run_uq(spec, predictor=predictor, outdir=out / "uq", tracking_uri=uri)
    timings["uq"] = time.perf_counter() - t0

    report = _write_report(out, summary, trained, result, uri, timings)
    log(f"report: {report}")
    log(f"MLflow runs: open the UI with  mlflow ui --backend-store-uri {uri} --host 127.0.0.1 --port 5000")
    return DemoResult(out, report, uri, trained.best, timings)


def _write_report(out: Path, summary, trained, result, uri: str, timings: dict[str, float]) -> Path:
    from .report import write_main_report

    return write_main_report(out, summary, trained, result, uri, timings)
