"""``hydrobearing examples`` and ``hydrobearing examples copy NAME [DIR]``: the shipped reference cases.

The cases ship inside the package (``hydrobearing/examples/*.toml``), so an installed copy has them too;
``examples`` lists them with the one-line ``name`` each file carries, ``examples copy`` puts one in a
folder where it can be edited and solved.
"""

from __future__ import annotations

import argparse
import shutil
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from ..errors import InvalidParameterError
from ..fileio.toml import read_toml


@dataclass(frozen=True)
class Example:
    """One shipped case: its short name (the file stem), one-line title and path."""

    name: str
    title: str
    path: Path


def examples_folder() -> Path:
    """The folder holding the shipped case files."""
    return Path(str(resources.files("hydrobearing") / "examples"))


def list_examples() -> tuple[Example, ...]:
    """Every shipped case, sorted by name."""
    found = []
    for path in sorted(examples_folder().glob("*.toml")):
        title = str(read_toml(path, "example case").get("name", ""))
        found.append(Example(path.stem, title, path))
    return tuple(found)


def copy_example(name: str, directory: str | Path = ".") -> Path:
    """Copy the shipped case ``name`` (with or without ``.toml``) into ``directory``; returns the new file.

    Raises
    ------
    InvalidParameterError
        ``name`` is not a shipped case (the message lists them), or the target file exists already.
    """
    stem = name[:-5] if name.endswith(".toml") else name
    by_name = {e.name: e for e in list_examples()}
    if stem not in by_name:
        raise InvalidParameterError(f"example must be one of {', '.join(by_name)}; got {name!r}")
    target_dir = Path(directory)
    target_dir.mkdir(parents=True, exist_ok=True)
    target = target_dir / f"{stem}.toml"
    if target.exists():
        raise InvalidParameterError(f"{target} exists already; remove it or copy into another directory")
    shutil.copyfile(by_name[stem].path, target)
    return target


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "examples",
        help="list the shipped reference cases, or copy one to edit (examples copy NAME [DIR])",
        description="List the reference cases shipped with hydrobearing (the seed paper's bearings and "
        "Friswell's example 5.5.1), or copy one into a folder: hydrobearing examples copy NAME [DIR].",
    )
    sub = p.add_subparsers(dest="examples_command")
    copy = sub.add_parser("copy", help="copy a shipped case into DIR (default: the working directory)")
    copy.add_argument("name", metavar="NAME", help="case name as listed by `hydrobearing examples`")
    copy.add_argument("dir", metavar="DIR", nargs="?", default=".", help="target folder (default: .)")
    copy.set_defaults(func=_copy)
    p.set_defaults(func=_list)


def _list(args: argparse.Namespace) -> int:
    found = list_examples()
    width = max(len(e.name) for e in found)
    for e in found:
        print(f"{e.name:<{width}}  {e.title}")
    print(
        f"\n{len(found)} cases. Copy one with: hydrobearing examples copy NAME [DIR]; then hydrobearing solve NAME.toml"
    )
    return 0


def _copy(args: argparse.Namespace) -> int:
    target = copy_example(args.name, args.dir)
    print(f"copied {args.name} to {target}; solve it with: hydrobearing solve {target}")
    return 0
