"""``hydrobearing rotor ROTOR.toml [--json] [--plot DIR]``: a rotor-bearing stability study through ROSS.

Parsing, one library call (:func:`hydrobearing.rotor.analyze_rotor`), printing. ``--json`` prints
:meth:`RotorResult.to_dict` as strict JSON on stdout (non-finite values as null); progress goes to stderr.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from typing import Any


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "rotor",
        help="Campbell diagram, log decrements, critical speeds and stability threshold of a rotor (ROSS)",
        description="Build the rotor of ROTOR.toml in ROSS with its bearings' K and C (solved from their "
        "cases, or predicted by their surrogates) at each analysis speed, and run the modal analysis.",
    )
    parser.add_argument("rotor", metavar="ROTOR.toml", help="rotor file (see docs/rotor.md)")
    parser.add_argument("--json", action="store_true", help="print the results as JSON instead of the summary")
    parser.add_argument("--plot", metavar="DIR", help="save campbell.png, mode_shapes.png, coefficients.png there")
    parser.add_argument(
        "--solver", action="store_true", help="solve every case bearing, even one that names a surrogate"
    )
    parser.set_defaults(func=_run)


def _finite(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {k: _finite(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_finite(v) for v in obj]
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def _run(args: argparse.Namespace) -> int:
    from ..rotor import analyze_rotor, load_rotor

    spec = load_rotor(args.rotor)
    result = analyze_rotor(spec, solver=args.solver, progress=lambda msg: print(msg, file=sys.stderr))
    if args.json:
        print(json.dumps(_finite(result.to_dict()), indent=1, allow_nan=False))
    else:
        print(format_summary(result))
    if args.plot:
        from ..rotor.plots import rotor_figures

        paths = rotor_figures(result, args.plot)
        print(f"saved {len(paths)} figures in {args.plot}", file=sys.stderr)
    return 0


def format_summary(result: Any) -> str:
    """A readable summary: bearings, modes at the running speed, critical speeds, threshold."""
    d = result.to_dict()
    rpm = 30.0 / math.pi
    lines = [f"rotor {d['name'] or result.spec.source}: mass {d['rotor_mass']:.4g} kg"]
    for b in d["bearings"]:
        load = "fixed coefficients" if b["load"] is None else f"load {b['load']:.5g} N ({b['source']})"
        lines.append(f"  bearing at node {b['node']}: {load}; weight share {b['weight_share']:.5g} N")
    run = d["running_speed"]
    lines.append(f"running speed {run:.5g} rad/s ({run * rpm:.5g} rpm):")
    for j, (w, ld, wh) in enumerate(
        zip(d["running_natural_frequencies"], d["running_log_decrements"], d["running_whirl"], strict=True)
    ):
        lines.append(f"  mode {j + 1}: {w:10.5g} rad/s ({w * rpm:8.5g} cpm)  log dec {ld:8.4g}  {wh}")
    if d["critical_speeds"]:
        rows = zip(
            d["critical_speeds"],
            d["separation_margins"],
            d["critical_speed_amplification_factors"],
            d["api684_margin_applies"],
            strict=True,
        )
        for c, m, af, applies in rows:
            flag = "  WITHIN API 684 margin" if applies and m < d["api684_margin"] else ""
            damped = "" if applies else " (critically damped: no margin needed)"
            lines.append(
                f"critical speed {c:.5g} rad/s ({c * rpm:.5g} rpm), amplification factor {af:.3g}{damped}, "
                f"separation {100 * m:.1f} %{flag}"
            )
    else:
        lines.append("no forward mode crosses the 1x line in the speed range")
    lines.append(f"stability: {d['stability']}")
    for note in d["notes"]:
        lines.append(f"note: {note}")
    t = d["timings_s"]
    lines.append(f"time: bearings {t['bearings']:.3g} s, ROSS {t['ross']:.3g} s")
    return "\n".join(lines)
