"""How close a film with more axial Galerkin terms comes to the solver, on hidden points: the base-film lead.

The general surrogate corrects the one-term Galerkin film (dynamics/galerkin_film.py); its worst hidden point
is where that film's single axial shape merges two pressure zones later than the real film. This script solves
each hidden point's film with 1, 2, … axial terms (dynamics/galerkin_terms.py, Reynolds cavitation sharp and
smoothed as the surrogate's film is, one bearing at a time, started from the batched film's equilibrium) and,
beside them, the batched smoothed film the surrogate uses and the batched smoothed four-term film
(dynamics/galerkin_terms_batched.py, 180 nodes). It prints, against the hidden points' solver
answers, the goal's figures (each K and C term against its matrix's largest entry: median, 95th percentile and
maximum over all terms; max |Δε|, |Δφ|), the points over 3 %, the CPU a bearing, and the worst points' term
errors side by side.

    python benchmarks/galerkin_terms.py [--hidden data/general-hidden] [--terms 1,2,3,4]
        [--cavitation sharp,smoothed] [--stride 1] [--workers 2]

Measured 25 December on the 150 general hidden points (docs/surrogates-general.md, "A better film as the
base?"): sharp, p95 2.21, 1.38, 1.35, 1.13 % and max 16.2, 17.1, 16.8, 20.6 % with 1–4 terms; smoothed, four
terms max 7.7 % (the batched smoothed one-term film: p95 1.97 %, max 16.0 %).
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pandas as pd

from hydrobearing import datasets
from hydrobearing.dynamics import galerkin_film, galerkin_terms, galerkin_terms_batched
from hydrobearing.surrogates import groups, metrics
from hydrobearing.surrogates.galerkin import bores
from hydrobearing.surrogates.general import base_of, query_from_rows


def answer_frame(eps, phi, k_bar, c_bar, h_bar, query: pd.DataFrame) -> pd.DataFrame:
    """Dimensionless film answers as the solver's dimensional outputs (K N/m, C N·s/m), by the groups' rule."""
    learned = np.column_stack([eps, phi, groups.size_and_shape(k_bar), groups.size_and_shape(c_bar), h_bar])
    return pd.DataFrame(groups.outputs(learned, query), columns=list(groups.OUTPUTS))


def _one(args: tuple) -> tuple:
    bore, ld, s, terms, start, smoothing, stride = args
    t0 = time.process_time()
    try:
        eq = galerkin_terms.equilibrium(bore, ld, s, terms=terms, start=start, smoothing=smoothing, stride=stride)
    except ArithmeticError:
        return None, time.process_time() - t0
    answer = (eq.eccentricity_ratio, eq.attitude_angle_deg, eq.stiffness, eq.damping, eq.min_film)
    return answer, time.process_time() - t0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--hidden", default="data/general-hidden", help="a solved dataset of hidden points")
    parser.add_argument("--terms", default="1,2,3,4", help="numbers of axial terms, comma-separated")
    parser.add_argument(
        "--cavitation", default="sharp,smoothed", help="Reynolds cavitation sharp and/or smoothed, comma-separated"
    )
    parser.add_argument(
        "--stride",
        type=int,
        default=1,
        help="the n-term films on every (1), second (2) or fourth (4) node of 360 (same smoothing in rad)",
    )
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    hidden = datasets.load(args.hidden)
    base = base_of(hidden)
    hidden = hidden[hidden.status == "ok"].reset_index(drop=True)
    query = query_from_rows(hidden, base)
    X = groups.features(query)
    bore = bores(X)
    ld, s = X[:, 1], np.exp(X[:, 0])
    print(f"{len(hidden)} points of {args.hidden}; {platform.node()}, {os.cpu_count()} CPUs, load {os.getloadavg()}")

    t0 = time.process_time()
    smooth = galerkin_film.equilibrium(bore, ld, s)
    per_row = (time.process_time() - t0) / len(X)
    sharp = galerkin_film.equilibrium(bore, ld, s, smoothing=None)
    t0 = time.process_time()
    four = galerkin_terms_batched.equilibrium(bore, ld, s)
    per_row_four = (time.process_time() - t0) / len(X)
    films = {
        "one term, smoothed (batched)": (smooth, per_row),
        "4 terms, smoothed, 180 nodes (batched)": (four, per_row_four),
    }
    start = [
        (e * math.sin(math.radians(p)), -e * math.cos(math.radians(p)))
        for e, p in zip(sharp.eccentricity_ratio, sharp.attitude_angle_deg, strict=True)
    ]
    rows, worst = [], {}
    for name, (eq, cost) in films.items():
        answers = answer_frame(
            eq.eccentricity_ratio, eq.attitude_angle_deg, eq.stiffness, eq.damping, eq.min_film, query
        )
        rows.append(_row(name, hidden, answers, cost, worst))
    with ProcessPoolExecutor(args.workers) as pool:
        variants = [(c, int(t)) for c in args.cavitation.split(",") for t in args.terms.split(",")]
        for cavitation, terms in variants:
            # The smoothing's width is in units of Δθ²: divided by stride² it stays the same in radians.
            smoothing = {"sharp": None, "smoothed": galerkin_film.SMOOTHING / args.stride**2}[cavitation]
            work = [(bore[i], ld[i], s[i], terms, start[i], smoothing, args.stride) for i in range(len(X))]
            results = list(pool.map(_one, work, chunksize=4))
            failed = [r[0] is None for r in results]
            blank = (np.nan, np.nan, np.full(4, np.nan), np.full(4, np.nan), np.nan)
            eps, phi, k, c, h = (np.array(v) for v in zip(*(r[0] or blank for r in results), strict=True))
            cost = float(np.mean([r[1] for r in results]))
            nodes = f", {360 // args.stride} nodes" if args.stride != 1 else ""
            name = f"{terms} term{'s' if terms > 1 else ''}, {cavitation}{nodes} (one bearing at a time)"
            answers = answer_frame(eps, phi, k, c, h, query)
            rows.append(_row(name, hidden, answers, cost, worst, failed=sum(failed)))
    table = pd.DataFrame(rows).set_index("film")
    with pd.option_context("display.width", 200, "display.max_columns", 20):
        print(table.round(4).to_string())
        side = pd.DataFrame(worst)
        print("\nworst K or C term per point (%), the 12 worst points of the first film:")
        print((100 * side.loc[side.iloc[:, 0].sort_values(ascending=False).index[:12]]).round(2).to_string())


def _row(name, true, answers, cost, worst, failed=0) -> dict:
    errors = metrics.point_errors(true, answers)
    summary = metrics.goal_summary(errors.dropna())
    point = errors[["k_worst", "c_worst"]].max(axis=1)
    worst[name] = point
    return {
        "film": name,
        "median %": 100 * summary["coefficient_median"],
        "p95 %": 100 * summary["coefficient_p95"],
        "max %": 100 * summary["coefficient_max"],
        "points > 3 %": int((point > 0.03).sum()),
        "max |Δε|": summary["eccentricity_max"],
        "max |Δφ| deg": summary["attitude_deg_max"],
        "CPU ms a bearing": 1000 * cost,
        "failed": failed,
    }


if __name__ == "__main__":
    main()
