"""Why the surrogates' worst points are where they are: a pressure zone vanishing puts a kink into K and C.

At light load an elliptical or worn bore has more than one converging wedge, and each wedge can carry a pressure
zone. When the load grows, the zone on the unloaded lobe shrinks and vanishes. Below that load the zone adds to
K and C; above it, it adds nothing. So the coefficients turn sharply over a few per cent of the Sommerfeld
number, while ε and φ hardly change. A smooth surrogate rounds such a corner off. The corner is physics, not
grid noise: it stays where it is as the grid is refined.

This script sweeps the load through the main job's network's worst hidden point (paper comparison bearing,
m = 0.17, wear depth 27.9 µm, 10°, speed 261.8 rad/s; docs/surrogates.md) on three grids. It prints each K and C term
against its matrix's largest entry. It draws those terms against S, and the mid-plane pressure at four loads
(``report/kinks/kinks.png``).

With ``--hidden`` and ``--model`` it also measures how curved the true response is at each hidden point. It
re-solves the point at S (1 ± δ), on the hidden points' own grid, and takes the midpoint's distance from the
chord: ``bend`` = max over the K and C terms of |t(S₋) − 2 t(S) + t(S₊)| / 2, against the matrix's largest
entry. That is the error a straight line in ln S through exact neighbours 2δ apart would make. It prints the
surrogate's error against the bend, so the worst points can be seen to sit where the response bends.

    python benchmarks/kinks.py [--out report/kinks] [--points 25]
    python benchmarks/kinks.py --hidden data/demo-hidden --model report/models/nn [--delta 0.03]
    python benchmarks/kinks.py --hidden data/general-hidden --model pretrained
"""

from __future__ import annotations

import argparse
import copy
import itertools
import math
import os
import platform
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from hydrobearing.datasets.evaluate import case_for_sample, solve_sample
from hydrobearing.datasets.spec import load_spec
from hydrobearing.names import DAMPING, STIFFNESS

SPEC = Path(__file__).resolve().parents[1] / "datasets" / "demo.toml"
POINT = {"speed": 261.8, "preload": 0.17, "wear_depth": 27.9e-6}
LOADS = (11.0, 19.0)  # N: the sweep brackets the kink near 14 N
PROFILE_LOADS = (12.0, 13.5, 14.5, 16.0)  # N
GRIDS = ((64, 16), (128, 32), (256, 64))


def sommerfeld(case: dict) -> float:
    """S = μ ω L R³ / (π W F²) of a case (docs/conventions.md)."""
    b, f, o = case["bearing"], case["fluid"], case["operation"]
    return (
        f["viscosity"]
        * o["speed"]
        * b["length"]
        * b["stator_radius"] ** 3
        / (math.pi * o["load"] * b["clearance"] ** 2)
    )


def solve(base: dict, load: float, grid: tuple[int, int], keep_pressure: bool = False):
    """One sample of the sweep: (S, row of outputs, pressure field or None)."""
    base = copy.deepcopy(base)
    base["grid"] = {"n_theta": grid[0], "n_z": grid[1]}
    case = case_for_sample(base, {**POINT, "load": load})
    row, field = solve_sample(case, keep_pressure)
    return sommerfeld(case), row, field


def shapes(row: dict) -> tuple[np.ndarray, np.ndarray]:
    """K and C terms over their matrix's largest |entry| (the accuracy goal's scale)."""
    k = np.array([row[n] for n in STIFFNESS], dtype=float)
    c = np.array([row[n] for n in DAMPING], dtype=float)
    return k / np.abs(k).max(), c / np.abs(c).max()


def bend(hidden, base: dict, delta: float) -> np.ndarray:
    """Per hidden point, the midpoint's distance from the chord over S (1 ± δ) (module docstring), K and C."""
    from hydrobearing.datasets.spec import DERIVED_INPUTS, INPUT_PATHS
    from hydrobearing.reynolds import kernels
    from hydrobearing.surrogates.general import query_from_rows
    from hydrobearing.surrogates.solving import solve_rows

    names = [c for c in hidden.columns if c in INPUT_PATHS or c in DERIVED_INPUTS]
    design = hidden[names].reset_index(drop=True)
    sides = []
    for sign in (-1.0, 1.0):
        moved = design.copy()
        if "sommerfeld_number" in names:
            moved["sommerfeld_number"] *= 1.0 + sign * delta
        elif "load" in names:
            moved["load"] /= 1.0 + sign * delta  # S ∝ 1 / W
        else:
            raise SystemExit("the hidden points vary neither sommerfeld_number nor load: nothing to move S by")
        with kernels.batch():
            sides.append(solve_rows(moved, base))
    frames = (sides[0], hidden.reset_index(drop=True), sides[1])
    loads = [query_from_rows(f, base)["load"].to_numpy() for f in frames]  # N (a column, or derived from S)
    out = np.zeros(len(design))
    for names_ in (STIFFNESS, DAMPING):
        # K / W and C / W: K̄ and C̄ up to the factors F and ω, which the move leaves alone.
        t = [
            np.column_stack([f[n].to_numpy(dtype=float) for n in names_]) / w[:, None]
            for f, w in zip(frames, loads, strict=True)
        ]
        scale = np.abs(t[1]).max(axis=1)
        out = np.maximum(out, np.abs(t[0] - 2 * t[1] + t[2]).max(axis=1) / 2 / scale)
    return out


