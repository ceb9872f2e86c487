"""UQ benchmark: wall time of a 10⁶-sample surrogate Monte Carlo, and the same study through the solver,
extrapolated from its measured per-sample cost.

    python benchmarks/uq.py [--n-samples 1048576] [--solver-samples 32] [--workers 2]

The surrogates are trained on the synthetic short-bearing frame (``hydrobearing.surrogates.synthetic``)
with the architecture of training/paper-comparison-*.toml but few epochs: prediction cost depends on
the architecture (layers, PCE terms), not on how well it was trained. The study is
uq/paper-comparison.toml (4 uncertain inputs, Sobol' points) without its Sobol, export and report parts,
so the table times sampling + evaluation + statistics + threshold probabilities.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _study(n: int, kind: str):
    from hydrobearing.uq import load_spec, spec_from_dict

    spec = load_spec(ROOT / "uq" / "paper-comparison.toml")
    data = {k: v for k, v in spec.source.items() if k not in ("sobol", "export")}
    data["case"] = spec.case
    data["n_samples"] = n
    data["tracking"] = {"enabled": False}
    if kind == "solver":
        data["evaluator"] = {"kind": "solver", "workers": 1}
        data["sampling"] = "lhs"
    return spec_from_dict(data)


def _surrogates():
    from hydrobearing.surrogates.base import BearingSurrogate
    from hydrobearing.surrogates.synthetic import synthetic_frame

    frame = synthetic_frame(3000, seed=0)
    outputs = (
        "eccentricity_ratio", "attitude_angle_deg", "kxx", "kxy", "kyx", "kyy",
        "cxx", "cxy", "cyx", "cyy", "min_film",
    )  # fmt: skip
    models = {}
    t = time.perf_counter()
    models["pce"] = BearingSurrogate(kind="pce", params={"orders": (6,), "solvers": ("lstsq",)}, outputs=outputs).fit(
        frame
    )
    print(f"  trained pce in {time.perf_counter() - t:.1f} s", file=sys.stderr)
    t = time.perf_counter()
    models["nn"] = BearingSurrogate(
        kind="nn",
        params={"hidden_layers": (128, 128, 128), "max_epochs": 20, "patience": 20, "device": "cpu"},
        outputs=outputs,
    ).fit(frame)
    print(f"  trained nn in {time.perf_counter() - t:.1f} s", file=sys.stderr)
    return models


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n-samples", type=int, default=1 << 20)
    parser.add_argument("--solver-samples", type=int, default=64)
    parser.add_argument("--workers", type=int, default=min(2, os.cpu_count() or 1))
    args = parser.parse_args(argv)

    from hydrobearing.uq import SolverEvaluator, run_uq, sample_inputs

    n = args.n_samples
    rows = []
    for kind, model in _surrogates().items():
        spec = _study(n, "surrogate")
        run_uq(_study(1024, "surrogate"), predictor=model)  # warm-up (imports, allocator)
        t = time.perf_counter()
        result = run_uq(spec, predictor=model)
        wall = time.perf_counter() - t
        rows.append((f"surrogate {kind}", n, wall, result.evaluation.wall_time, "measured"))

    solver_spec = _study(args.solver_samples, "solver")
    samples = sample_inputs(solver_spec)
    SolverEvaluator(solver_spec, workers=1)(samples.iloc[:2])  # warm-up
    per_sample = {}
    for workers in sorted({1, args.workers}):
        t = time.perf_counter()
        ev = SolverEvaluator(solver_spec, workers=workers)(samples)
        elapsed = time.perf_counter() - t
        per_sample[workers] = elapsed / len(samples)
        rows.append((f"solver, {workers} worker(s)", len(samples), elapsed, elapsed, f"measured, {ev.n_failed} failed"))
    for workers, cost in per_sample.items():
        rows.append((f"solver, {workers} worker(s)", n, cost * n, cost * n, "extrapolated"))

    print(f"# UQ Monte Carlo wall time — {platform.processor() or platform.machine()}, {os.cpu_count()} cores")
    print("# study: uq/paper-comparison.toml, 4 uncertain inputs, grid 48 x 12 for the solver")
    print(f"{'evaluator':<26}{'samples':>10}{'wall [s]':>12}{'eval [s]':>12}{'samples/s':>13}  note")
    for name, count, wall, ev_time, note in rows:
        print(f"{name:<26}{count:>10d}{wall:>12.4g}{ev_time:>12.4g}{count / wall:>13.4g}  {note}")
    best_solver = min(per_sample.values()) * n
    for name, _count, wall, _ev, _note in rows:
        if name.startswith("surrogate"):
            print(
                f"speed-up of {name} over the solver ({min(per_sample, key=per_sample.get)} workers): "
                f"{best_solver / wall:.3g}x"
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
