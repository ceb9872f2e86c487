"""Command line: ``hydrobearing <command> ...``. Parses arguments, calls one library function, prints.

Each layer contributes its sub-commands through a ``register(subparsers)`` function in its own
``cli`` module, so this file holds no physics and imports the heavy layers only when present.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from .. import __version__
from ..errors import HydrobearingError

# Modules that define ``register(subparsers)``; missing optional layers are skipped.
_COMMAND_MODULES = (
    "hydrobearing.commands.examples",
    "hydrobearing.commands.solve",
    "hydrobearing.commands.studies",
    "hydrobearing.commands.chart",
    "hydrobearing.commands.demo",
    "hydrobearing.datasets.cli",
    "hydrobearing.surrogates.cli",
    "hydrobearing.uq.cli",
    "hydrobearing.commands.rotor",
)


#: What ``hydrobearing --help`` says first: what the tool is for, for the engineer who just installed it.
DESCRIPTION = """\
hydrobearing: hydrodynamic journal bearings for rotordynamics.

From a bearing's geometry (plain, elliptical, worn or your own bore), oil and operating point it solves the
Reynolds equation and gives the rotor's equilibrium position, the minimum film, the peak pressure, the
friction loss and the eight stiffness and damping coefficients (MN/m, kN·s/m) for a rotor model; it sweeps
speed or load (design charts against the Sommerfeld number), builds datasets, trains fast surrogates and
propagates scatter in the inputs (Monte Carlo, Sobol indices, whirl and thin-film probabilities)."""

#: Closing lines of ``--help``: where a first-time user starts.
EPILOG = """\
first steps:
  hydrobearing examples                                 list the shipped cases
  hydrobearing examples copy elliptical-m0.4            copy one to edit
  hydrobearing solve elliptical-m0.4.toml --plot out    solve it, save the figures
  hydrobearing chart elliptical-m0.4.toml --out charts  ε, φ, K̄, C̄ against the Sommerfeld number

SI units in every file (m, N, Pa, Pa·s, rad/s); `hydrobearing COMMAND --help` describes each command.
Documentation: README.md and docs/ in the source distribution."""


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="hydrobearing",
        description=DESCRIPTION,
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"hydrobearing {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND", title="commands")
    for name in _COMMAND_MODULES:
        try:
            module = importlib.import_module(name)
        except ModuleNotFoundError as exc:
            # Only a missing layer is skipped; a missing dependency inside a present layer is an error.
            if exc.name is not None and name.startswith(exc.name):
                continue
            raise
        module.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except HydrobearingError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        # A file that cannot be read or written (permissions, a full disk): one line naming it, no traceback.
        print(f"error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
