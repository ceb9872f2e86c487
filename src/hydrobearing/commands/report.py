"""The main job's report, ``OUT/README.md``, written for the engineer who reads it.

Every table carries its units (engineering units from :mod:`hydrobearing.plots.units`); the UQ table is
compact (mean ± its confidence interval, std, 5 % and 95 % quantiles) and sits beside the accuracy of the
surrogate that produced it; each probability comes with a sentence saying what it means physically; every
path is relative to the report folder, so the links work wherever the folder is moved or opened.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ..plots.units import display
from ..surrogates.metrics import format_goal
from ..surrogates.refine import as_tolerance

__all__ = ["probability_sentence", "surrogate_table", "uq_table", "write_main_report"]


def _rel(path: Path | str, root: Path) -> str:
    return Path(os.path.relpath(Path(path).resolve(), root.resolve())).as_posix()


def _fmt(value: float, digits: int = 4) -> str:
    if value is None or not math.isfinite(float(value)):
        return "–"
    return f"{float(value):.{digits}g}"


def _markdown(header: Sequence[str], rows: Sequence[Sequence[str]]) -> list[str]:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return lines


def surrogate_table(scores: pd.DataFrame) -> list[str]:
    """Test-split accuracy per output, in the output's display unit: R², RMSE, largest error, NRMSE."""
    rows = []
    for name, row in scores.iterrows():
        d = display(str(name))
        unit = f" {d.unit}" if d.unit else ""
        rows.append(
            [
                d.plain,
                f"{row['r2']:.5f}",
                _fmt(row["rmse"] * d.scale, 3) + unit,
                _fmt(row["max_abs_error"] * d.scale, 3) + unit,
                f"{100 * row['nrmse']:.2f} %",
            ]
        )
    return _markdown(["output", "R²", "RMSE", "largest error", "RMSE / range"], rows)


def uq_table(statistics: pd.DataFrame, rmse: Mapping[str, float] | None = None, confidence: float = 0.95) -> list[str]:
    """One row per output: mean ± half-width of its CI, std, 5 % and 95 % quantiles (display units), and the
    surrogate's test RMSE beside them when given; with a surrogate that states its error, also the share of
    each output's spread that error could explain (``surrogate_error_share``)."""
    header = ["output", f"mean ± {round(100 * confidence)} % CI", "std", "5 % quantile", "95 % quantile"]
    if rmse:
        header.append("surrogate test RMSE")
    share = "surrogate_error_share" in statistics and statistics["surrogate_error_share"].notna().any()
    if share:
        header.append("surrogate error share")
    rows = []
    for _, s in statistics.iterrows():
        d = display(str(s["name"]))
        scale = d.scale
        half = 0.5 * (s["mean_ci_high"] - s["mean_ci_low"]) * scale
        row = [
            d.plain,
            f"{_fmt(s['mean'] * scale)} ± {_fmt(half, 2)}",
            _fmt(s["std"] * scale, 3),
            _fmt(s["q05"] * scale),
            _fmt(s["q95"] * scale),
        ]
        if rmse:
            value = rmse.get(str(s["name"]))
            row.append("–" if value is None else _fmt(value * scale, 3))
        if share:
            value = s["surrogate_error_share"]
            row.append("–" if not np.isfinite(value) else f"{value:.3f}")
        rows.append(row)
    return _markdown(header, rows)


def probability_sentence(row: Mapping[str, Any], min_film_limit: float | None = None) -> str:
    """What one threshold probability means for the machine, with its value and interval."""
    p, lo, hi = float(row["probability"]), float(row["ci_low"]), float(row["ci_high"])
    conf = round(100 * float(row.get("confidence", 0.95)))
    value = f"**{p:.3g}** ({conf} % interval {lo:.3g} … {hi:.3g}; {int(row['count'])} of {int(row['n'])} samples)"
    name = str(row["name"])
    if name == "min_film_below":
        limit = f"{min_film_limit * 1e6:g} µm" if min_film_limit is not None else "the limit"
        return (
            f"- P(h_min < {limit}) = {value}: the chance that the thinnest oil film is thinner than {limit}, "
            "where surface roughness, dirt particles and misalignment start to bring the surfaces into contact "
            "(wear, wiping of the lining)."
        )
    if name == "kxx_minus_kxy_negative":
        return (
            f"- P(K_xx − K_xy < 0) = {value}: the chance that the cross-coupled stiffness K_xy exceeds the direct "
            "stiffness K_xx — the seed paper's warning sign of a bearing prone to oil whirl. It is an indicator "
            "only: it ignores the damping and the rotor's mass, so it can be near 1 while the rotor is stable."
        )
    if name == "whirl_unstable":
        return (
            f"- P(whirl unstable) = {value}: the chance that the rotor, at its running speed and with its mass "
            "per bearing, lies beyond Lund's stability threshold for these K and C — a self-excited oil whirl "
            "would grow. This is the stability verdict (stiffness, damping and mass together). Counted: "
            f"{row.get('description', '')}."
        )
    return f"- P({row.get('description', name)}) = {value}."


