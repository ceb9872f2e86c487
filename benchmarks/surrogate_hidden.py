"""Accuracy of a general surrogate on hidden points: fresh solver runs on a finer grid, drawn independently.

Scores the model (default: the packaged ``hydrobearing.surrogates.pretrained()``) on a dataset of hidden points
(default ``data/general-hidden``, written by ``hydrobearing generate datasets/general-hidden.toml``) the way a
user judges it: per point, each K and C term's error against the largest entry of its matrix, |Δε|, |Δφ|;
their median, 95th percentile and maximum against the goal; R² per output; the share of errors inside the
predicted 95 % band; the worst points with their groups; and a figure of the worst term error against S.

    python benchmarks/surrogate_hidden.py [--model pretrained] [--hidden data/general-hidden] [--out report/hidden]

The main job's models are scored the same way on its own box: ``hydrobearing generate datasets/demo-hidden.toml
--out data/demo-hidden``, then ``--model report/models/ensemble --hidden data/demo-hidden --training-grid 128x32``
(or ``report/models/nn``, ``report/models/pce``).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from hydrobearing import datasets, surrogates
from hydrobearing.surrogates import groups, metrics
from hydrobearing.surrogates.ensemble import Z95, coverage
from hydrobearing.surrogates.general import GeneralSurrogate, base_of, query_from_rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", default="pretrained")
    parser.add_argument("--hidden", default="data/general-hidden")
    parser.add_argument("--out", default="report/hidden")
    parser.add_argument("--worst", type=int, default=8)
    parser.add_argument(
        "--label", default=None, help="the model's name in the figure's title (default: by its kind and domain)"
    )
    parser.add_argument(
        "--training-grid",
        default=None,
        metavar="NxM",
        help="also re-solve the hidden points on this grid (the training data's): the data floor of the goal",
    )
    parser.add_argument(
        "--refine",
        default=None,
        metavar="TOLERANCES",
        help="also answer the hidden points with surrogates.refine.predict_or_solve at these comma-separated K/C "
        "band tolerances (e.g. 0.01,0.02,0.03): the share re-solved, the errors and the time of each",
    )
    parser.add_argument("--workers", type=int, default=2, help="processes for the re-solves of --refine")
    args = parser.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    model = surrogates.load(args.model)
    frame = datasets.load(args.hidden)
    ok = frame[frame["status"] == "ok"].reset_index(drop=True)
    print(f"{args.hidden}: {len(frame)} hidden points, {len(frame) - len(ok)} failed in the solver (left out)")
    query = query_from_rows(ok, base_of(frame))
    general = isinstance(model, GeneralSurrogate)
    # A model of one bearing (the main job's, datasets/demo-hidden.toml) is queried on its own input columns.
    predicted = model.predict(query if general else ok[list(model.input_names)])
    errors = metrics.point_errors(ok, predicted)
    summary = metrics.goal_summary(errors)
    scores = metrics.score_outputs(ok, predicted, groups.OUTPUTS)
    if general:
        half = Z95 * predicted[[f"{n}_std" for n in groups.OUTPUTS]].to_numpy()
        err = predicted[list(groups.OUTPUTS)].to_numpy() - ok[list(groups.OUTPUTS)].to_numpy(dtype=float)
        cover = dict(zip(groups.OUTPUTS, coverage(err, half).tolist(), strict=True))
    else:  # no error bars to check
        cover = {name: float("nan") for name in groups.OUTPUTS}
    print(metrics.format_goal(summary))
    if general:
        print(f"outside the domain: {int(predicted['outside_domain'].sum())} of {len(ok)}")
    print("\noutput              R²         share of errors inside the 95 % band")
    for name in groups.OUTPUTS:
        print(f"{name:<19} {scores.loc[name, 'r2']:.6f}   {cover[name]:.3f}")
    g = groups.groups(query)
    worst = np.maximum(errors["k_worst"], errors["c_worst"]).to_numpy()
    order = np.argsort(worst)[::-1][: args.worst]
    print(f"\nworst {len(order)} points (term error / matrix max):")
    print("   S      L/D    F/R      m     d0/F  gamma   eps    K worst  C worst  |d eps|  |d phi|")
    for i in order:
        r = g.iloc[i]
        print(
            f"{r.sommerfeld:6.3f} {r.length_to_diameter:5.2f} {r.clearance_ratio:.2e} {r.preload:5.2f} "
            f"{r.wear_ratio:5.2f} {r.wear_angle_deg:6.1f} {ok['eccentricity_ratio'].iloc[i]:5.3f} "
            f"{100 * errors['k_worst'].iloc[i]:6.2f} % {100 * errors['c_worst'].iloc[i]:6.2f} % "
            f"{errors['eccentricity_ratio'].iloc[i]:.4f}  {errors['attitude_angle_deg'].iloc[i]:.2f}°"
        )
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), constrained_layout=True)
    for ax, column, label in ((axes[0], "k_worst", "stiffness K"), (axes[1], "c_worst", "damping C")):
        sc = ax.scatter(g["sommerfeld"], 100 * errors[column], c=ok["eccentricity_ratio"], cmap="viridis", s=18)
        ax.axhline(100 * metrics.GOAL["coefficient_p95"], color="C1", ls="--", label="goal, 95th percentile")
        ax.axhline(100 * metrics.GOAL["coefficient_max"], color="C3", ls=":", label="goal, maximum")
        ax.set_xscale("log")
        ax.set_xlabel("Sommerfeld number S = μωLR³/(πWF²)")
        ax.set_ylabel(f"worst {label} term error / matrix max, %")
        ax.set_title(f"{label}: {len(ok)} hidden points")
        ax.legend(fontsize=8)
        fig.colorbar(sc, ax=ax, label="eccentricity ratio ε")
    if args.label is None:
        # An ensemble trained on one bearing (the main job's) has a single L/D in its domain.
        one_bearing = not general or np.ptp(model.bounds["length_to_diameter"]) == 0
        args.label = "Main-job surrogate" if one_bearing else "General surrogate"
    fig.suptitle(f"{args.label} ({type(model).__name__}) against fresh solver runs (finer grid)")
    fig.savefig(out / "hidden_errors.png", dpi=120)
    record = {
        "goal": summary,
        "r2": scores["r2"].to_dict(),
        "coverage_95": cover,
        "machine": f"{platform.node()} {os.cpu_count()} cores, load {os.getloadavg()}",
    }
    if args.training_grid:
        record["training_grid"] = data_floor(ok, predicted, args.training_grid, base_of(frame))
    if args.refine:
        if not general:
            raise SystemExit("--refine needs a model with error bars (an ensemble)")
        tolerances = [float(t) for t in args.refine.split(",")]
        record["refine"] = refine_study(model, ok, query, tolerances, args.workers)
        band_figure(predicted, errors, tolerances, out / "hidden_refine.png", args.label)
    (out / "hidden.json").write_text(json.dumps(record, indent=2))
    errors.assign(**{k: g[k] for k in g}).to_csv(out / "hidden_point_errors.csv", index=False)
    print(f"\nwrote {out / 'hidden_errors.png'}, {out / 'hidden.json'}")


def refine_study(model, hidden, query, tolerances: list[float], workers: int) -> list[dict]:
    """The hidden points answered by :func:`~hydrobearing.surrogates.refine.predict_or_solve`: per K/C band
    tolerance (ε and φ at the goal's maximum), the share the solver answered, the goal figures, the time."""
    import time

    from hydrobearing.reynolds import kernels
    from hydrobearing.surrogates.refine import SOURCE, Tolerance, predict_or_solve

    rows = []
    print(
        f"\nre-solve where a band is wide (predict_or_solve, solver on the model's training grid, {workers} workers):"
    )
    for tol in tolerances:
        start = time.perf_counter()
        with kernels.batch():
            answered = predict_or_solve(model, query, Tolerance(coefficient=tol), workers=workers)
        seconds = time.perf_counter() - start
        solved = (answered[SOURCE] != "surrogate").to_numpy()
        summary = metrics.goal_summary(metrics.point_errors(hidden, answered))
        print(
            f"  K/C band > {100 * tol:g} %: {100 * solved.mean():5.1f} % re-solved in {seconds:5.1f} s; "
            + metrics.format_goal(summary)
        )
        rows.append({"tolerance": tol, "share_solved": float(solved.mean()), "seconds": seconds, "goal": summary})
    return rows


def band_figure(predicted, errors, tolerances: list[float], path: Path, label: str) -> None:
    """Each hidden point's worst K/C error against its widest stated K/C band (both / the matrix's largest
    entry): the points right of a tolerance go to the solver under ``--refine``; those above the diagonal
    had an error wider than their band."""
    from hydrobearing.surrogates.refine import coefficient_band

    band = coefficient_band(predicted)
    worst = np.maximum(errors["k_worst"], errors["c_worst"]).to_numpy()
    fig, ax = plt.subplots(figsize=(6.4, 5.0), constrained_layout=True)
    ax.scatter(100 * band, 100 * worst, s=14, color="C0", label=f"{len(worst)} hidden points")
    lim = (0.8 * 100 * min(band.min(), worst[worst > 0].min()), 1.25 * 100 * max(band.max(), worst.max()))
    ax.plot(lim, lim, color="0.5", lw=0.8, label="error = stated 95 % band")
    for k, tol in enumerate(sorted(tolerances)):
        share = np.mean(band > tol)
        ax.axvline(
            100 * tol,
            color=f"C{k + 1}",
            ls="--",
            label=f"K/C band tolerance {100 * tol:g} % ({100 * share:.0f} % of points beyond)",
        )
    ax.axhline(100 * metrics.GOAL["coefficient_max"], color="C3", ls=":", label="goal, maximum error")
    ax.set(xscale="log", yscale="log", xlim=lim, ylim=lim)
    ax.set_xlabel("widest stated 95 % band of a K or C term / matrix max, %")
    ax.set_ylabel("worst K or C term error / matrix max, %")
    ax.set_title(f"{label}: which points the solver answers (--refine)")
    ax.legend(fontsize=8, loc="upper left")
    fig.savefig(path, dpi=120)
    plt.close(fig)
    print(f"wrote {path}")


def data_floor(hidden, predicted, grid: str, base) -> dict:
    """Re-solve the hidden points on ``grid`` ("NxM", the training data's grid) and print two figures: the
    training grid's own error against the hidden grid (what a surrogate that reproduced its data exactly
    would score: the floor of the goal on these data) and the model's error against the re-solves (its
    fitting error alone)."""
    import copy

    from hydrobearing.datasets.spec import DERIVED_INPUTS, INPUT_PATHS
    from hydrobearing.surrogates.solving import solve_rows

    n_theta, n_z = (int(v) for v in grid.lower().split("x"))
    coarse_base = copy.deepcopy(dict(base))
    coarse_base["grid"] = {"n_theta": n_theta, "n_z": n_z}
    names = [c for c in hidden.columns if c in INPUT_PATHS or c in DERIVED_INPUTS]
    resolved = solve_rows(hidden[names].reset_index(drop=True), coarse_base)
    floor = metrics.goal_summary(metrics.point_errors(hidden.reset_index(drop=True), resolved))
    fit = metrics.goal_summary(metrics.point_errors(resolved, predicted.reset_index(drop=True)))
    print(f"\n{grid} re-solves against the hidden grid (the data floor): " + metrics.format_goal(floor))
    print(f"the model against the {grid} re-solves (its fitting error): " + metrics.format_goal(fit))
    return {"grid": grid, "data_floor": floor, "fit_error": fit}


if __name__ == "__main__":
    main()
