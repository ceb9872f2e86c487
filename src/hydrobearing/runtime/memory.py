"""Memory estimates made before work starts, and the limit they are held to.

A job that cannot fit is refused up front with its estimate and the limit, instead of failing minutes
later inside SuperLU or numpy. The limit is, in order of precedence:

1. the environment variable ``HYDROBEARING_MEMORY_LIMIT`` (bytes, or with a suffix ``K``, ``M``, ``G``,
   ``T``: binary multiples, e.g. ``8G``; ``0`` or ``none`` turns the check off),
2. :data:`DEFAULT_FRACTION` of the machine's physical memory.

The estimates are deliberately simple upper bounds with their measurement stated next to each constant.
"""

from __future__ import annotations

import math
import os
import re

from ..errors import InvalidParameterError

ENV_VAR = "HYDROBEARING_MEMORY_LIMIT"
#: Share of the physical memory one job may plan to use by default: the rest is the OS, other jobs, and
#: the slack the estimates do not see.
DEFAULT_FRACTION = 0.5
#: Peak memory of one case solve (equilibrium, K and C) per grid node, bytes. Measured with
#: benchmarks/memory_probe.py (peak RSS growth over the interpreter with the solver imported, one grid per
#: process), before the core redesign: 2.4, 2.2 and 2.5 kB/node for the Gumbel model at 256 × 64, 512 × 128
#: and 1024 × 256; 4.9 and 2.1 kB/node for the Reynolds model at 256 × 64 and 512 × 128 (the small grid's
#: figure is mostly fixed cost). 6 kB/node bounds them all and leaves room for the extra SuperLU fill
#: (N log N) of larger grids.
BYTES_PER_GRID_NODE = 6_000
#: Fixed part of one solve: interpreter, numpy and scipy already loaded are not counted; 64 MiB covers the
#: solver's work arrays of a small grid.
SOLVE_OVERHEAD = 64 * 2**20
#: Bytes per float value of a sample table (inputs or outputs): 8 for the value, times 4 for the copies a
#: design or a study makes (the unit-cube draw, the scaled array, the DataFrame, one column operation).
BYTES_PER_TABLE_VALUE = 32

_SUFFIX = {"": 1, "K": 2**10, "M": 2**20, "G": 2**30, "T": 2**40}


def format_bytes(n: float) -> str:
    """``n`` bytes as a short text in binary units (``3.2 GiB``)."""
    for unit, size in (("TiB", 2**40), ("GiB", 2**30), ("MiB", 2**20), ("KiB", 2**10)):
        if n >= size:
            return f"{n / size:.3g} {unit}"
    return f"{n:.0f} B"


def physical_memory() -> int | None:
    """Physical memory of the machine, bytes (None where the OS does not say)."""
    try:
        return int(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):  # pragma: no cover - not POSIX
        return None


def memory_limit() -> int | None:
    """The limit in bytes (see the module docstring); None when the check is off or cannot be set."""
    text = os.environ.get(ENV_VAR, "").strip()
    if text:
        if text.lower() in ("0", "none", "off"):
            return None
        m = re.fullmatch(r"(\d+(?:\.\d+)?)\s*([KMGT]?)(?:i?B)?", text, flags=re.IGNORECASE)
        if not m:
            raise InvalidParameterError(
                f"{ENV_VAR} must be a size in bytes, optionally with K, M, G or T (e.g. 8G), or 'none'; got {text!r}"
            )
        return int(float(m.group(1)) * _SUFFIX[m.group(2).upper()])
    total = physical_memory()
    return None if total is None else int(DEFAULT_FRACTION * total)


def check_memory(what: str, estimate: float) -> None:
    """Refuse a job whose memory ``estimate`` (bytes) is above :func:`memory_limit`.

    ``what`` names the input that sets the size (``"grid 4000 x 1000"``, ``"n_samples = 100000000"``).
    """
    limit = memory_limit()
    if math.isfinite(estimate) and (limit is None or estimate <= limit):
        return
    where = "no limit set" if limit is None else f"above the limit of {format_bytes(limit)}"
    raise InvalidParameterError(
        f"{what} needs about {format_bytes(estimate)} of memory, {where}; make it smaller, or raise the "
        f"limit with {ENV_VAR} (e.g. {ENV_VAR}=64G)"
    )


def grid_solve_bytes(n_theta: int, n_z: int) -> float:
    """Estimated peak memory of one pressure solve with its K and C on an ``n_theta × n_z`` grid, bytes."""
    return SOLVE_OVERHEAD + BYTES_PER_GRID_NODE * float(n_theta) * float(n_z)


def table_bytes(n_rows: float, n_columns: int) -> float:
    """Estimated memory of a sample table of ``n_rows`` × ``n_columns`` floats with its working copies, bytes."""
    return BYTES_PER_TABLE_VALUE * float(n_rows) * float(max(n_columns, 1))


def check_grid(n_theta: int, n_z: int) -> None:
    """Refuse a grid whose solve would not fit in memory (the message names the grid)."""
    check_memory(f"grid n_theta x n_z = {n_theta} x {n_z}", grid_solve_bytes(n_theta, n_z))


def check_table(what: str, n_rows: float, n_columns: int) -> None:
    """Refuse a sample table (design, study samples, sweep points) that would not fit in memory."""
    check_memory(what, table_bytes(n_rows, n_columns))
