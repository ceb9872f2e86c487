"""Input checks with one message format: ``<name> must be <range>[ unit]; got <value>``."""

from __future__ import annotations

import math
import numbers
from collections.abc import Iterable
from typing import Any

import numpy as np

from .errors import InvalidParameterError

_BRACKETS = {"both": ("[", "]"), "left": ("[", ")"), "right": ("(", "]"), "neither": ("(", ")")}


def _fmt(x: float) -> str:
    if x == math.inf:
        return "inf"
    if x == -math.inf:
        return "-inf"
    return f"{x:g}"


def check_finite(name: str, value: Any) -> float:
    """Return ``value`` as a float, refusing non-numbers, NaN and infinities.

    Booleans and strings are refused rather than coerced: ``float(True)`` is 1 and ``float("261.8")`` parses,
    so ``stator_radius = true`` or ``speed = "261.8"`` in a TOML file would otherwise solve silently.
    """
    if type(value) is float and math.isfinite(value):  # the common case, checked without the general tests
        return value
    if isinstance(value, (bool, np.bool_, str, bytes)) or not isinstance(value, (numbers.Real, np.ndarray)):
        raise InvalidParameterError(f"{name} must be a finite number; got {value!r}")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InvalidParameterError(f"{name} must be a finite number; got {value!r}") from None
    if not math.isfinite(v):
        raise InvalidParameterError(f"{name} must be a finite number; got {value!r}")
    return v


def check_range(
    name: str,
    value: Any,
    low: float = -math.inf,
    high: float = math.inf,
    *,
    unit: str = "",
    closed: str = "both",
) -> float:
    """Check ``low <= value <= high`` (ends open or closed as ``closed`` says) and return it as float.

    ``closed`` is one of ``"both"``, ``"left"``, ``"right"``, ``"neither"``. NaN is always refused.
    """
    v = check_finite(name, value) if math.isfinite(low) and math.isfinite(high) else _float_or_fail(name, value)
    lo_ok = v >= low if closed in ("both", "left") else v > low
    hi_ok = v <= high if closed in ("both", "right") else v < high
    if not (lo_ok and hi_ok):
        left, right = _BRACKETS[closed]
        suffix = f" {unit}" if unit else ""
        raise InvalidParameterError(f"{name} must be in {left}{_fmt(low)}, {_fmt(high)}{right}{suffix}; got {value!r}")
    return v


def _float_or_fail(name: str, value: Any) -> float:
    # Half-open ranges (e.g. (0, inf)) still refuse NaN and inf values: a parameter is never infinite.
    return check_finite(name, value)


def check_positive(name: str, value: Any, *, unit: str = "") -> float:
    """Check ``value > 0``."""
    return check_range(name, value, 0.0, math.inf, unit=unit, closed="neither")


def check_int(name: str, value: Any, low: int, high: int | None = None) -> int:
    """Check an integer in ``[low, high]`` (``high`` None: no upper bound)."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        if isinstance(value, float) and value.is_integer():
            value = int(value)
        else:
            raise InvalidParameterError(f"{name} must be an integer; got {value!r}")
    v = int(value)
    if v < low or (high is not None and v > high):
        hi = "inf" if high is None else str(high)
        raise InvalidParameterError(f"{name} must be an integer in [{low}, {hi}]; got {value!r}")
    return v


def check_bool(name: str, value: Any) -> bool:
    """``value`` itself if it is a boolean (TOML true / false; not 0, 1 or a string), else one clear line."""
    if not isinstance(value, bool):
        raise InvalidParameterError(f"{name} must be true or false; got {value!r}")
    return value


def check_choice(name: str, value: Any, choices: Iterable[str]) -> str:
    """Check that ``value`` is one of ``choices``."""
    options = tuple(choices)
    if value not in options:
        raise InvalidParameterError(f"{name} must be one of {', '.join(map(repr, options))}; got {value!r}")
    return value


def check_keys(where: str, given: Iterable[str], allowed: Iterable[str]) -> None:
    """Refuse unknown keys in a configuration table ``where``."""
    unknown = sorted(set(given) - set(allowed))
    if unknown:
        raise InvalidParameterError(
            f"unknown key(s) in {where}: {', '.join(unknown)}; allowed: {', '.join(sorted(allowed))}"
        )


def readonly(a: Any, dtype: Any = float) -> np.ndarray:
    """Return a read-only copy of ``a`` as an ndarray (frozen dataclasses are shallow)."""
    arr = np.array(a, dtype=dtype)
    arr.setflags(write=False)
    return arr
