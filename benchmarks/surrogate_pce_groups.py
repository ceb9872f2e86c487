"""Polynomial chaos in the dimensionless space: how close it gets to the per-point goal, and its Sobol indices.

Fits :class:`hydrobearing.surrogates.pce.PolynomialChaosRegressor` on the general surrogate's features (ln S,
L/D, ln F/R, m, d0/F, γ) and targets (ε, φ, ln‖K̄‖, K̄/‖K̄‖, ln‖C̄‖, C̄/‖C̄‖, h_min/F), the order (2…N) and
solver chosen per target on the validation rows, then scores it on the hidden points the same way as the
network (benchmarks/surrogate_hidden.py) and prints the first-order and total Sobol indices of each target
from the coefficients (inputs uniform over the training box in the features). With ``--galerkin`` it learns
the correction to the Galerkin film's answer instead (surrogates/galerkin.py, the shipped network's form): the
answer is the film's plus the polynomial's, and the Sobol indices printed are the correction's; ``--terms 4``
takes the four-term film (the shipped network's base) instead of the one-term film.

    python benchmarks/surrogate_pce_groups.py [--dataset data/general] [--hidden data/general-hidden]
        [--orders 2,3,4,5,6] [--solvers lstsq,lasso_lars] [--galerkin [--terms 4]]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from hydrobearing import datasets
from hydrobearing.surrogates import galerkin, groups, metrics
from hydrobearing.surrogates.general import base_of, query_from_rows
from hydrobearing.surrogates.pce import PolynomialChaosRegressor
from hydrobearing.surrogates.train_general import usable


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dataset", default="data/general")
    parser.add_argument("--hidden", default="data/general-hidden")
    parser.add_argument("--orders", default="2,3,4,5,6")
    parser.add_argument("--solvers", default="lstsq,lasso_lars", help="comma-separated (surrogates/pce.py)")
    parser.add_argument("--galerkin", action="store_true", help="learn the correction to the Galerkin film")
    parser.add_argument("--terms", type=int, default=1, help="the Galerkin film's axial terms (with --galerkin)")
    args = parser.parse_args()
    rows, _ = usable(datasets.load(args.dataset))
    base = base_of(rows)
    order = np.random.default_rng(0).permutation(len(rows))
    n_val = len(rows) // 10
    val, train = rows.iloc[order[:n_val]], rows.iloc[order[n_val:]]
    qt, qv = query_from_rows(train, base), query_from_rows(val, base)
    X, Xv = groups.features(qt), groups.features(qv)
    y, yv = groups.targets(train, qt), groups.targets(val, qv)
    cavitation = galerkin.data_cavitation(base)

    def film(features):  # the base answer the polynomial corrects (zero without --galerkin)
        return galerkin.answer(features, cavitation, args.terms)[0] if args.galerkin else 0.0

    y, yv = y - film(X), yv - film(Xv)
    start = time.perf_counter()
    pce = PolynomialChaosRegressor(orders=[int(o) for o in args.orders.split(",")], solvers=args.solvers.split(","))
    pce.fit(X, y, Xv, yv)
    print(f"PCE fitted on {len(X)} rows in {time.perf_counter() - start:.0f} s")
    print(pce.selection_.assign(target=[groups.TARGETS[j] for j in pce.selection_["output"]]).to_string(index=False))

    hidden = datasets.load(args.hidden)
    ok = hidden[hidden["status"] == "ok"].reset_index(drop=True)
    qh = query_from_rows(ok, base_of(hidden))
    Xh = groups.features(qh)
    predicted = groups.outputs(pce.predict(Xh) + film(Xh), qh)
    frame = ok.copy()
    frame[list(groups.OUTPUTS)] = predicted
    summary = metrics.goal_summary(metrics.point_errors(ok, frame))
    print("PCE on the hidden points: " + metrics.format_goal(summary))
    scores = metrics.score_outputs(ok, frame, groups.OUTPUTS)
    print(scores[["r2"]].T.to_string())
    first, total = pce.sobol_indices()
    print(f"\nSobol indices (first / total) of each {'correction' if args.galerkin else 'target'} over the features:")
    print("target             " + "  ".join(f"{f:>18}" for f in groups.FEATURES))
    for j, target in enumerate(groups.TARGETS):
        cells = "  ".join(f"{first[i, j]:8.3f} /{total[i, j]:8.3f}" for i in range(len(groups.FEATURES)))
        print(f"{target:<18} {cells}")


if __name__ == "__main__":
    main()
