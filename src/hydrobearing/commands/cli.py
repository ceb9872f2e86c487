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
    "hydrobearing.commands.solve",
    "hydrobearing.commands.studies",
    "hydrobearing.commands.demo",
    "hydrobearing.datasets.cli",
    "hydrobearing.surrogates.cli",
    "hydrobearing.uq.cli",
)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="hydrobearing", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"hydrobearing {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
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
