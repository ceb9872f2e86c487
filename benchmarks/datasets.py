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
import time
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
            cpu0 = time.process_time()
            s = generate(spec, Path(tmp) / f"w{n}", workers=n, progress=False)
            parent_cpu = time.process_time() - cpu0
            # In process, the parent's CPU time includes the solves; in a pool it is all overhead
            # (planning, pickling, writing parts), and competes with the workers for the same cores.
            overhead = parent_cpu - s.cpu_time if s.executor == "in-process" else parent_cpu
            rows.append((n, s, s.cpu_time / s.computed, overhead / s.computed))
    base = next(((s, c + o) for n, s, c, o in rows if n == 1), None)
    header = (
        f"{'workers':>7}  {'executor':<13}{'samples':>8}{'ok':>5}{'wall s':>8}{'samples/s':>10}{'eff.':>7}"
        f"{'solve CPU':>11}{'overhead':>10}{'CPU eff.':>10}{'RSS/worker':>12}{'10k at rate':>13}{'10k CPU':>9}"
    )
    print(header)
    print(f"{'':>7}  {'':<13}{'':>8}{'':>5}{'':>8}{'':>10}{'':>7}{'ms/sample':>11}{'ms/sample':>10}")
    print("-" * len(header))
    for n, s, cpu, overhead in rows:
        eff = f"{s.samples_per_s / (n * base[0].samples_per_s) * 100:.0f} %" if base else "-"
        cpu_eff = f"{base[1] / (cpu + overhead) * 100:.0f} %" if base else "-"
        print(
            f"{n:>7}  {s.executor:<13}{s.computed:>8}{s.ok:>5}{s.wall_time:>8.1f}{s.samples_per_s:>10.2f}{eff:>7}"
            f"{cpu * 1e3:>11.1f}{overhead * 1e3:>10.2f}{cpu_eff:>10}{s.worker_peak_rss / 2**20:>8.0f} MiB"
            f"{FULL_SAMPLES / s.samples_per_s / 60:>9.1f} min{FULL_SAMPLES * (cpu + overhead) / n / 60:>5.1f} min"
        )
    print(
        f"goal: {FULL_SAMPLES} samples in < {GOAL_S / 60:.0f} min on 2 cores, efficiency >= 90 %.\n"
        "eff. = rate(N) / (N rate(1)) from wall times; on a machine busy with other work only the CPU columns "
        "mean anything:\nCPU eff. = CPU per sample with 1 worker / (solve + overhead CPU per sample with N); "
        "10k CPU = 10,000 x (solve + overhead) / N, the wall time on N otherwise idle cores."
    )
    print("(1 worker runs in the calling process: its RSS includes pandas and pyarrow)")


if __name__ == "__main__":
    main()
