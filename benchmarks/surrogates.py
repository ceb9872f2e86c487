"""Query throughput and latency of the surrogates, and their speed-up over the solver.

Run::

    python benchmarks/surrogates.py [--nn DIR] [--pce DIR] [--solver-seconds S | --dataset DIR]

``--nn`` / ``--pce`` name trained surrogate directories (``hydrobearing train`` writes them under the
config's ``output_dir``); without them, surrogates with the shipped paper-comparison architecture
(network 3 × 128 SiLU, PCE order 8 in 4 inputs) are fitted on the closed-form synthetic bearing — the
query cost depends on the architecture, not on what was learned. The solver's cost per sample is
``--solver-seconds``, else the median ``solve_time`` of a dataset (``--dataset``), else measured here with
``hydrobearing.run_case`` on the comparison case E (elliptical, m = 0.4, 50 rad/s).

Printed: rows per second for batches of 1, 1,000 and 1,000,000 through ``BearingSurrogate.predict``
(pandas in and out, dimensional outputs, box flag), the raw regressor (ndarray in and out) for reference,
the single-query latency (median over repeats), and the speed-up over the solver per row.
Goals (issue 5): ≥ 1e6 rows/s batched for the network on this CPU; single-query latency < 1 ms.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np
import pandas as pd

from hydrobearing.surrogates import BearingSurrogate, load
from hydrobearing.surrogates.synthetic import DEFAULT_RANGES, synthetic_frame

BATCHES = (1, 1_000, 1_000_000)
OUTPUTS = (
    "eccentricity_ratio", "attitude_angle_deg", "kxx", "kxy", "kyx", "kyy",
    "cxx", "cxy", "cyx", "cyy", "min_film",
)  # fmt: skip


def _fit_stand_ins() -> dict[str, BearingSurrogate]:
    frame = synthetic_frame(3000, seed=0)
    nn = BearingSurrogate(
        "nn", {"hidden_layers": [128, 128, 128], "max_epochs": 5, "device": "cpu"}, outputs=OUTPUTS
    ).fit(frame)
    pce = BearingSurrogate("pce", {"orders": [8], "solvers": ["lstsq"]}, outputs=OUTPUTS).fit(frame)
    return {"nn": nn, "pce": pce}


def _queries(model: BearingSurrogate, n: int, seed: int = 0) -> pd.DataFrame:
    rng = np.random.default_rng(seed)
    bounds = model.bounds
    return pd.DataFrame({k: rng.uniform(*bounds[k], size=n) for k in model.input_names})


def _time(fn, repeats: int) -> float:
    fn()  # warm-up: first-call allocations and lazy imports are not the steady state
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def solver_seconds(args: argparse.Namespace) -> tuple[float, str]:
    if args.solver_seconds is not None:
        return args.solver_seconds, "given on the command line"
    if args.dataset is not None:
        from hydrobearing import datasets

        frame = datasets.load(args.dataset)
        return float(frame["solve_time"].median()), f"median solve_time of {args.dataset}"
    from importlib import resources

    import hydrobearing

    case = resources.files("hydrobearing") / "examples" / "comparison-E.toml"
    hydrobearing.run_case(str(case))
    times = []
    for _ in range(5):
        start = time.perf_counter()
        hydrobearing.run_case(str(case))
        times.append(time.perf_counter() - start)
    return statistics.median(times), "hydrobearing.run_case on examples/comparison-E.toml (median of 5)"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--nn", type=Path, help="trained network directory")
    parser.add_argument("--pce", type=Path, help="trained PCE directory")
    parser.add_argument("--solver-seconds", type=float, help="solver cost per sample, s")
    parser.add_argument("--dataset", type=Path, help="dataset whose solve_time gives the solver cost")
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()

    if args.nn is None and args.pce is None:
        models, source = _fit_stand_ins(), f"stand-ins fitted on the synthetic bearing {DEFAULT_RANGES}"
    else:
        models = {}
        if args.nn is not None:
            models["nn"] = load(args.nn)
        if args.pce is not None:
            models["pce"] = load(args.pce)
        source = ", ".join(f"{k}: {p}" for k, p in (("nn", args.nn), ("pce", args.pce)) if p is not None)
    solver, solver_source = solver_seconds(args)
    print(f"models: {source}")
    print(f"solver: {solver * 1e3:.2f} ms per sample ({solver_source})\n")

    header = (
        f"{'surrogate':<9} {'batch':>9} {'predict rows/s':>15} {'raw rows/s':>12} {'latency ms':>11} {'speed-up':>10}"
    )
    print(header)
    print("-" * len(header))
    for kind, model in models.items():
        for n in BATCHES:
            queries = _queries(model, n)
            array = queries.to_numpy()
            repeats = args.repeats if n < 1_000_000 else max(2, args.repeats // 2)
            if n == 1:
                repeats = max(200, args.repeats)
            t_predict = _time(lambda q=queries, m=model: m.predict(q), repeats)
            t_raw = _time(lambda a=array, m=model: m.estimator_.predict(a), repeats)
            latency = f"{t_predict * 1e3:11.3f}" if n == 1 else f"{'':11}"
            speedup = solver / (t_predict / n)
            print(f"{kind:<9} {n:>9,} {n / t_predict:>15.3g} {n / t_raw:>12.3g} {latency} {speedup:>10.3g}")
    print("\nlatency: one-row DataFrame through predict (median); speed-up: solver time / surrogate time per row")


if __name__ == "__main__":
    main()
