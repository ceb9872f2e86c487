"""``hydrobearing train CONFIG`` and ``hydrobearing predict MODEL --speed … --load …``."""

from __future__ import annotations

import argparse
import sys

from .. import _json
from ..names import INPUTS
from .scaling import INPUTS as SURROGATE_INPUTS

#: Query flags of ``predict``: one per input the surrogates take, from the table of names.
_INPUT_FLAGS = {
    name: (INPUTS[name].flag, f"{INPUTS[name].description} {INPUTS[name].symbol}, {INPUTS[name].unit or '-'}")
    for name in SURROGATE_INPUTS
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
    train.set_defaults(func=_train)

    predict = subparsers.add_parser(
        "predict",
        help="query a trained surrogate",
        description="Predict ε, φ, K (N/m) and C (N·s/m) with a trained surrogate. Each input flag takes "
        "one or more values; single values are repeated to the longest list.",
    )
    predict.add_argument("model", help="model directory or MLflow URI (models:/NAME@ALIAS, runs:/ID/model)")
    for name, (flag, text) in _INPUT_FLAGS.items():
        predict.add_argument(flag, dest=name, type=float, nargs="+", default=None, help=text)
    predict.add_argument("--tracking-uri", default=None, help="MLflow tracking URI for models:/ and runs:/")
    predict.add_argument("--json", action="store_true", help="print JSON records instead of a table")
    predict.set_defaults(func=_predict)


def _train(args: argparse.Namespace) -> int:
    from dataclasses import replace

    from .config import load_config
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
    )
    sizes = result.sizes
    print(
        f"{config.name}: {sizes['usable']} usable rows ({sizes['failed']} failed) → train {sizes['train']}, "
        f"validation {sizes['validation']}, test {sizes['test']}"
    )
    print(result.table())
    for kind, run in result.runs.items():
        print(f"{kind}: fitted in {run.fit_seconds:.1f} s, worst R² {run.score:.6f}, saved to {run.model_dir}")
    print(f"best: {result.best}")
    if result.parent_run_id:
        print(f"MLflow run {result.parent_run_id}")
    if result.alias_version:
        print(f"registered model {result.registered_model}@{result.alias} → version {result.alias_version}")
    return 0


def _predict(args: argparse.Namespace) -> int:
    import numpy as np
    import pandas as pd

    from ..errors import InvalidParameterError
    from . import load

    model = load(args.model, tracking_uri=args.tracking_uri)
    given = {name: getattr(args, name) for name in _INPUT_FLAGS if getattr(args, name) is not None}
    missing = [_INPUT_FLAGS[n][0] for n in model.input_names if n not in given]
    if missing:
        raise InvalidParameterError(f"this model needs {' '.join(missing)} (inputs {list(model.input_names)})")
    unused = [_INPUT_FLAGS[n][0] for n in given if n not in model.input_names]
    if unused:
        raise InvalidParameterError(f"this model does not take {' '.join(unused)} (inputs {list(model.input_names)})")
    n = max(len(v) for v in given.values())
    if any(len(v) not in (1, n) for v in given.values()):
        raise InvalidParameterError("input flags must give one value or the same number of values")
    frame = pd.DataFrame({name: np.resize(np.asarray(given[name], float), n) for name in model.input_names})
    result = pd.concat([frame, model.predict(frame)], axis=1)
    if args.json:
        print(_json.dumps(result.to_dict(orient="records"), what="the prediction", indent=2))
    else:
        with pd.option_context("display.width", 200, "display.max_columns", None):
            print(result.to_string(index=False, float_format=lambda v: f"{v:.6g}"))
    if result["outside_training_box"].any():
        # stdout holds only the table or the JSON; the warning goes to stderr.
        n_out = int(result["outside_training_box"].sum())
        print(f"warning: {n_out} row(s) outside the training box {model.bounds}", file=sys.stderr)
    return 0
