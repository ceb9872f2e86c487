"""``hydrobearing sweep CASE.toml --speeds 50:550:21 [--out DIR]`` and ``hydrobearing paper-studies OUTDIR``.

Parsing, one library call (:func:`hydrobearing.studies.speed_sweep` / :func:`~hydrobearing.studies.paper_studies`),
printing. The sweep writes ``<stem>_sweep.csv``, ``<stem>_ross.json`` and the PNG figures of
:mod:`hydrobearing.plots.sweep` into DIR.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

from ..errors import InvalidParameterError
from ..reynolds.cavitation import CAVITATION_MODELS, DEFAULT_CAVITATION
from ..runtime.memory import check_table

#: Columns a sweep keeps per speed (scalars, K, C and their dimensionless forms), for the memory estimate.
_SWEEP_COLUMNS = 40


def _count(text: str) -> int:
    # "1e11" is a count too: read it exactly when it is a whole number, refuse it otherwise.
    value = float(text)
    if not value.is_integer():
        raise ValueError
    return int(value)


def parse_speeds(text: str) -> np.ndarray:
    """``"start:stop:count"`` (inclusive, ``count`` ≥ 2 points) or a comma list ``"100,200,300"``, rad/s."""
    try:
        if ":" in text:
            parts = text.split(":")
            if len(parts) != 3:
                raise ValueError
            start, stop, count = float(parts[0]), float(parts[1]), _count(parts[2])
            if count < 2 or not (0 < start < stop) or not math.isfinite(stop):
                raise ValueError
            values = None
        else:
            values = np.array([float(v) for v in text.split(",")])
            if values.size == 0 or np.any(~np.isfinite(values)) or np.any(values <= 0):
                raise ValueError
    except ValueError:
        raise InvalidParameterError(
            f"speeds must be START:STOP:COUNT (0 < START < STOP, COUNT >= 2) or a comma list of positive "
            f"speeds, rad/s; got {text!r}"
        ) from None
    if values is not None:
        return values
    # Each point is a row of every sweep column (and a solve): refuse a count that cannot fit first.
    check_table(f"--speeds count {count}", count, _SWEEP_COLUMNS)
    return np.linspace(start, stop, count)


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``sweep`` and ``paper-studies`` to the ``hydrobearing`` command."""
    p = subparsers.add_parser(
        "sweep",
        help="equilibrium, K, C and stability of a loaded case against speed (CSV, PNG, ROSS JSON)",
        description="Solve the equilibrium, the eight dynamic coefficients and Lund's stability of CASE.toml "
        "at each speed, and write the table as CSV, the figures as PNG and the coefficients in the layout "
        "of ROSS's BearingElement (JSON).",
    )
    p.add_argument("case", metavar="CASE.toml", help="case file with [operation] load")
    p.add_argument("--speeds", default="50:550:21", help="START:STOP:COUNT or a comma list, rad/s (default 50:550:21)")
    p.add_argument("--out", metavar="DIR", default=".", help="output folder (default: the current folder)")
    p.add_argument(
        "--method", choices=("perturbation", "least-squares"), help="coefficient method (default: the case's)"
    )
    p.add_argument("--no-figures", action="store_true", help="write the CSV and JSON only")
    p.set_defaults(func=_sweep)

    q = subparsers.add_parser(
        "paper-studies",
        help="the seed paper's section 7: preload, wear-depth and bore-comparison studies (CSV + PNG)",
        description="Elliptical preload sweep m = 0…0.8, wear-depth sweep d0 = 0…50 µm at γ = 10°, and the "
        "cylindrical / elliptical (m = 0.4) / worn (d0 = 50 µm, γ = 10°) comparison over 50…550 rad/s.",
    )
    q.add_argument("outdir", metavar="OUTDIR", help="output folder")
    q.add_argument(
        "--cavitation",
        choices=tuple(CAVITATION_MODELS),
        default=DEFAULT_CAVITATION,
        help=f"default {DEFAULT_CAVITATION} (the paper's)",
    )
    q.add_argument("--method", choices=("perturbation", "least-squares"), default="perturbation")
    q.add_argument("--grid", metavar="NTHETAxNZ", help="grid, e.g. 96x24 (default: the case default)")
    q.set_defaults(func=_paper)


def _sweep(args: argparse.Namespace) -> int:
    from ..case import load_case
    from ..export.ross import write_ross_json
    from ..studies.sweep import speed_sweep, threshold_speed

    case = load_case(args.case)
    table = speed_sweep(case, parse_speeds(args.speeds), method=args.method)
    out = Path(args.out)
    stem = Path(args.case).stem
    csv_path = table.to_csv(out / f"{stem}_sweep.csv")
    failed = [(s, m) for s, m in zip(table["speed"], table.message, strict=True) if m]
    written = [csv_path]
    if len(failed) < len(table):
        written.append(write_ross_json(table, out / f"{stem}_ross.json"))
        if not args.no_figures:
            from ..plots.sweep import sweep_figures

            written += list(sweep_figures(table, case.bearing, out, prefix=stem).values())
    print(f"{'speed':>10} {'eps':>8} {'phi_deg':>8} {'kxx':>11} {'kxy':>11} {'kyx':>11} {'kyy':>11} stable")
    for i in range(len(table)):
        print(
            f"{table['speed'][i]:10.4g} {table['eccentricity_ratio'][i]:8.4f} {table['attitude_angle_deg'][i]:8.2f} "
            + " ".join(f"{table[k][i]:11.4g}" for k in ("kxx", "kxy", "kyx", "kyy"))
            + f" {'FAILED' if table.message[i] else ('yes' if table['stable'][i] else 'no')}"
        )
    threshold = threshold_speed(table)
    if threshold is not None:
        print(f"threshold speed (Lund, rotor mass W/g = {table.rotor_mass:.4g} kg per bearing): {threshold:.4g} rad/s")
    for s, m in failed:
        print(f"warning: no solution at {s:g} rad/s: {m}", file=sys.stderr)
    print(f"wrote {len(written)} files in {out}", file=sys.stderr)
    return 0 if len(failed) < len(table) else 1


def _paper(args: argparse.Namespace) -> int:
    from ..studies.sweep import paper_studies

    grid = None
    if args.grid:
        try:
            nt, nz = (int(v) for v in args.grid.lower().split("x"))
        except ValueError:
            raise InvalidParameterError(f"grid must be NTHETAxNZ, e.g. 96x24; got {args.grid!r}") from None
        grid = (nt, nz)
    written = paper_studies(args.outdir, grid=grid, cavitation=args.cavitation, method=args.method)
    for name, path in written.items():
        print(f"{name:34s} {path}")
    return 0
