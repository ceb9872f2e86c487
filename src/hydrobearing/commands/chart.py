"""``hydrobearing chart CASE.toml --out DIR [--sommerfeld 0.01:10:40] [--surrogate MODEL]``: design charts.

From the solver by default (:func:`hydrobearing.studies.chart.design_chart`); with ``--surrogate`` the same
chart from a trained surrogate, with an error band. The surrogate side is a narrow adapter,
:func:`surrogate_chart`: it builds the surrogate's input rows from the case and the loads of the S grid,
converts the dimensional predictions to the chart's groups, and takes the band from the surrogate's own
predictive spread when it reports one (a ``<output>_std`` column, band ±2σ), else from the test RMSE
written beside the model by ``hydrobearing train`` (``<kind>_test_metrics.csv``), and says which.
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..case import Case, load_case
from ..errors import InvalidParameterError
from ..fileio.toml import read_toml
from ..plots.chart import OUTSIDE_MESSAGE
from ..studies.chart import CHART_COLUMNS, ChartTable, load_for_sommerfeld, parse_sommerfeld_range

#: Default Sommerfeld range of a chart: heavy (ε ≈ 0.9) to light load (ε ≈ 0.05) for a plain bearing.
DEFAULT_SOMMERFELD = "0.01:10:40"
#: A band of ±2 predictive standard deviations (≈ 95 % for a Gaussian predictive distribution).
STD_BAND_FACTOR = 2.0
_K = ("kxx", "kxy", "kyx", "kyy")
_C = ("cxx", "cxy", "cyx", "cyy")


@dataclass(frozen=True, eq=False)
class SurrogateChart:
    """A chart from a surrogate: the table, the band half-widths per column, what the band is, and how many
    points lay outside the surrogate's training box (those are drawn all the same, and counted)."""

    table: ChartTable
    band: dict[str, np.ndarray]
    band_label: str
    outside: int


def _case_inputs(raw: dict[str, Any], case: Case) -> dict[str, float]:
    """The surrogate inputs a case file fixes (SI), read from the file's own tables."""
    bearing, fluid = raw.get("bearing", {}), raw.get("fluid", {})
    return {
        "speed": float(case.speed),
        "preload": float(bearing.get("preload", 0.0)),
        "wear_depth": float(bearing.get("wear_depth", 0.0)),
        "wear_angle_deg": float(bearing.get("wear_angle_deg", 0.0)),
        "viscosity": float(fluid.get("viscosity", case.fluid.viscosity)),
        "clearance": float(case.bearing.clearance),
    }


def _test_rmse(model_path: str) -> dict[str, float] | None:
    """Per-output test RMSE (SI) from ``<kind>_test_metrics.csv`` beside a model directory, if there."""
    path = Path(model_path)
    if not path.is_dir():
        return None
    metrics = path.parent / f"{path.name}_test_metrics.csv"
    if not metrics.is_file():
        return None
    import pandas as pd

    frame = pd.read_csv(metrics, index_col=0)
    return {str(k): float(v) for k, v in frame["rmse"].items()} if "rmse" in frame else None


