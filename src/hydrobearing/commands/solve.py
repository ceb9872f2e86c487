"""``hydrobearing solve CASE.toml [--json] [--plot DIR]``: one case, a readable summary or its JSON.

Parsing, one library call (:func:`hydrobearing.case.solve_case`), printing. The JSON is exactly
``run_case``'s dict; ``--plot`` saves the field figures of :mod:`hydrobearing.plots.field`.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from ..case import CaseResult, solve_case
from ..errors import InvalidParameterError
from ..fileio import json as _json

#: Exit status of a case that was solved but did not converge (2 is a refused input, as for every command).
EXIT_NOT_CONVERGED = 3


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``solve`` to the ``hydrobearing`` command."""
    parser = subparsers.add_parser(
        "solve",
        help="solve one case file: pressure, film force, friction, side flow (and equilibrium, K, C under a load)",
        description="Solve the Reynolds equation for the case in CASE.toml. With [operation] position the "
        "rotor is held there; with [operation] load the equilibrium is found and K, C are computed there.",
    )
    parser.add_argument("case", metavar="CASE.toml", help="case file (see docs/solver.md)")
    parser.add_argument("--json", action="store_true", help="print the results as JSON instead of the summary")
    parser.add_argument("--plot", metavar="DIR", help="also save the pressure and film figures (PNG) in DIR")
    parser.set_defaults(func=_solve)


def _solve(args: argparse.Namespace) -> int:
    if args.plot and Path(args.plot).exists() and not Path(args.plot).is_dir():
        raise InvalidParameterError(f"--plot must name a directory; {args.plot!r} is a file")
    result = solve_case(args.case)
    data = result.to_dict()
    # An overflow is refused before anything is printed: the summary must not show "inf N" as a force either.
    _json.check_finite_result(data, f"the solution of {args.case}")
    if args.json:
        print(_json.dumps(data, indent=2))
    else:
        print(format_summary(result))
    if not data["converged"]:
        print(f"error: {data['message']}", file=sys.stderr)
        return EXIT_NOT_CONVERGED
    if args.plot:
        from ..plots import save_field_figures

        paths = save_field_figures(result, args.plot)
        # The summary or the JSON owns stdout; where the figures went is a side note.
        print(f"saved {len(paths)} figures in {paths[0].parent}", file=sys.stderr)
    return 0


def _profile_text(profile) -> str:
    from ..geometry import Composite, Elliptical, Worn

    parts = profile.parts if isinstance(profile, Composite) else (profile,)
    words = []
    for part in parts:
        if isinstance(part, Elliptical):
            words.append(f"elliptical, preload m = {part.preload:g}")
        elif isinstance(part, Worn):
            words.append(f"worn, d0 = {part.depth * 1e6:g} µm at γ = {math.degrees(part.angle):g}°")
        else:
            words.append(type(part).__name__.lower())
    return " + ".join(words)


