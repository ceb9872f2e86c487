"""Strict JSON for stdout and for files: the one rule for values that are not finite numbers.

The rule (docs/reliability.md): JSON written by hydrobearing is always strict (RFC 8259; no ``NaN`` or
``Infinity`` tokens). A value that does not exist — NaN, such as the whirl ratio of a bearing with no
whirl — is written ``null``. An infinite value is never written: it means the result overflowed, and the
writer refuses it with an error naming the keys, so no reader mistakes an overflow for a number.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from typing import Any

from ..errors import InvalidParameterError


def _walk(obj: Any, path: str) -> Any:
    if isinstance(obj, Mapping):
        for key, value in obj.items():
            yield from _walk(value, f"{path}.{key}" if path else str(key))
    elif isinstance(obj, (list, tuple)):
        for k, value in enumerate(obj):
            yield from _walk(value, f"{path}[{k}]")
    else:
        yield path, obj


def infinite_keys(obj: Any) -> list[str]:
    """Paths (``force[0]``, ``stiffness[1][0]``) of the infinite float values in a JSON-like object."""
    return [p for p, v in _walk(obj, "") if isinstance(v, float) and math.isinf(v)]


def nan_to_null(obj: Any) -> Any:
    """A copy of a JSON-like object with every NaN float replaced by None (``null``)."""
    if isinstance(obj, Mapping):
        return {k: nan_to_null(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [nan_to_null(v) for v in obj]
    if isinstance(obj, float) and math.isnan(obj):
        return None
    return obj


def check_finite_result(obj: Any, what: str) -> None:
    """Refuse a result holding infinities (an overflow), naming up to eight of its keys."""
    bad = infinite_keys(obj)
    if bad:
        shown = ", ".join(bad[:8]) + (f" and {len(bad) - 8} more" if len(bad) > 8 else "")
        raise InvalidParameterError(
            f"{what} is not finite ({shown} overflowed to infinity): an input is beyond what the solver can "
            "represent in floating point (check the pressures p_in, p_out, grooves[].pressure, the speed and the load)"
        )


def dumps(obj: Any, *, what: str = "the result", **kwargs: Any) -> str:
    """Strict JSON text of ``obj``: NaN as ``null``, infinities refused (see the module docstring)."""
    check_finite_result(obj, what)
    return json.dumps(nan_to_null(obj), allow_nan=False, **kwargs)
