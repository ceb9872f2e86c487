"""Cost of one sample (equilibrium + K + C) and the grid study behind the default grid.

Run: ``OMP_NUM_THREADS=1 python benchmarks/sample.py [--quick] [--units-only]``. Prints three tables.

0. Cost per sample in bare-LU units at each cavitation model's default grid (the unit: one bare SuperLU
   factorization and solve of the same grid's operator, timed in alternation with the sample), with the work
   counts (Newton iterations, pressure solves, factorizations, triangular solves).

1. Cost per sample on the paper's elliptical case (R_o = 0.015 m, F = 90 µm, L = 0.02 m, W = 100 N,
   μ = 0.05449 Pa·s, ω = 261.8 rad/s, m = 0.4) from a cold start, for several grids, both cavitation models
   and both coefficient methods: wall time (best of ``REPEATS``, one core), Newton iterations, pressure
   solves, factorizations (the Reynolds active-set iterations of one pressure solve share one factorization
   while the set moves by at most reynolds.factor.MAX_BORDER nodes).
2. Grid study: for each of the paper's cases (elliptical m = 0.4; worn d0 = 50 µm, γ = 10°, its own operating
   point; cylindrical, the comparison case at 261.8 rad/s) and each cavitation model, the largest relative
   difference of ε, φ and each of the eight coefficients between a grid and the grid four times finer in
   *each* direction (4× n_theta and 4× n_z: 16× the nodes, so the difference is ~15/16 of the error of a
   second-order scheme). The default grid is the coarsest listed at which every entry is below 1 %.
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np
from scipy.sparse.linalg import splu

from hydrobearing.dynamics.coefficients import dynamic_coefficients
from hydrobearing.dynamics.equilibrium import find_equilibrium
from hydrobearing.reynolds import kernels
from hydrobearing.reynolds.assembly import assemble
from hydrobearing.reynolds.cavitation import CAVITATION_MODELS
from hydrobearing.studies.sweep import ELLIPTICAL_OPERATION, WORN_OPERATION, paper_case

REPEATS = 5
#: Least-squares amplitude (fraction of F) used for the timing, the default (coefficients.DEFAULT_AMPLITUDE).
LS_AMPLITUDE = 1e-4
COST_GRIDS = ((48, 12), (64, 16), (96, 24), (128, 32), (192, 48))
STUDY_GRIDS = ((32, 8), (48, 12), (64, 16), (80, 20), (96, 24), (128, 32), (160, 40), (192, 48))
REFINEMENT = 4
TOLERANCE = 0.01

CASES = {
    "elliptical m=0.4": dict(geometry="elliptical", preload=0.4, **ELLIPTICAL_OPERATION),
    "worn d0=50um g=10": dict(geometry="worn", wear_depth=50e-6, **WORN_OPERATION),
    "cylindrical": dict(geometry="cylindrical"),
}


def _case(name, grid, cavitation):
    kw = dict(CASES[name])
    return paper_case(kw.pop("geometry"), grid=grid, cavitation=cavitation, **kw)


def sample(case, method):
    """One sample from a cold start; returns (wall s, CPU s, iterations, pressure solves, factorizations)."""
    t0, c0 = time.perf_counter(), time.process_time()
    eq = find_equilibrium(case.problem, case.speed, case.load)
    kc = dynamic_coefficients(eq.solution, method, amplitude=LS_AMPLITUDE)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    return wall, cpu, eq.iterations, eq.pressure_solves + kc.pressure_solves, eq.factorizations + kc.factorizations


def cost_table(grids):
    print("Cost of one sample (equilibrium + K + C), paper's elliptical case m = 0.4, cold start, one core")
    print("(best of the repeats; CPU time is the steadier figure on a shared machine)")
    print(
        f"{'grid':>8} {'cavitation':>10} {'method':>14} {'wall ms':>8} {'CPU ms':>8} {'newton':>6} {'p.solves':>8}"
        f" {'factor.':>7}"
    )
    for grid in grids:
        for cavitation in ("gumbel", "reynolds"):
            case = _case("elliptical m=0.4", grid, cavitation)
            for method in ("perturbation", "least-squares"):
                runs = [sample(case, method) for _ in range(REPEATS)]
                wall, cpu = min(r[0] for r in runs), min(r[1] for r in runs)
                _, _, it, ps, fa = runs[0]
                print(
                    f"{grid[0]:>4}x{grid[1]:<3} {cavitation:>10} {method:>14} {wall * 1e3:8.1f} {cpu * 1e3:8.1f}"
                    f" {it:6d} {ps:8d} {fa:7d}"
                )


#: Rounds of the units table: each round times one sample and one bare factorization back to back, so both
#: see the same load on a shared machine; the best of each is kept.
UNIT_ROUNDS = 15


def _bare_lu(case, state):
    """One bare SuperLU factorization (and solve) of the case's operator at ``state``: the unit of cost."""
    op = assemble(case.problem, state, case.speed)
    matrix, rhs = op.matrix, op.rhs()

    def work():
        return splu(matrix, permc_spec="MMD_AT_PLUS_A", options={"SymmetricMode": True}).solve(rhs)

    return work


