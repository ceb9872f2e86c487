"""Cost of one pressure solve against a bare sparse LU, and grid convergence of the forces.

Run: ``python benchmarks/solver.py [--quick]``. Prints two tables.

1. Time and peak memory of one :func:`hydrobearing.reynolds.pressure.solve_pressure` (assembly + factorization +
   solve, Gumbel cavitation) at grids 32 × 8 … 512 × 128 (θ × z), beside a bare
   ``scipy.sparse.linalg.splu`` factor-and-solve of the same matrix with the same ordering and options as
   :func:`hydrobearing.reynolds.factor.factorize` uses for the grids it leaves to SuperLU (the reference the issue's
   goal was stated in; on the grids up to 256 × 64 ``factorize`` now takes a banded Cholesky, which is cheaper,
   so the ratio there can fall below 1).
   Times are the best of several interleaved repeats (wall clock, ``time.perf_counter``). Peak memory is
   ``tracemalloc``'s peak in a separate, untimed run: it sees the numpy arrays (assembly, right-hand sides,
   fields) but not SuperLU's own C allocations, so the size of the L and U factors (values and row indices)
   is printed beside it; their sum is the memory of one solve.
2. The film force of the paper's elliptical bearing (m = 0.4) at its equilibrium position (found once on the
   default grid, then held fixed) on grids whose spacings halve, with the change between successive grids
   and the observed order p = log2(|Δf_h| / |Δf_{h/2}|).
"""

from __future__ import annotations

import argparse
import gc
import inspect
import math
import platform
import time
import tracemalloc
from collections.abc import Callable
from pathlib import Path

import numpy as np
import scipy
from scipy.sparse.linalg import splu

import hydrobearing
from hydrobearing.case import load_case, solve_case
from hydrobearing.reynolds import factor
from hydrobearing.reynolds.assembly import assemble
from hydrobearing.reynolds.grid import Grid
from hydrobearing.reynolds.loads import film_force
from hydrobearing.reynolds.pressure import solve_pressure
from hydrobearing.reynolds.problem import FilmProblem

#: The ordering and options of :func:`hydrobearing.reynolds.factor.factorize`, repeated for the bare floor (checked
#: against its source at start-up so that the floor cannot silently drift from what the solver does).
PERMC_SPEC = "MMD_AT_PLUS_A"
SPLU_OPTIONS = {"SymmetricMode": True}

TIMING_GRIDS = [(32, 8), (64, 16), (128, 32), (256, 64), (512, 128)]
CONVERGENCE_GRIDS = [(32, 9), (64, 17), (128, 33), (256, 65), (512, 129), (1024, 257)]
GOAL_GRID, GOAL_RATIO = (256, 64), 1.5
#: Timing rounds at least (the best is kept: on a shared machine most rounds are slowed by other work).
MIN_ROUNDS = 11

EXAMPLE = Path(hydrobearing.__file__).parent / "examples" / "elliptical-m0.4.toml"


def _check_floor_matches_factorize() -> None:
    source = inspect.getsource(factor.factorize)
    if f'permc_spec="{PERMC_SPEC}"' not in source or "SymmetricMode" not in source:
        raise SystemExit(
            "benchmarks/solver.py: the floor's splu arguments no longer match factor.factorize; update "
            f"PERMC_SPEC / SPLU_OPTIONS:\n{source}"
        )


def _best_times(works: list[Callable[[], object]], min_total: float) -> list[float]:
    """Best time of each of ``works``, run in turn (interleaved, so that a busy spell of the machine slows
    all of them alike), at least MIN_ROUNDS rounds and until ``min_total`` seconds have been spent."""
    best = [math.inf] * len(works)
    spent, rounds = 0.0, 0
    while rounds < MIN_ROUNDS or spent < min_total:
        for k, work in enumerate(works):
            gc.collect()
            start = time.perf_counter()
            work()
            elapsed = time.perf_counter() - start
            best[k] = min(best[k], elapsed)
            spent += elapsed
        rounds += 1
    return best


def _peak_bytes(work: Callable[[], object]) -> int:
    gc.collect()
    tracemalloc.start()
    try:
        work()
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


