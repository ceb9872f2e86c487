"""Command line of the datasets layer: ``generate``, ``datasets info``, ``datasets plot``."""

from __future__ import annotations

import argparse


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``generate`` and ``datasets {info,plot}`` to the ``hydrobearing`` command."""
    gen = subparsers.add_parser(
        "generate",
        help="solve every sample of a dataset spec (equilibrium, K, C) into a directory; resumable",
        description="Solve every sample of a dataset spec into DIR: Parquet parts plus metadata.json. "
        "Running the same command again resumes a killed job; a different spec in DIR is refused.",
    )
    gen.add_argument("spec", help="dataset spec TOML (see datasets/paper-comparison.toml)")
    gen.add_argument(
        "--out",
        metavar="DIR",
        help="dataset directory (created or resumed); default data/NAME with the spec's name, where the "
        "training configs look for it",
    )
    gen.add_argument("--workers", type=int, metavar="N", help="local worker processes (default: the cores)")
    gen.add_argument("--scheduler", metavar="ADDRESS", help="Dask scheduler address, e.g. tcp://host:8786")
    gen.add_argument("--no-progress", action="store_true", help="no progress bar")
    gen.set_defaults(func=_generate)

    ds = subparsers.add_parser("datasets", help="inspect a generated dataset")
    sub = ds.add_subparsers(dest="datasets_command", required=True)
    info = sub.add_parser("info", help="counts, ranges and failures by reason")
    info.add_argument("dir", metavar="DIR")
    info.set_defaults(func=_info)
    plot = sub.add_parser("plot", help="save scatter plots of outputs against inputs")
    plot.add_argument("dir", metavar="DIR")
    plot.add_argument("--out", metavar="FOLDER", help="where to save the PNG files (default DIR/plots)")
    plot.add_argument("--outputs", metavar="NAMES", help="comma-separated output columns (default: the main ones)")
    plot.add_argument("--no-progress", action="store_true", help="no progress lines")
    plot.set_defaults(func=_plot)


def _generate(args: argparse.Namespace) -> int:
    from .runner import generate
    from .spec import load_spec

    spec = load_spec(args.spec)
    out = args.out if args.out is not None else f"data/{spec.name}"
    summary = generate(spec, out, workers=args.workers, scheduler=args.scheduler, progress=not args.no_progress)
    print(summary.format())
    return 0


def _info(args: argparse.Namespace) -> int:
    from .info import dataset_info, format_info

    print(format_info(dataset_info(args.dir)))
    return 0


def _plot(args: argparse.Namespace) -> int:
    from .plots import plot_dataset

    outputs = None if args.outputs is None else [s.strip() for s in args.outputs.split(",") if s.strip()]
    import sys
    import time

    start = time.perf_counter()

    def show(done: int, total: int, path) -> None:
        # One line per figure on stderr: stdout keeps the summary line.
        elapsed = time.perf_counter() - start
        eta = elapsed / done * (total - done)
        print(f"  [{done}/{total}] {path.name}  {elapsed:.0f} s elapsed, ETA {eta:.0f} s", file=sys.stderr, flush=True)

    paths = plot_dataset(args.dir, args.out, outputs, progress=None if args.no_progress else show)
    print(f"saved {len(paths)} figures in {paths[0].parent}")
    return 0
