"""Dataset generation throughput: samples/s with 1 and 2 workers, scaling efficiency, memory per worker.

Runs a subset of ``datasets/paper-comparison.toml`` (the same base case, grid and input box, fewer Latin
hypercube samples) through ``hydrobearing.datasets.generate`` with each worker count, and prints::

    workers  executor  samples  wall s  samples/s  efficiency  peak RSS/worker  10k samples

Efficiency is rate(N) / (N rate(1)); "10k samples" projects the wall time of the full 10,000-sample
spec at that rate. The issue's goal: 10,000 samples in under 5 minutes on 2 cores, efficiency >= 90 %.
Wall times include the start of the worker pool, as a user's run does (amortised over a full job, so the
projection is pessimistic for small subsets).

    python benchmarks/datasets.py [--samples 200] [--workers 1,2] [--spec datasets/paper-comparison.toml]
"""

from __future__ import annotations

import argparse
import os
import tempfile
from pathlib import Path

from hydrobearing.datasets.runner import generate
from hydrobearing.datasets.spec import load_spec

ROOT = Path(__file__).resolve().parents[1]
FULL_SAMPLES = 10_000
GOAL_S = 300.0


def subset_spec(path: Path, samples: int, chunk_size: int | None):
    data = load_spec(path).to_dict()
    data["design"]["samples"] = samples
    if chunk_size is not None:
        data["run"]["chunk_size"] = chunk_size
    return load_spec(data)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--spec", type=Path, default=ROOT / "datasets" / "paper-comparison.toml")
    parser.add_argument("--samples", type=int, default=200)
    parser.add_argument("--workers", default="1,2", help="comma-separated worker counts")
    # 200 samples in the spec's chunks of 50 would be 4 chunks: the last one would keep one worker busy
    # alone. The full job has 200 chunks, so the subset uses chunks small enough to balance the same way.
    parser.add_argument("--chunk-size", type=int, default=10, help="samples per chunk (default 10)")
    args = parser.parse_args()
    spec = subset_spec(args.spec, args.samples, args.chunk_size)
    counts = [int(w) for w in args.workers.split(",")]
    print(f"spec {spec.name}: {spec.n_samples} samples, chunk {spec.chunk_size}, cores {os.cpu_count()}")
    grid = spec.base.get("grid", {})
    print(f"grid {grid.get('n_theta')} x {grid.get('n_z')}, design {spec.design.method} seed {spec.design.seed}")
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for n in counts:
            s = generate(spec, Path(tmp) / f"w{n}", workers=n, progress=False)
            rows.append((n, s))
    rate1 = next((s.samples_per_s for n, s in rows if n == 1), None)
    header = (
        f"{'workers':>7}  {'executor':<13}{'samples':>8}{'ok':>6}{'wall s':>8}{'samples/s':>11}"
        f"{'efficiency':>11}{'CPU ms/sample':>15}{'RSS/worker':>12}{'10k at rate':>13}{'10k ideal':>11}"
    )
    print(header)
    print("-" * len(header))
    for n, s in rows:
        eff = f"{s.samples_per_s / (n * rate1) * 100:.0f} %" if rate1 else "-"
        cpu = s.cpu_time / s.computed
        print(
            f"{n:>7}  {s.executor:<13}{s.computed:>8}{s.ok:>6}{s.wall_time:>8.1f}{s.samples_per_s:>11.2f}"
            f"{eff:>11}{cpu * 1e3:>15.1f}{s.worker_peak_rss / 2**20:>8.0f} MiB"
            f"{FULL_SAMPLES / s.samples_per_s / 60:>9.1f} min{FULL_SAMPLES * cpu / n / 60:>7.1f} min"
        )
    print(
        f"goal: {FULL_SAMPLES} samples in < {GOAL_S / 60:.0f} min on 2 cores, efficiency >= 90 %. "
        "'10k ideal' = 10k x CPU time per sample / workers: the wall time on otherwise idle cores."
    )
    print("(1 worker runs in the calling process: its RSS includes pandas and pyarrow)")


if __name__ == "__main__":
    main()