def timing_table(min_total: float) -> None:
    case = load_case(EXAMPLE)
    bearing, fluid, options, speed = case.bearing, case.fluid, case.options, case.speed
    position = solve_case(EXAMPLE).solution.position
    print(f"One pressure solve, {case.name}, at its equilibrium position (Gumbel: one factorization)")
    print(f"scipy {scipy.__version__}, numpy {np.__version__}, {platform.processor() or platform.machine()}")
    header = (
        f"{'grid θ×z':>10} {'unknowns':>9} {'nnz':>8} {'assemble':>9} {'solve_pressure':>14} "
        f"{'bare splu':>10} {'ratio':>6} {'numpy MB':>8} {'LU MB':>7} {'B/node':>7}"
    )
    print(header)
    print("-" * len(header))
    ratios = {}
    for n_theta, n_z in TIMING_GRIDS:
        grid = Grid(n_theta, n_z, bearing.length)
        problem = FilmProblem(bearing, fluid, grid, options)  # built once per case, as the case does
        op = assemble(problem, position, speed)
        matrix, rhs = op.matrix, op.rhs()

        def full(problem=problem):
            return solve_pressure(problem, position, speed)

        def assembly(problem=problem):
            return assemble(problem, position, speed)

        def bare(matrix=matrix, rhs=rhs):
            return splu(matrix, permc_spec=PERMC_SPEC, options=SPLU_OPTIONS).solve(rhs)

        # Same matrix, same answer: the floor does the same work, not an easier one.
        assert np.allclose(op.expand(bare()), full().raw_pressure, rtol=1e-9, atol=0.0)
        t_full, t_asm, t_bare = _best_times([full, assembly, bare], min_total)
        peak_full = _peak_bytes(full)
        lu = splu(matrix, permc_spec=PERMC_SPEC, options=SPLU_OPTIONS)
        lu_bytes = (lu.L.nnz + lu.U.nnz) * (8 + 4)  # float64 values + int32 row indices
        ratios[(n_theta, n_z)] = t_full / t_bare
        print(
            f"{f'{n_theta}×{n_z}':>10} {op.n_free:>9} {matrix.nnz:>8} {t_asm * 1e3:>7.2f}ms {t_full * 1e3:>12.2f}ms "
            f"{t_bare * 1e3:>8.2f}ms {t_full / t_bare:>6.2f} {peak_full / 2**20:>8.2f} {lu_bytes / 2**20:>7.2f} "
            f"{(peak_full + lu_bytes) / grid.size:>7.0f}"
        )
    ratio = ratios[GOAL_GRID]
    verdict = "met" if ratio <= GOAL_RATIO else "NOT met"
    print(f"goal ≤ {GOAL_RATIO}× the bare factor-and-solve at {GOAL_GRID[0]}×{GOAL_GRID[1]}: {ratio:.2f}× ({verdict})")


def convergence_table(grids: list[tuple[int, int]]) -> None:
    case = load_case(EXAMPLE)
    bearing, fluid, options, speed = case.bearing, case.fluid, case.options, case.speed
    position = solve_case(EXAMPLE).solution.position
    eps = math.hypot(position.x, position.y) / bearing.clearance
    print()
    print(
        f"Grid convergence of the film force, {case.name}, held at (x, y) = ({position.x * 1e6:.3f}, "
        f"{position.y * 1e6:.3f}) µm (ε = {eps:.4f}, the equilibrium on the default grid)"
    )
    header = f"{'grid θ×z':>10} {'fx (N)':>12} {'fy (N)':>12} {'|Δf| (N)':>11} {'|f − f_finest|/|f|':>19} {'order':>6}"
    print(header)
    print("-" * len(header))
    forces = [
        film_force(
            solve_pressure(FilmProblem(bearing, fluid, Grid(n_t, n_z, bearing.length), options), position, speed)
        )
        for n_t, n_z in grids
    ]
    finest = forces[-1]
    previous_change = None
    for k, ((n_t, n_z), f) in enumerate(zip(grids, forces, strict=True)):
        change = float(np.linalg.norm(f - forces[k - 1])) if k else None
        order = math.log2(previous_change / change) if previous_change and change else None
        error = float(np.linalg.norm(f - finest) / np.linalg.norm(finest))
        print(
            f"{f'{n_t}×{n_z}':>10} {f[0]:>12.6f} {f[1]:>12.6f} "
            f"{'' if change is None else f'{change:.3e}':>11} "
            f"{'' if k == len(grids) - 1 else f'{error:.2e}':>19} {'' if order is None else f'{order:.2f}':>6}"
        )
        previous_change = change


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats, convergence up to 512×129 only")
    args = parser.parse_args()
    _check_floor_matches_factorize()
    timing_table(min_total=0.2 if args.quick else 3.0)
    convergence_table(CONVERGENCE_GRIDS[:-1] if args.quick else CONVERGENCE_GRIDS)


if __name__ == "__main__":
    main()