def format_summary(result: CaseResult) -> str:
    """The readable summary of a solved case (inputs, state, integrated results, K and C when present)."""
    d = result.to_dict()
    case, bearing = result.case, result.case.bearing
    opts = case.options
    lines = []
    if case.name:
        lines.append(case.name)
        lines.append("=" * len(case.name))
    if not d["converged"]:
        lines.append("NOT CONVERGED: the values below are the last iterate, not a solution")
        lines.append(f"  {d['message']}")
    lines.append("Inputs")
    lines.append(f"  bore              {_profile_text(bearing.profile)}")
    lines.append(
        f"  R_o, F, L         {bearing.stator_radius:g} m, {bearing.clearance * 1e6:g} µm, {bearing.length:g} m"
        f"  (L/D = {bearing.slenderness:.4g})"
    )
    for k, g in enumerate(bearing.grooves):
        lines.append(
            f"  groove {k}          at {math.degrees(g.angle):g}°, {math.degrees(g.width):g}° wide, {g.pressure:g} Pa"
        )
    lines.append(f"  viscosity         {case.fluid.viscosity:g} Pa·s")
    lines.append(f"  speed             {case.speed:g} rad/s ({case.speed * 30 / math.pi:.6g} rpm)")
    if case.load is not None:
        lines.append(f"  load              {case.load:g} N at {math.degrees(case.load_angle):g}°")
    lines.append(f"  grid (θ × z)      {case.grid.n_theta} × {case.grid.n_z}")
    lines.append(
        f"  model             film {opts.film}, cavitation {opts.cavitation}, "
        f"p_in {opts.p_in:g} Pa, p_out {opts.p_out:g} Pa, p_cav {opts.p_cav:g} Pa"
    )
    lines.append("State")
    x, y = d["position"]
    lines.append(f"  position          x = {x * 1e6:.4g} µm, y = {y * 1e6:.4g} µm")
    lines.append(f"  ε                 {d['eccentricity_ratio']:.4f}")
    if "attitude_angle_deg" in d:
        lines.append(f"  φ                 {d['attitude_angle_deg']:.2f}°")
        if "sommerfeld" in d:
            lines.append(f"  Sommerfeld S      {d['sommerfeld']:.4g}")
    lines.append(f"  solver            {d['message']}")
    lines.append("Results")
    fx, fy = d["force"]
    lines.append(f"  force             fx = {fx:.6g} N, fy = {fy:.6g} N")
    lines.append(f"                    radial {d['force_radial']:.6g} N, tangential {d['force_tangential']:.6g} N")
    lines.append(
        f"  p_max             {d['max_pressure'] / 1e6:.6g} MPa at θ = {d['max_pressure_angle_deg']:.1f}°,"
        f" z = {d['max_pressure_z'] * 1e3:.4g} mm"
    )
    lines.append(
        f"  h_min             {d['min_film'] * 1e6:.6g} µm at θ = {d['min_film_angle_deg']:.1f}°,"
        f" z = {d['min_film_z'] * 1e3:.4g} mm"
    )
    lines.append(f"  friction torque   {d['friction_torque']:.6g} N·m")
    lines.append(f"  power loss        {d['power_loss']:.6g} W")
    lines.append(f"  side flow         {d['side_flow'] * 6e4:.6g} L/min ({d['side_flow']:.4g} m³/s)")
    if "stiffness" in d:
        (kxx, kxy), (kyx, kyy) = d["stiffness"]
        (cxx, cxy), (cyx, cyy) = d["damping"]
        lines.append(f"Dynamic coefficients ({d['coefficients_method']})")
        lines.append(f"  K (MN/m)          [[{kxx / 1e6:.5g}, {kxy / 1e6:.5g}], [{kyx / 1e6:.5g}, {kyy / 1e6:.5g}]]")
        lines.append(f"  C (kN·s/m)        [[{cxx / 1e3:.5g}, {cxy / 1e3:.5g}], [{cyx / 1e3:.5g}, {cyy / 1e3:.5g}]]")
        (a, b), (c, e) = d["stiffness_dimensionless"]
        lines.append(f"  K̄ = K F / W       [[{a:.4g}, {b:.4g}], [{c:.4g}, {e:.4g}]]")
        (a, b), (c, e) = d["damping_dimensionless"]
        lines.append(f"  C̄ = C F ω / W     [[{a:.4g}, {b:.4g}], [{c:.4g}, {e:.4g}]]")
        if d.get("critical_mass") is None:
            lines.append("  stability         stable at any rotor mass (Lund)")
        else:
            whirl = "n/a" if d.get("whirl_ratio") is None else f"{d['whirl_ratio']:.3g}"
            lines.append(
                f"  stability         {'stable' if d['stable'] else 'UNSTABLE'} (Lund): critical mass "
                f"{d['critical_mass']:.4g} kg vs {d['rotor_mass_per_bearing']:.4g} kg, whirl ratio {whirl}"
            )
    return "\n".join(lines)
