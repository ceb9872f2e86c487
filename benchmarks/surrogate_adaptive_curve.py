"""Adaptive sampling against plain LHS: general surrogates trained on more or fewer rows, scored on hidden points.

Each ``--model`` is ``KIND=PATH``: KIND ``plain`` (rows of an LHS dataset only), ``adaptive`` (LHS rows and
samples an ``[adaptive]`` round picked where the members disagreed) or ``adaptive2`` (two such rounds), PATH a
saved general surrogate. Every model is scored on the same hidden points (fresh solver runs on a finer grid):
per point the worst K or C term's error against its matrix's largest entry, its 95th percentile and maximum,
and |Δε|, |Δφ|. Prints the table and draws each kind's curves against the number of rows each was fitted on.

    python benchmarks/surrogate_adaptive_curve.py --model plain=models/a --model adaptive=models/b \\
        [--hidden data/general-hidden] [--out docs/surrogates-general-adaptive.png]
"""

from __future__ import annotations

import argparse
import os
import platform
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from hydrobearing import datasets
from hydrobearing.surrogates import metrics
from hydrobearing.surrogates.general import GeneralSurrogate, base_of, query_from_rows

KINDS = {
    "plain": ("plain LHS", "C1", "s"),
    "adaptive": ("LHS + an adaptive round", "C0", "o"),
    "adaptive2": ("LHS + two adaptive rounds", "C2", "^"),
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", action="append", required=True, help="KIND=PATH, KIND plain, adaptive or adaptive2")
    parser.add_argument("--hidden", default="data/general-hidden")
    parser.add_argument("--out", default="report/adaptive_curve.png")
    args = parser.parse_args()
    hidden = datasets.load(args.hidden)
    base = base_of(hidden)
    hidden = hidden[hidden["status"] == "ok"].reset_index(drop=True)
    query = query_from_rows(hidden, base)
    rows = []
    for item in args.model:
        kind, _, path = item.partition("=")
        if kind not in KINDS or not path:
            parser.error(f"--model takes KIND=PATH with KIND one of {list(KINDS)}; got {item!r}")
        model = GeneralSurrogate.load(path)
        goal = metrics.goal_summary(metrics.point_errors(hidden, model.predict(query)))
        rows.append((kind, model.n_train_, goal, path))
    print(f"{platform.node()}, {os.cpu_count()} cores; {len(hidden)} hidden points of {args.hidden}")
    print(f"{'kind':<9} {'rows':>7} {'p95 %':>7} {'max %':>7} {'|de|':>7} {'|dphi|':>7}  model")
    for kind, n, g, path in sorted(rows, key=lambda r: (r[0], r[1])):
        print(
            f"{kind:<9} {n:>7} {100 * g['coefficient_p95']:>7.2f} {100 * g['coefficient_max']:>7.2f} "
            f"{g['eccentricity_max']:>7.4f} {g['attitude_deg_max']:>7.3f}  {path}"
        )
    fig, ax = plt.subplots(figsize=(6.4, 5.0))
    for kind, (label, color, marker) in KINDS.items():
        mine = sorted((n, g) for k, n, g, _ in rows if k == kind)
        if not mine:
            continue
        n = [m[0] for m in mine]
        ax.semilogy(n, [100 * m[1]["coefficient_p95"] for m in mine], marker + "-", color=color, label=f"{label}: p95")
        ax.semilogy(n, [100 * m[1]["coefficient_max"] for m in mine], marker + "--", color=color, label=f"{label}: max")
    ax.axhline(100 * metrics.GOAL["coefficient_p95"], color="0.4", ls=":", lw=1, label="goal p95")
    ax.axhline(100 * metrics.GOAL["coefficient_max"], color="0.4", ls="-.", lw=1, label="goal max")
    ax.set_xlabel("rows fitted (solver samples, 128 × 32)")
    ax.set_ylabel("worst K, C term error / matrix max, %")
    ax.set_title(
        f"General surrogate on {len(hidden)} hidden points (160 × 40): adaptive rows against plain LHS", fontsize=9
    )
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.15), ncol=2)
    fig.tight_layout()
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    print(f"figure: {out}")


if __name__ == "__main__":
    np.set_printoptions(precision=4)
    main()
