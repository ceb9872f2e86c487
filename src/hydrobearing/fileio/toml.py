"""The one TOML reader: open, parse, refuse unknown keys, report with the file and the key.

Case files, dataset specs, training configs, UQ specs and rotor files all come through :func:`read_toml`
and :func:`table`, so a missing file, a file that is not UTF-8 TOML, a table that is a value, or an unknown
key gives the same one-line :class:`~hydrobearing.errors.InvalidParameterError` everywhere.
"""

from __future__ import annotations

import contextlib
import sys
from collections.abc import Iterable, Iterator, Mapping
from pathlib import Path
from typing import Any

from .._checks import check_keys
from ..errors import InvalidParameterError

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib


def read_toml(path: str | Path, what: str) -> dict[str, Any]:
    """Parse the TOML file at ``path``; ``what`` names it in messages (``"case file"``, ``"UQ spec"``).

    Raises InvalidParameterError ``<what> must exist; got '<path>', which does not exist``
    for a missing path or a directory, and ``<what> '<path>' is not valid TOML: ...`` for a parse error
    or bytes that are not UTF-8.
    """
    path = Path(path)
    if not path.is_file():
        reason = "is a directory, not a file" if path.is_dir() else "does not exist"
        raise InvalidParameterError(f"{what} must exist; got {str(path)!r}, which {reason}")
    try:
        with path.open("rb") as fh:
            return tomllib.load(fh)
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise InvalidParameterError(f"{what} {str(path)!r} is not valid TOML: {exc}") from None
    except OSError as exc:
        raise InvalidParameterError(f"{what} {str(path)!r} cannot be read: {exc.strerror or exc}") from None


def table(
    data: Mapping[str, Any],
    name: str,
    allowed: Iterable[str] | None = None,
    *,
    required: bool = False,
    where: str = "",
) -> dict[str, Any]:
    """The sub-table ``[name]`` of ``data`` as a dict ({} when absent and not ``required``).

    ``allowed``: the keys it may hold (None: any); ``where``: a prefix for messages (e.g. the file).
    """
    label = f"[{name}]"
    if name not in data:
        if required:
            raise InvalidParameterError(f"{where + ' ' if where else ''}must have a [{name}] table")
        return {}
    value = data[name]
    if not isinstance(value, Mapping):
        raise InvalidParameterError(f"{label} must be a table; got {type(value).__name__} {value!r}")
    if allowed is not None:
        check_keys(label, value, allowed)
    return dict(value)


@contextlib.contextmanager
def in_file(path: str | Path | None) -> Iterator[None]:
    """Name the file in any InvalidParameterError raised inside: ``<message> (in <path>)`` (``path`` None:
    unchanged). Appended, so the message still starts with the key it names."""
    if path is None:
        yield
        return
    try:
        yield
    except InvalidParameterError as exc:
        text = str(exc)
        if str(path) in text:
            raise
        raise type(exc)(f"{text} (in {path})") from None