def units_table():
    """Cost of one cold-start sample (equilibrium + K + C, perturbation) in bare-LU units, at each model's default
    grid: CPU time of the sample over the CPU time of one bare SuperLU factorization of the same grid's operator
    (the 5-point periodic operator at the equilibrium), both timed in alternation in this process."""
    print()
    print("Cost per sample in bare-LU units (1 unit = one SuperLU factorization + solve of the same grid's operator)")
    print("paper's elliptical case m = 0.4, cold start, perturbation K and C, default grid of each model, one core")
    print(
        f"{'cavitation':>10} {'grid':>8} {'sample ms':>9} {'bare LU ms':>10} {'units':>6} {'newton':>6} {'p.solves':>8}"
        f" {'factor.':>7} {'lin.solves':>10}"
    )
    for name, model in CAVITATION_MODELS.items():
        case = _case("elliptical m=0.4", model.default_grid, name)
        eq = find_equilibrium(case.problem, case.speed, case.load)
        bare = _bare_lu(case, eq.solution.state)
        samples, floors = [], []
        for _ in range(UNIT_ROUNDS):
            c0 = time.process_time()
            eq = find_equilibrium(case.problem, case.speed, case.load)
            kc = dynamic_coefficients(eq.solution, "perturbation")
            c1 = time.process_time()
            bare()
            c2 = time.process_time()
            samples.append(c1 - c0)
            floors.append(c2 - c1)
        sample_s, floor_s = min(samples), min(floors)
        n_theta, n_z = model.default_grid
        print(
            f"{name:>10} {n_theta:>4}x{n_z:<3} {sample_s * 1e3:9.1f} {floor_s * 1e3:10.2f} {sample_s / floor_s:6.2f}"
            f" {eq.iterations:6d} {eq.pressure_solves + kc.pressure_solves:8d}"
            f" {eq.factorizations + kc.factorizations:7d} {eq.linear_solves + kc.linear_solves:10d}"
        )


def _quantities(case):
    eq = find_equilibrium(case.problem, case.speed, case.load)
    kc = dynamic_coefficients(eq.solution, "perturbation")
    return np.concatenate([[eq.eccentricity_ratio, eq.attitude_angle], kc.stiffness.ravel(), kc.damping.ravel()])


NAMES = ("eps", "phi", "kxx", "kxy", "kyx", "kyy", "cxx", "cxy", "cyx", "cyy")


def _errors(q, ref):
    """(per-term relative errors, matrix-wise errors) of the 10 quantities."""
    per_term = np.abs(q - ref) / np.abs(ref)
    scale = np.abs(ref).copy()
    scale[2:6] = np.abs(ref[2:6]).max()
    scale[6:] = np.abs(ref[6:]).max()
    return per_term, np.abs(q - ref) / scale


def grid_study(grids):
    print()
    print(f"Grid study: max relative difference to the grid {REFINEMENT}x finer in theta and in z (perturbation)")
    coarsest = {"per term": {}, "matrix-wise": {}}
    for cavitation in ("gumbel", "reynolds"):
        for name in CASES:
            print(f"{name} / {cavitation}")
            for grid in grids:
                q = _quantities(_case(name, grid, cavitation))
                ref = _quantities(_case(name, (REFINEMENT * grid[0], REFINEMENT * grid[1]), cavitation))
                per_term, matrix = _errors(q, ref)
                worst = int(np.argmax(per_term))
                print(
                    f"  {grid[0]:>4}x{grid[1]:<3} per term {per_term.max() * 100:6.2f} % ({NAMES[worst]:3s})"
                    f"  matrix-wise {matrix.max() * 100:5.2f} %"
                    f"  eps {per_term[0] * 100:5.2f} %  phi {per_term[1] * 100:5.2f} %"
                )
                for measure, err in (("per term", per_term), ("matrix-wise", matrix)):
                    if err.max() >= TOLERANCE:
                        coarsest[measure].pop((name, cavitation), None)
                    elif (name, cavitation) not in coarsest[measure]:
                        coarsest[measure][(name, cavitation)] = grid
    for measure, found in coarsest.items():
        print()
        print(f"Coarsest grid from which on every listed grid is within 1 % of its 4x-finer grid ({measure}):")
        for cavitation in ("gumbel", "reynolds"):
            for name in CASES:
                grid = found.get((name, cavitation))
                text = "none of the grids listed" if grid is None else f"{grid[0]}x{grid[1]}"
                print(f"  {name:20s} {cavitation:9s} {text}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="two cost grids, three study grids")
    parser.add_argument("--skip-study", action="store_true")
    parser.add_argument("--skip-cost", action="store_true")
    parser.add_argument("--units-only", action="store_true", help="only the bare-LU units table")
    args = parser.parse_args()
    print("load average (1, 5, 15 min) {:.2f} {:.2f} {:.2f}".format(*os.getloadavg()), f"on {os.cpu_count()} CPUs")
    state = "on" if kernels.ENABLED else "off"
    print(f"compiled kernels (reynolds/kernels.py): {state} ({kernels.JIT_VARIABLE}=0 turns them off)")
    units_table()
    if args.units_only:
        return
    if not args.skip_cost:
        cost_table(COST_GRIDS[1:3] if args.quick else COST_GRIDS)
    if not args.skip_study:
        grid_study(STUDY_GRIDS[2:5] if args.quick else STUDY_GRIDS)


if __name__ == "__main__":
    with kernels.batch():  # the cost of a sample in batch work, as in a dataset's workers
        main()
