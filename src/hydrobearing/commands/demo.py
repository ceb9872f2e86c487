"""``hydrobearing demo``: the end-to-end main job (see :mod:`hydrobearing.commands.pipeline`)."""

from __future__ import annotations

import argparse


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "demo",
        help="dataset -> surrogates -> UQ study -> report folder (about 10 minutes on 2 cores)",
        description="Generate the demo dataset, train the network, the PCE and the ensemble over the dimensionless "
        "groups, run the UQ study through the best and write a report folder; every training and study is an "
        "MLflow run.",
    )
    p.add_argument("--out", default="report", help="report folder (default: report)")
    p.add_argument("--workers", type=int, default=None, help="solver processes (default: the cores)")
    p.add_argument(
        "--tracking-uri", default=None, help="MLflow store (default: MLFLOW_TRACKING_URI or sqlite:///mlflow.db)"
    )
    p.add_argument("--dataset-spec", default=None, help="dataset spec (default: datasets/demo.toml)")
    p.add_argument("--training", default=None, help="training config (default: training/demo.toml)")
    p.add_argument("--uq-spec", default=None, help="UQ spec (default: uq/demo.toml)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from .pipeline import DEFAULT_DATASET_SPEC, DEFAULT_TRAINING, DEFAULT_UQ, run_demo

    run_demo(
        args.out,
        dataset_spec=args.dataset_spec or DEFAULT_DATASET_SPEC,
        training=args.training or DEFAULT_TRAINING,
        uq_spec=args.uq_spec or DEFAULT_UQ,
        workers=args.workers,
        tracking_uri=args.tracking_uri,
        progress=not args.no_progress,
    )
    return 0