def write_main_report(
    out: Path,
    summary: Any,
    trained: Any,
    result: Any,
    uri: str,
    timings: Mapping[str, float],
) -> Path:
    """Write ``out/README.md`` (and ``out/timings.json``) for the main job; returns the report's path.

    ``summary`` is the dataset's ``GenerateSummary``, ``trained`` the ``TrainingResult``, ``result`` the
    ``UQResult`` of the study run through ``trained.best``.
    """
    out = Path(out)
    best = trained.best
    lines = ["# hydrobearing main job", ""]
    lines += [
        f"What this folder holds: a solver dataset of the bearing, {len(trained.runs)} surrogates trained on it "
        "and tested on held-out samples, and an uncertainty study run through the best surrogate. Units: µm, "
        "MN/m, kN·s/m, °, as in the column headers; the files themselves are SI.",
        "",
        "## Dataset",
        "",
        f"[`data/`]({_rel(out / 'data', out)}) — {summary.total_ok} ok, {summary.total_failed} failed samples; "
        f"scatter plots of every output against every input in "
        f"[`figures/dataset/`]({_rel(out / 'figures' / 'dataset', out)}).",
        "",
    ]
    lines += [
        "## Surrogates (test split)",
        "",
        f"Best: **{best}** (the highest worst-output R²). Errors are on samples no surrogate saw while training.",
        "",
    ]
    for kind, run in trained.runs.items():
        model = _rel(run.model_dir, out)
        lines += [f"### {kind}", ""]
        lines += surrogate_table(run.scores)
        if run.goal is not None:
            # R² hides per-point errors where the coefficients span decades: the goal is judged per point.
            lines += ["", f"Per point on the test split: {format_goal(run.goal)}."]
        if run.coverage is not None:
            lines += [
                "",
                f"Share of test errors inside the predicted 95 % band: {run.coverage.min():.3f} "
                f"({run.coverage.idxmin()}) to {run.coverage.max():.3f}.",
            ]
        lines += ["", f"Model: [`{model}/`]({model}); fitted in {run.fit_seconds:.1f} s."]
        parity = Path(run.model_dir).parent / f"{kind}_parity.png"
        if parity.is_file():
            lines += ["", f"![{kind}: surrogate against solver on the test split]({_rel(parity, out)})"]
        lines += [""]

    uq_dir = out / "uq"
    spec = result.spec
    n_valid = int(np.asarray(result.valid).sum())
    best_rmse = {str(k): float(v) for k, v in trained.runs[best].scores["rmse"].items()}
    lines += [
        "## Uncertainty study",
        "",
        f"{n_valid} Monte Carlo samples ({spec.sampling}) of the scattered inputs, each evaluated by the **{best}** "
        f"surrogate. Its test RMSE is given beside each output: a spread (std) much larger than that RMSE "
        "is the bearing's, not the surrogate's. A surrogate with error bars also gives the share of each output's "
        "variance its own stated error could explain, mean(σ_surrogate²) / var(output): near 1 the study does not "
        "resolve that output. Full report: "
        f"[`uq/report.md`]({_rel(uq_dir / 'report.md', out)}).",
        "",
    ]
    n_solved = int(getattr(result.evaluation, "n_solved", 0))
    if n_solved:
        tol = as_tolerance(getattr(spec.evaluator, "tolerance", None))
        lines += [
            f"{n_solved} of {len(result.samples)} samples were answered by the solver instead "
            f"(`evaluator.refine`): there the surrogate's 95 % band of a K or C term was wider than "
            f"{100 * tol.coefficient:g} % of its matrix's largest entry, of ε wider than {tol.eccentricity:g} or "
            f"of φ wider than {tol.attitude_deg:g}°. Every answer in the study is within that band or the "
            "solver's.",
            "",
        ]
    lines += uq_table(result.statistics_table(), best_rmse, spec.confidence)
    lines += [""]
    probs = result.probabilities_table()
    if len(probs):
        lines += ["What the probabilities mean:", ""]
        limit = getattr(spec.thresholds, "min_film_limit", None)
        lines += [probability_sentence(row, limit) for _, row in probs.iterrows()]
        lines += [""]
    for figure, text in (
        ("histograms.png", "distribution of each output with its 5 %, 50 % and 95 % quantiles"),
        ("sobol.png", "Sobol indices: which input drives each output's scatter"),
        ("convergence.png", "convergence of the Monte Carlo estimates"),
    ):
        if (uq_dir / figure).is_file():
            lines += [f"![{text}]({_rel(uq_dir / figure, out)})", ""]
    lines += [
        "## Tracking",
        "",
        f"Every run is in MLflow at `{uri}`; open it from the folder where the job ran:",
        "",
        f"    mlflow ui --backend-store-uri {uri} --host 127.0.0.1 --port 5000",
        "",
    ]
    lines += ["## Timings", ""]
    lines += _markdown(["stage", "wall time (s)"], [[k, f"{v:.1f}"] for k, v in timings.items()])
    lines += [""]
    path = out / "README.md"
    path.write_text("\n".join(lines))
    (out / "timings.json").write_text(json.dumps(dict(timings), indent=2))
    return path