def surrogate_chart(case_path: str | Path, sommerfeld: np.ndarray, model: Any, model_path: str) -> SurrogateChart:
    """The design chart of a case from a surrogate (``predict``, ``input_names``, ``output_names``)."""
    import pandas as pd

    raw = read_toml(case_path, "case file")
    case = load_case(case_path)
    if case.load is None:
        raise InvalidParameterError("case must give [operation] load for a design chart (the load is swept)")
    fixed = _case_inputs(raw, case)
    loads = np.array([load_for_sommerfeld(case, float(s)) for s in sommerfeld])
    rows = {}
    for name in model.input_names:
        if name == "load":
            rows[name] = loads
        elif name in fixed:
            rows[name] = np.full(loads.shape, fixed[name])
        else:
            raise InvalidParameterError(f"the surrogate takes input {name!r}, which a case file does not fix")
    predicted = model.predict(pd.DataFrame(rows))
    needed = ("eccentricity_ratio", "attitude_angle_deg", *_K, *_C)
    missing = [n for n in needed if n not in predicted]
    if missing:
        raise InvalidParameterError(f"the surrogate does not predict {', '.join(missing)}: no chart from it")

    f, omega = case.bearing.clearance, case.speed
    # Per column: the factor from the dimensional output to the chart's group, per row.
    to_group = {
        "eccentricity_ratio": ("eccentricity_ratio", np.ones_like(loads)),
        "attitude_angle_deg": ("attitude_angle_deg", np.ones_like(loads)),
        **{f"{n}_bar": (n, f / loads) for n in _K},
        **{f"{n}_bar": (n, f * omega / loads) for n in _C},
        "min_film_bar": ("min_film", np.full(loads.shape, 1.0 / f)),
        **{n: (n, np.ones_like(loads)) for n in (*_K, *_C, "min_film")},
    }
    columns = {k: np.full(loads.shape, math.nan) for k in CHART_COLUMNS}
    columns["sommerfeld"] = np.asarray(sommerfeld, float)
    columns["load"] = loads
    for column, (output, factor) in to_group.items():
        if output in predicted:
            columns[column] = predicted[output].to_numpy(float) * factor

    band: dict[str, np.ndarray] = {}
    spread = [n for n in needed if f"{n}_std" in predicted]
    if spread:
        band_label = f"±{STD_BAND_FACTOR:g}σ of the surrogate's predictive distribution"
        for column, (output, factor) in to_group.items():
            if f"{output}_std" in predicted:
                band[column] = STD_BAND_FACTOR * predicted[f"{output}_std"].to_numpy(float) * np.abs(factor)
    else:
        rmse = _test_rmse(model_path)
        if rmse:
            band_label = "± test RMSE (this surrogate reports no uncertainty)"
            for column, (output, factor) in to_group.items():
                if output in rmse:
                    band[column] = rmse[output] * np.abs(factor)
        else:
            band_label = "no band: the surrogate reports no uncertainty and no test metrics were found"
    outside = int(np.asarray(predicted.get("outside_training_box", np.zeros(loads.size, bool))).sum())
    messages = tuple(
        OUTSIDE_MESSAGE if flag else ""
        for flag in np.asarray(predicted.get("outside_training_box", np.zeros(loads.size, bool)))
    )
    b = case.bearing
    table = ChartTable(
        columns,
        messages,
        case.name,
        float(case.speed),
        float(b.clearance),
        float(b.stator_radius),
        float(b.length),
        float(case.fluid.viscosity),
        source=f"surrogate {model_path}",
    )
    return SurrogateChart(table, band, band_label, outside)


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "chart",
        help="design charts: ε, φ, K̄, C̄, h_min/F, friction and flow against the Sommerfeld number",
        description="Sweep the load of a case at its geometry, oil and speed so that the Sommerfeld number "
        "S = μ ω L R³ / (π W F²) spans the given range, and write the design charts (ε and φ, the four K̄ = K F/W "
        "and four C̄ = C F ω/W, h_min/F, the friction and side-flow groups against S on a log axis) and "
        "chart.csv. From the solver by default, from a trained surrogate with --surrogate (with its error band).",
    )
    p.add_argument("case", metavar="CASE.toml", help="a loaded case file (its load is swept; see docs/solver.md)")
    p.add_argument("--out", required=True, metavar="DIR", help="folder for chart.csv and the PNG figures")
    p.add_argument(
        "--sommerfeld",
        default=DEFAULT_SOMMERFELD,
        metavar="START:STOP:COUNT",
        help=f"Sommerfeld numbers, spaced evenly in log S (default {DEFAULT_SOMMERFELD})",
    )
    p.add_argument("--surrogate", metavar="MODEL", default=None, help="model directory or MLflow URI (models:/…)")
    p.add_argument("--tracking-uri", default=None, help="MLflow tracking URI for models:/ and runs:/")
    p.add_argument("--no-progress", action="store_true", help="no progress line")
    p.set_defaults(func=_run)


def _progress_line(done: int, total: int, s: float) -> None:
    # A terminal gets one line, rewritten; a log gets a line every tenth of the points.
    if sys.stderr.isatty():
        print(f"\r  point {done}/{total}  S = {s:.3g}", end="" if done < total else "\n", file=sys.stderr, flush=True)
    elif done == total or done % max(1, total // 10) == 0:
        print(f"  point {done}/{total}  S = {s:.3g}", file=sys.stderr, flush=True)


def _run(args: argparse.Namespace) -> int:
    from ..plots.chart import chart_figures

    sommerfeld = parse_sommerfeld_range(args.sommerfeld)
    out = Path(args.out)
    if args.surrogate is None:
        from ..studies.chart import design_chart

        print(f"solving {sommerfeld.size} points, S = {sommerfeld[0]:g} … {sommerfeld[-1]:g}", file=sys.stderr)
        table = design_chart(args.case, sommerfeld, progress=None if args.no_progress else _progress_line)
        band, band_label, note = None, None, ""
    else:
        from .. import surrogates

        model = surrogates.load(args.surrogate, tracking_uri=args.tracking_uri)
        chart = surrogate_chart(args.case, sommerfeld, model, args.surrogate)
        table, band, band_label = chart.table, chart.band, chart.band_label
        note = f"band: {band_label}"
        if chart.outside:
            note += f"; {chart.outside} of {len(table)} points lie outside the surrogate's training box"
    csv_path = table.to_csv(out / "chart.csv")
    paths = chart_figures(table, out, band=band, band_label=band_label)
    failed = [m for m in table.message if m and m != OUTSIDE_MESSAGE]
    print(f"wrote {csv_path} and {len(paths)} figures in {out}")
    if note:
        print(note)
    if failed:
        print(f"{len(failed)} of {len(table)} points failed (NaN rows, reason in chart.csv); first: {failed[0]}")
    ok = np.isfinite(table["eccentricity_ratio"])
    if not ok.any():
        print("error: no point of the chart solved", file=sys.stderr)
        return 1
    return 0
