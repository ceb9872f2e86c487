"""Rotor benchmark: one ROSS modal analysis of the example rig, its Campbell table, and a stochastic rotor
study through a surrogate, with the cost split between bearing evaluation and ROSS.

    python benchmarks/rotor.py --model models/rig/pce [--n-samples 1024] [--out report/rotor-bench]

The rig is src/hydrobearing/examples/rig-rotor.toml (13 nodes, 6 dof each in ROSS, 4 of them lateral; 4 modes
kept, 19 speeds); the study is uq/rotor-rig.toml. A study builds ROSS's shaft and disk matrices once and adds
each sample's bearings (rotor/model.py); the full ROSS Rotor.A path is timed beside it.
Prints a table and the machine's load (uptime), since the timings depend on it.
"""

from __future__ import annotations

import argparse
import os
import platform
import subprocess
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", required=True, help="surrogate of the rig bearing (training/rig.toml)")
    parser.add_argument("--n-samples", type=int, default=1024)
    parser.add_argument("--out", default=None, help="report folder of the study (default: none)")
    parser.add_argument("--repeat", type=int, default=5, help="repetitions of the single modal analysis")
    args = parser.parse_args()

    from hydrobearing import surrogates
    from hydrobearing.rotor import load_rotor
    from hydrobearing.rotor.analysis import bearing_cases, rotor_verdict
    from hydrobearing.rotor.bearings import predict_coefficients
    from hydrobearing.rotor.modal import modes_at, one_blas_thread
    from hydrobearing.rotor.model import build_rotor, rotor_matrices
    from hydrobearing.uq import load_spec, run_uq, spec_from_dict

    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores; {_uptime()}")
    spec = load_rotor(ROOT / "src" / "hydrobearing" / "examples" / "rig-rotor.toml")
    predictor = surrogates.load(args.model)
    # The rig's bearings name no surrogate: predict with the given one through the rotor's adapter.

    t = time.perf_counter()
    cases = bearing_cases(spec)
    tables = [predict_coefficients(predictor, c, spec.analysis.speeds)[0] for c in cases]
    t_pred = time.perf_counter() - t
    rotor = build_rotor(spec, tables)
    t = time.perf_counter()
    matrices = rotor_matrices(spec)
    t_matrices = time.perf_counter() - t
    lateral = matrices.with_bearings(spec, tables)
    times, lateral_times = [], []
    with one_blas_thread():
        for _ in range(args.repeat):
            t = time.perf_counter()
            modes_at(rotor, spec.analysis.running_speed, spec.analysis.modes)
            times.append(time.perf_counter() - t)
            t = time.perf_counter()
            modes_at(lateral, spec.analysis.running_speed, spec.analysis.modes)
            lateral_times.append(time.perf_counter() - t)
    t = time.perf_counter()
    build_rotor(spec, tables)
    t_build = time.perf_counter() - t
    campbell_times = []
    for _ in range(args.repeat):
        t = time.perf_counter()
        verdict = rotor_verdict(spec, tables, matrices=matrices)
        campbell_times.append(time.perf_counter() - t)
    t_campbell = min(campbell_times)

    data = dict(load_spec(ROOT / "uq" / "rotor-rig.toml").source)
    data["case"] = str(ROOT / "datasets" / "rig.toml")
    data["rotor"] = {**data["rotor"], "file": str(ROOT / "src" / "hydrobearing" / "examples" / "rig-rotor.toml")}
    data["evaluator"] = {"kind": "surrogate", "model": args.model}
    data["n_samples"] = args.n_samples
    data["tracking"] = {"enabled": False}
    study = spec_from_dict(data)
    t = time.perf_counter()
    result = run_uq(study, predictor=predictor, outdir=args.out)
    t_study = time.perf_counter() - t
    r = result.rotor
    n = len(r.per_sample)
    rows = [
        ("bearing coefficients, 2 bearings x 19 speeds (surrogate)", t_pred, ""),
        ("one ROSS Rotor build (a rotor's full model)", t_build, "not done per sample any more"),
        ("ROSS's shaft and disk matrices, once per study", t_matrices, "a Rotor build + lateral blocks"),
        (
            "one modal analysis, ROSS's Rotor.A (156 x 156, dense eig)",
            min(times),
            f"median {sorted(times)[len(times) // 2]:.3g} s",
        ),
        (
            "one modal analysis, lateral dofs (104 x 104, dense eig)",
            min(lateral_times),
            f"median {sorted(lateral_times)[len(lateral_times) // 2]:.3g} s",
        ),
        ("one rotor: 19 speeds + running speed", t_campbell, f"threshold {verdict.threshold}"),
        (f"stochastic study, {n} rotors: total", t_study, f"{t_study / n * 1e3:.1f} ms per rotor"),
        (
            "  of which bearing evaluation (all samples)",
            r.timings["bearings"],
            f"{100 * r.timings['bearings'] / r.timings['total']:.2f} %",
        ),
        (
            "  of which ROSS (matrices once + modal analyses)",
            r.timings["ross"],
            f"{100 * r.timings['ross'] / r.timings['total']:.2f} %",
        ),
        ("  bearing-level UQ (sampling, surrogate, statistics)", t_study - r.timings["total"], ""),
    ]
    print(f"{'step':<58}{'time, s':>10}  note")
    for name, value, note in rows:
        print(f"{name:<58}{value:>10.4g}  {note}")
    print(f"after: {_uptime()}")


def _uptime() -> str:
    try:
        return subprocess.run(["uptime"], capture_output=True, text=True, check=False).stdout.strip()
    except OSError:  # pragma: no cover
        return "uptime unavailable"


if __name__ == "__main__":
    main()
