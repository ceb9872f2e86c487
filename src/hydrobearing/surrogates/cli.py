"""``hydrobearing train CONFIG`` and ``hydrobearing predict MODEL --speed … --load …`` (one query on flags) or
``hydrobearing predict MODEL --input FILE.csv|.parquet [--output FILE.csv|.parquet]`` (a batch)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from ..errors import InvalidParameterError
from ..fileio import json as _json
from ..names import INPUTS
from .groups import QUERY_COLUMNS
from .scaling import INPUTS as SURROGATE_INPUTS

if TYPE_CHECKING:  # pandas is imported where a command needs it, to keep the CLI's start fast
    import pandas as pd

#: Query flags of ``predict``: one per input the surrogates take, from the table of names.
_INPUT_FLAGS = {
    name: (INPUTS[name].flag, f"{INPUTS[name].description} {INPUTS[name].symbol}, {INPUTS[name].unit or '-'}")
    for name in (*SURROGATE_INPUTS, *(n for n in QUERY_COLUMNS if n not in SURROGATE_INPUTS))
}


def register(subparsers: argparse._SubParsersAction) -> None:
    train = subparsers.add_parser(
        "train",
        help="train the surrogates of a config, print the test metrics, log to MLflow",
        description="Train the surrogates a TOML config lists (training/*.toml), evaluate them on the "
        "test split, save them, and record the runs in MLflow (default store sqlite:///mlflow.db).",
    )
    train.add_argument("config", help="training config (TOML)")
    train.add_argument(
        "--tracking-uri",
        default=None,
        help="MLflow tracking URI (default: MLFLOW_TRACKING_URI, else sqlite:///mlflow.db in the working directory)",
    )
    train.add_argument("--no-tracking", action="store_true", help="do not log to MLflow")
    train.add_argument("--output-dir", default=None, help="where models and figures go (default: config)")
    train.add_argument("--dataset", default=None, help="dataset directory (default: the config's)")
    train.add_argument("--no-progress", action="store_true", help="no progress display (epochs, losses, ETA)")
    train.set_defaults(func=_train)

    predict = subparsers.add_parser(
        "predict",
        help="query a trained surrogate: values on flags, or a CSV/Parquet batch (--input FILE)",
        description="Predict ε, φ, K (N/m), C (N·s/m) and h_min (m) with a trained surrogate. Either give the "
        "inputs on flags (each takes one or more values; single values are repeated to the longest list), or "
        "a whole batch with --input FILE.csv|.parquet (one row per query, one column per input, SI units; "
        "other columns are carried through) and --output FILE.csv|.parquet for the inputs with the predictions.",
    )
    predict.add_argument(
        "model",
        help="model directory, MLflow URI (models:/NAME@ALIAS, runs:/ID/model), or 'pretrained' for the "
        "general surrogate packaged with hydrobearing",
    )
    for name, (flag, text) in _INPUT_FLAGS.items():
        predict.add_argument(flag, dest=name, type=float, nargs="+", default=None, help=text)
    predict.add_argument("--input", metavar="FILE", default=None, help="batch of queries, .csv or .parquet")
    predict.add_argument(
        "--output", metavar="FILE", default=None, help="write inputs and predictions here, .csv or .parquet"
    )
    predict.add_argument("--tracking-uri", default=None, help="MLflow tracking URI for models:/ and runs:/")
    predict.add_argument("--json", action="store_true", help="print JSON records instead of a table")
    predict.add_argument(
        "--refuse-outside",
        action="store_true",
        help="general surrogate: refuse (exit 2) a query outside the trained domain instead of flagging it",
    )
    predict.add_argument(
        "--refine",
        action="store_true",
        help="general surrogate: re-solve with the solver (in the training case) every row whose 95 %% band is "
        "wider than the accuracy goal's maximum (3 %% of the matrix's largest entry, 0.01 in ε, 1° in φ); "
        "the column 'source' says which rows (docs/surrogates-general.md)",
    )
    predict.add_argument(
        "--tolerance",
        type=float,
        default=None,
        metavar="FRACTION",
        help="with --refine: the widest 95 %% band of a K or C term kept, as a fraction of its matrix's largest "
        "entry (default 0.03)",
    )
    predict.add_argument(
        "--workers", type=int, default=None, help="processes for the re-solves of --refine (default 1)"
    )
    predict.set_defaults(func=_predict)


def _train(args: argparse.Namespace) -> int:
    from dataclasses import replace

    from .config import load_config
    from .progress import TrainingProgress
    from .train import train

    config = load_config(args.config)
    if args.dataset:
        config = replace(config, data=replace(config.data, dataset=args.dataset))
    result = train(
        config,
        tracking_uri=args.tracking_uri,
        output_dir=args.output_dir,
        tracking=False if args.no_tracking else None,
        config_path=args.config,
        progress=None if args.no_progress else TrainingProgress(),
    )
    sizes = result.sizes
    print(
        f"{config.name}: {sizes['usable']} usable rows ({sizes['failed']} failed) → train {sizes['train']}, "
        f"validation {sizes['validation']}, test {sizes['test']}"
    )
    print(result.table())
    for kind, run in result.runs.items():
        print(f"{kind}: fitted in {run.fit_seconds:.1f} s, worst R² {run.score:.6f}, saved to {run.model_dir}")
        if run.goal is not None:
            from .metrics import format_goal

            print(f"{kind} per point on the test split: {format_goal(run.goal)}")
        if run.coverage is not None:
            print(
                f"{kind} share of test errors inside the predicted 95 % band: min {run.coverage.min():.3f} "
                f"({run.coverage.idxmin()}), median {run.coverage.median():.3f}"
            )
    print(f"best: {result.best}")
    if result.parent_run_id:
        print(f"MLflow run {result.parent_run_id}")
    if result.alias_version:
        print(f"registered model {result.registered_model}@{result.alias} → version {result.alias_version}")
    return 0


_TABLE_SUFFIXES = (".csv", ".parquet")


def _check_table_path(flag: str, path: str) -> Path:
    suffix = Path(path).suffix.lower()
    if suffix not in _TABLE_SUFFIXES:
        raise InvalidParameterError(f"{flag} must name a .csv or .parquet file; got {path!r}")
    return Path(path)


def _read_batch(path: str, input_names: tuple[str, ...]):
    import pandas as pd

    file = _check_table_path("--input", path)
    if not file.is_file():
        raise InvalidParameterError(f"--input must be an existing file; got {path!r}")
    frame = pd.read_parquet(file) if file.suffix.lower() == ".parquet" else pd.read_csv(file)
    missing = [n for n in input_names if n not in frame.columns]
    if missing:
        raise InvalidParameterError(
            f"--input {path} lacks the column(s) {', '.join(missing)}; this model needs {', '.join(input_names)} (SI)"
        )
    if len(frame) == 0:
        raise InvalidParameterError(f"--input {path} holds no rows")
    return frame


def _flag_batch(args: argparse.Namespace, input_names: tuple[str, ...]):
    import numpy as np
    import pandas as pd

    given = {name: getattr(args, name) for name in _INPUT_FLAGS if getattr(args, name) is not None}
    missing = [_INPUT_FLAGS[n][0] for n in input_names if n not in given]
    if missing:
        raise InvalidParameterError(
            f"this model needs {' '.join(missing)}, or --input FILE.csv|.parquet (inputs {list(input_names)})"
        )
    unused = [_INPUT_FLAGS[n][0] for n in given if n not in input_names]
    if unused:
        raise InvalidParameterError(f"this model does not take {' '.join(unused)} (inputs {list(input_names)})")
    n = max(len(v) for v in given.values())
    if any(len(v) not in (1, n) for v in given.values()):
        raise InvalidParameterError("input flags must give one value or the same number of values")
    return pd.DataFrame({name: np.resize(np.asarray(given[name], float), n) for name in input_names})


def _predict(args: argparse.Namespace) -> int:
    import pandas as pd

    from . import load

    if args.input is not None:
        flags = [_INPUT_FLAGS[n][0] for n in _INPUT_FLAGS if getattr(args, n) is not None]
        if flags:
            raise InvalidParameterError(
                f"give the inputs either on flags or in --input, not both (got {' '.join(flags)})"
            )
    if args.output is not None:
        _check_table_path("--output", args.output)
    if not args.refine and (args.tolerance is not None or args.workers is not None):
        raise InvalidParameterError("--tolerance and --workers apply with --refine only")
    model = load(args.model, tracking_uri=args.tracking_uri)
    from .general import GeneralSurrogate

    if isinstance(model, GeneralSurrogate):
        return _predict_general(model, args)
    if args.refine:
        raise InvalidParameterError(
            "--refine needs a surrogate with error bars (an ensemble: 'pretrained', or a trained ensemble's "
            f"directory); {args.model!r} has none"
        )
    if args.input is not None:
        frame = _read_batch(args.input, tuple(model.input_names))
        queries = frame[list(model.input_names)].astype(float).reset_index(drop=True)
        extra = frame.drop(columns=list(model.input_names)).reset_index(drop=True)
    else:
        queries = _flag_batch(args, tuple(model.input_names))
        extra = pd.DataFrame(index=queries.index)
    predicted = model.predict(queries).reset_index(drop=True)
    result = pd.concat([extra, queries, predicted], axis=1)
    outside = int(result["outside_training_box"].sum())
    if args.output is not None:
        out = _write_table(result, args.output)
        # stdout stays machine-readable with --json: the summary goes to stderr then.
        stream = sys.stderr if args.json else sys.stdout
        print(f"wrote {len(result)} predictions to {out}", file=stream)
    elif args.json:
        print(_json.dumps(result.to_dict(orient="records"), what="the prediction", indent=2))
    else:
        with pd.option_context("display.width", 200, "display.max_columns", None, "display.max_rows", 200):
            print(result.to_string(index=False, float_format=lambda v: f"{v:.6g}"))
    if outside:
        # stdout holds only the table or the JSON; the warning goes to stderr.
        print(
            f"warning: {outside} of {len(result)} row(s) outside the training box {model.bounds}; "
            "their outside_training_box is true",
            file=sys.stderr,
        )
    return 0


def _predict_general(model, args: argparse.Namespace) -> int:
    """``predict pretrained``: any subset of the query flags (or --input columns); the rest from the base case."""
    import numpy as np
    import pandas as pd

    from .general import OUTSIDE_DOMAIN

    if args.input is not None:
        frame = _read_batch(args.input, ())
        names = [c for c in frame.columns if c in QUERY_COLUMNS]
        queries = frame[names].astype(float).reset_index(drop=True)
        extra = frame.drop(columns=names).reset_index(drop=True)
    else:
        given = {name: getattr(args, name) for name in _INPUT_FLAGS if getattr(args, name) is not None}
        unused = [_INPUT_FLAGS[n][0] for n in given if n not in model.input_names]
        if unused:
            raise InvalidParameterError(f"the general surrogate does not take {' '.join(unused)}")
        n = max((len(v) for v in given.values()), default=1)
        if any(len(v) not in (1, n) for v in given.values()):
            raise InvalidParameterError("input flags must give one value or the same number of values")
        queries = pd.DataFrame({k: np.resize(np.asarray(v, float), n) for k, v in given.items()}, index=range(n))
        extra = pd.DataFrame(index=queries.index)
    full = model.complete_query(queries)
    outside = "refuse" if args.refuse_outside else "flag"
    if args.refine:
        from .refine import SOURCE, as_tolerance, predict_or_solve

        tolerance = as_tolerance(args.tolerance)
        workers = 1 if args.workers is None else args.workers
        predicted = predict_or_solve(model, full, tolerance, workers=workers, outside=outside)
    else:
        predicted = model.predict(full, outside=outside)
    result = pd.concat([extra, full, predicted], axis=1)
    if args.output is not None:
        out = _write_table(result, args.output)
        print(f"wrote {len(result)} predictions to {out}", file=sys.stderr if args.json else sys.stdout)
    elif args.json:
        print(_json.dumps(result.to_dict(orient="records"), what="the prediction", indent=2))
    else:
        with pd.option_context("display.width", 250, "display.max_columns", None):
            print(result.T.to_string(float_format=lambda v: f"{v:.6g}"))
    if result[OUTSIDE_DOMAIN].any():
        print(
            f"warning: {int(result[OUTSIDE_DOMAIN].sum())} row(s) outside the trained domain {model.bounds}; "
            "their outside_domain is true",
            file=sys.stderr,
        )
    if args.refine:
        counts = result[SOURCE].value_counts()
        print(
            f"{int(counts.get('solver', 0))} of {len(result)} row(s) re-solved with the solver (a band wider than "
            f"{tolerance.coefficient:g} of the matrix's largest entry, {tolerance.eccentricity:g} in ε or "
            f"{tolerance.attitude_deg:g}° in φ), {int(counts.get('failed', 0))} failed",
            file=sys.stderr,
        )
        if counts.get("failed", 0):
            first = result.loc[result[SOURCE] == "failed", "reason"].iloc[0]
            print(f"error: a re-solve failed, its outputs are empty (NaN): {first}", file=sys.stderr)
            return 1
    return 0


def _write_table(result: pd.DataFrame, path: str) -> Path:
    """Write predictions to ``path``: Parquet for a ``.parquet`` suffix, CSV otherwise (folders created)."""
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    if out.suffix.lower() == ".parquet":
        result.to_parquet(out, index=False)
    else:
        result.to_csv(out, index=False)
    return out