def hidden_study(hidden_path: str, model_path: str, delta: float) -> None:
    """The surrogate's error at each hidden point against the bend of the true response there."""
    from hydrobearing import datasets, surrogates
    from hydrobearing.surrogates import metrics
    from hydrobearing.surrogates.general import GeneralSurrogate, base_of, query_from_rows

    frame = datasets.load(hidden_path)
    ok = frame[frame["status"] == "ok"].reset_index(drop=True)
    model = surrogates.load(model_path)
    general = isinstance(model, GeneralSurrogate)
    predicted = model.predict(query_from_rows(ok, base_of(frame)) if general else ok[list(model.input_names)])
    errors = metrics.point_errors(ok, predicted)
    error = np.maximum(errors["k_worst"], errors["c_worst"]).to_numpy()
    b = bend(ok, base_of(frame), delta)
    print(f"\n{hidden_path}, {len(ok)} hidden points; model {model_path}")
    print(f"bend = midpoint's distance from the chord over S (1 ± {delta:g}), K and C terms / matrix max")
    print("bend            points  model error: median    p95     max   points over 3 %")
    edges = (0.0, 0.003, 0.01, 0.03, np.inf)
    for low, high in itertools.pairwise(edges):
        inside = (b >= low) & (b < high)
        if not inside.any():
            continue
        e = error[inside]
        label = f"{100 * low:.1f}-{100 * high:.1f} %" if np.isfinite(high) else f"> {100 * low:.1f} %"
        print(
            f"{label:<15} {inside.sum():6d}  {100 * np.median(e):16.2f} % {100 * np.quantile(e, 0.95):6.2f} % "
            f"{100 * e.max():6.2f} %  {(e > 0.03).sum():6d}"
        )
    worst = error > 0.03
    if worst.any():
        print(
            f"of the {worst.sum()} points over 3 %, {(b[worst] >= 0.01).sum()} have a bend ≥ 1 % "
            f"(of all points: {(b >= 0.01).sum()})"
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="report/kinks")
    parser.add_argument("--points", type=int, default=25)
    parser.add_argument("--hidden", help="a dataset of hidden points (with --model): error against the bend")
    parser.add_argument("--model", help="the surrogate scored on --hidden (a directory, or 'pretrained')")
    parser.add_argument("--delta", type=float, default=0.03, help="relative move of S each way (default 0.03)")
    args = parser.parse_args()
    if args.hidden:
        if not args.model:
            parser.error("--hidden needs --model")
        hidden_study(args.hidden, args.model, args.delta)
        return
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    base = load_spec(SPEC).base
    loads = np.linspace(*LOADS, args.points)
    start = time.process_time()
    sweeps = {}
    for grid in GRIDS:
        rows = [solve(base, w, grid) for w in loads]
        sweeps[grid] = rows
        print(f"\ngrid {grid[0]} x {grid[1]}: load N, S, eps, phi deg, then K and C terms / matrix max")
        print("  W      S      eps    phi  " + " ".join(f"{n:>6}" for n in (*STIFFNESS, *DAMPING)))
        for w, (s, row, _) in zip(loads, rows, strict=True):
            k, c = shapes(row)
            print(
                f"{w:5.2f} {s:6.3f} {row['eccentricity_ratio']:6.4f} {row['attitude_angle_deg']:6.2f} "
                + " ".join(f"{v:6.3f}" for v in (*k, *c))
            )
    fine, coarse = sweeps[GRIDS[-1]], sweeps[GRIDS[1]]
    jump = max(
        float(np.abs(np.diff([np.concatenate(shapes(r)) for _, r, _ in rows], 2, axis=0)).max())
        for rows in (fine, coarse)
    )
    print(
        f"\nlargest second difference of a term over the sweep (steps of {loads[1] - loads[0]:.2f} N): "
        f"{100 * jump:.1f} % of the matrix maximum"
    )

    fig, axes = plt.subplots(1, 3, figsize=(15, 4.4), constrained_layout=True)
    styles = {GRIDS[0]: ":", GRIDS[1]: "--", GRIDS[2]: "-"}
    for ax, which, names in ((axes[0], 0, STIFFNESS), (axes[1], 1, DAMPING)):
        for grid, rows in sweeps.items():
            s = [r[0] for r in rows]
            terms = np.array([shapes(r[1])[which] for r in rows])
            for j, name in enumerate(names):
                ax.plot(s, terms[:, j], styles[grid], color=f"C{j}", label=name if grid == GRIDS[-1] else None)
        ax.set_xscale("log")
        ax.set_xlabel("Sommerfeld number S = μωLR³/(πWF²)")
        ax.set_ylabel("term / matrix's largest |entry|")
        ax.set_title(f"{'stiffness K' if which == 0 else 'damping C'}: 64×16 dotted, 128×32 dashed, 256×64 solid")
        ax.legend(fontsize=8)
    ax = axes[2]
    for j, w in enumerate(PROFILE_LOADS):
        s, _, field = solve(base, w, GRIDS[1], keep_pressure=True)
        p = field["pressure"][:, field["pressure"].shape[1] // 2]
        ax.plot(np.degrees(field["theta"]), p / 1e3, color=f"C{j}", label=f"W = {w:g} N (S = {s:.2f})")
    ax.set_xlabel("θ, deg (counter-clockwise from +x)")
    ax.set_ylabel("mid-plane pressure, kPa")
    ax.set_title("mid-plane pressure: the zone near 25° vanishes")
    ax.legend(fontsize=8)
    fig.suptitle(
        "A light-load point of the main job's box: elliptical m = 0.17, wear 27.9 µm at 10°, 261.8 rad/s, "
        "Gumbel cavitation"
    )
    fig.savefig(out / "kinks.png", dpi=110)
    print(
        f"\nwrote {out / 'kinks.png'}; {time.process_time() - start:.0f} s CPU on {platform.node()} "
        f"({os.cpu_count()} cores, load {os.getloadavg()[0]:.1f})"
    )


if __name__ == "__main__":
    main()
