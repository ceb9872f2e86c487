"""One sample, one chunk: the work a dataset worker does.

Everything here is a module-level function over plain data, so it pickles by reference into a local
process pool or onto Dask workers. An *evaluator* is any such function
``evaluator(case: dict, keep_pressure: bool) -> (result: dict, field: dict | None)`` whose result dict
follows the JSON contract of :func:`hydrobearing.case.run_case` and whose field, when asked for, holds
``pressure`` (n_theta, n_z) Pa, ``theta`` (n_theta,) rad and ``z`` (n_z,) m; :func:`solve_sample` is the
one the datasets use.
"""

from __future__ import annotations

import copy
import math
import os
import socket
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import HydrobearingError, InvalidParameterError
from ..fileio.json import infinite_keys
from ..names import COUNTS, DATASET_OUTPUTS, GROUPS, INPUTS, unit
from ..reynolds import kernels

Evaluator = Callable[[dict, bool], tuple[dict, "dict[str, np.ndarray] | None"]]

#: Flat scalar outputs, in column order (names, units: :mod:`hydrobearing.names`; matrices flattened row-wise).
OUTPUT_COLUMNS: tuple[str, ...] = DATASET_OUTPUTS
#: Output columns that are counts (stored as nullable int64).
COUNT_COLUMNS = tuple(n for n in OUTPUT_COLUMNS if n in COUNTS)
OUTPUT_UNITS = {name: unit(name) for name in OUTPUT_COLUMNS}
STATUS_OK = "ok"
STATUS_FAILED = "failed"
_IJ = ("xx", "xy", "yx", "yy")
_PAIRS = {"position": ("x", "y"), "force": ("fx", "fy")}
_MATRICES = {
    "stiffness": "k{}",
    "damping": "c{}",
    "stiffness_dimensionless": "k{}_bar",
    "damping_dimensionless": "c{}_bar",
}


def case_for_sample(base: Mapping[str, Any], inputs: Mapping[str, float]) -> dict:
    """The base case with a sample's inputs put in place (each at its :attr:`hydrobearing.names.Input.path`).

    Parameters
    ----------
    base : mapping
        Case tables (``bearing``, ``fluid``, ``operation``, ...); not modified.
    inputs : mapping
        Input name -> value (SI, angles in deg); a derived input (:data:`~.spec.DERIVED_INPUTS`) sets its
        dimensional key from the base case's other values.

    Returns
    -------
    dict
        A new case dict for :func:`hydrobearing.case.run_case`.
    """
    case = copy.deepcopy(dict(base))
    for name, value in inputs.items():
        if name not in GROUPS:
            table, key = INPUTS[name].path
            case.setdefault(table, {})[key] = float(value)
    # Derived inputs in dependency order: F from R, L from R, d0 from F, then W from all of them.
    bearing = case.setdefault("bearing", {})

    def base_value(table: dict, key: str, name: str) -> float:
        if key not in table:
            raise InvalidParameterError(f"input {name} needs {key} in the base case")
        return float(table[key])

    if "clearance_ratio" in inputs:
        bearing["clearance"] = float(inputs["clearance_ratio"]) * base_value(
            bearing, "stator_radius", "clearance_ratio"
        )
    if "length_to_diameter" in inputs:
        radius = base_value(bearing, "stator_radius", "length_to_diameter")
        bearing["length"] = 2.0 * float(inputs["length_to_diameter"]) * radius
    if "wear_ratio" in inputs:
        bearing["wear_depth"] = float(inputs["wear_ratio"]) * base_value(bearing, "clearance", "wear_ratio")
    if "sommerfeld_number" in inputs:
        # S = mu omega L R_o^3 / (pi W F^2) (docs/conventions.md, "Dimensionless groups"), solved for W.
        name = "sommerfeld_number"
        mu = base_value(case.setdefault("fluid", {}), "viscosity", name)
        omega = base_value(case.setdefault("operation", {}), "speed", name)
        radius, clearance, length = (base_value(bearing, k, name) for k in ("stator_radius", "clearance", "length"))
        case["operation"]["load"] = mu * omega * length * radius**3 / (math.pi * float(inputs[name]) * clearance**2)
    return case


def flatten_result(result: Mapping[str, Any]) -> dict[str, float | int | None]:
    """Map a result onto :data:`OUTPUT_COLUMNS`: a flat row (:meth:`hydrobearing.case.CaseResult.to_row`, what
    the default evaluator returns) or a ``run_case`` JSON dict (a user evaluator's).

    Vectors and 2 × 2 matrices of a JSON dict are flattened (``stiffness[0][1]`` -> ``kxy``); a missing value or
    None (e.g. ``whirl_ratio`` of a bearing with no whirl) becomes NaN, counts become int (or None).
    """
    flat: dict[str, float | int | None] = {}
    for key, names in _PAIRS.items():
        if key in result:
            vec = result[key]
            for k, name in enumerate(names):
                flat[name] = _as_float(vec[k] if vec is not None else None)
    for key, pattern in _MATRICES.items():
        if key in result:
            mat = result[key]
            for k, ij in enumerate(_IJ):
                flat[pattern.format(ij)] = _as_float(mat[k // 2][k % 2] if mat is not None else None)
    for name in OUTPUT_COLUMNS:
        if name in flat:
            continue
        value = result.get(name)
        if name in COUNT_COLUMNS:
            flat[name] = None if value is None or value != value else int(value)
        else:
            flat[name] = _as_float(value)
    return {name: flat[name] for name in OUTPUT_COLUMNS}


def _as_float(value: Any) -> float:
    # None (JSON null) and ±inf (a critical mass of a bearing stable at any mass) are stored as NaN, as the
    # JSON contract writes them: a Parquet column and the metadata's ranges stay finite-or-missing.
    v = math.nan if value is None else float(value)
    return v if math.isfinite(v) else math.nan


def solve_sample(case: dict, keep_pressure: bool) -> tuple[dict, dict[str, np.ndarray] | None]:
    """The datasets' evaluator: equilibrium, stiffness and damping of one case.

    Parameters
    ----------
    case : dict
        A case with a ``load`` (see :func:`hydrobearing.case.run_case`).
    keep_pressure : bool
        Also return the pressure field at equilibrium.

    Returns
    -------
    result : dict
        The flat row of :meth:`hydrobearing.case.CaseResult.to_row`, with ``converged`` and ``message``.
    field : dict or None
        ``pressure`` ndarray (n_theta, n_z) Pa, ``theta`` (n_theta,) rad, ``z`` (n_z,) m.
    """
    from ..case import not_converged_message, solve_case

    solved = solve_case(case)
    eq = solved.equilibrium
    converged = bool(solved.solution.converged and (eq is None or eq.converged))
    if eq is not None:
        message = eq.message if eq.converged else not_converged_message(eq)  # what failed, and by how much
    else:
        message = solved.solution.message
    row = {**solved.to_row(), "converged": converged, "message": message}
    if not keep_pressure:
        return row, None
    field = {
        "pressure": np.asarray(solved.pressure, dtype=float),
        "theta": np.asarray(solved.theta, dtype=float),
        "z": np.asarray(solved.z, dtype=float),
    }
    return row, field


#: Outputs whose infinity is a value, not an overflow: the critical mass of a bearing stable at any mass.
_INFINITE_BY_DEFINITION = frozenset({"critical_mass"})


def evaluate_sample(
    evaluator: Evaluator, base: Mapping[str, Any], inputs: Mapping[str, float], keep_pressure: bool
) -> tuple[dict[str, Any], dict[str, np.ndarray] | None]:
    """Solve one sample and never raise: a failure becomes a row with status ``failed`` and its reason.

    Returns
    -------
    row : dict
        ``status`` (``ok`` | ``failed``), ``reason`` (None when ok; ``"<ExceptionClass>: message"``, or
        ``"not converged: message"``), ``solve_time`` (s) and every :data:`OUTPUT_COLUMNS` entry (NaN
        when the solver raised; the reported values when it did not converge).
    field : dict or None
        The evaluator's field (``pressure``, ``theta``, ``z``), only for an ``ok`` sample with
        ``keep_pressure``.
    """
    start = time.perf_counter()
    try:
        result, field = evaluator(case_for_sample(base, inputs), keep_pressure)
        row = flatten_result(result)
        overflowed = [k for k in infinite_keys(result) if k not in _INFINITE_BY_DEFINITION]
        if overflowed:
            # An overflow is not a result: a row of inf would train a surrogate on garbage.
            row.update(status=STATUS_FAILED, reason=f"not finite: {', '.join(overflowed[:8])} overflowed to infinity")
            field = None
        elif result.get("converged", True) is not True:
            reason = f"not converged: {result.get('message', '')}".rstrip(": ")
            row.update(status=STATUS_FAILED, reason=reason)
            field = None
        else:
            row.update(status=STATUS_OK, reason=None)
    except HydrobearingError as exc:
        row, field = _failed_row(exc), None
    except Exception as exc:
        row, field = _failed_row(exc), None
    row["solve_time"] = time.perf_counter() - start
    return row, field


def _failed_row(exc: BaseException) -> dict[str, Any]:
    row: dict[str, Any] = dict.fromkeys(OUTPUT_COLUMNS, math.nan)
    for name in COUNT_COLUMNS:
        row[name] = None
    message = " ".join(str(exc).split())  # one line, whatever the exception printed
    row.update(status=STATUS_FAILED, reason=f"{type(exc).__name__}: {message}" if message else type(exc).__name__)
    return row


@dataclass(frozen=True, eq=False)
class ChunkResult:
    """What a worker sends back for one chunk.

    Attributes
    ----------
    index : int
        Chunk number (part file ``part-<index>``).
    rows : list of dict
        One per sample, in sample order: ``sample_id``, the inputs, then :func:`evaluate_sample`'s row.
    pressure : ndarray, shape (n, n_theta, n_z), Pa, or None
        Pressure fields in row order, NaN for failed samples; None unless requested, or when no sample
        of the chunk succeeded.
    theta, z : ndarray or None
        The grid of the fields (rad, m), from the first ok sample.
    wall_time : float
        Seconds the chunk took on the worker.
    cpu_time : float
        CPU seconds the worker process spent on it (independent of other load on the machine).
    worker : str
        ``host:pid`` of the worker process.
    peak_rss : int
        Peak resident memory of the worker process so far, bytes.
    """

    index: int
    rows: list
    pressure: np.ndarray | None
    theta: np.ndarray | None
    z: np.ndarray | None
    wall_time: float
    cpu_time: float
    worker: str
    peak_rss: int


def evaluate_chunk(
    evaluator: Evaluator,
    base: Mapping[str, Any],
    index: int,
    sample_ids: Sequence[int],
    inputs: Mapping[str, Sequence[float]],
    keep_pressure: bool,
) -> ChunkResult:
    """Solve the samples of one chunk, in order (runs in a worker process).

    Parameters
    ----------
    evaluator : callable
        Module-level function ``(case, keep_pressure) -> (result dict, field dict or None)``.
    base : mapping
        Base case tables.
    index : int
        Chunk number.
    sample_ids : sequence of int
    inputs : mapping
        Input name -> values, aligned with ``sample_ids``.
    keep_pressure : bool
    """
    with kernels.batch():  # a chunk is many samples: loading the compiled kernels pays here
        return _evaluate_chunk(evaluator, base, index, sample_ids, inputs, keep_pressure)


def _evaluate_chunk(evaluator, base, index, sample_ids, inputs, keep_pressure) -> ChunkResult:
    start, cpu_start = time.perf_counter(), time.process_time()
    names = list(inputs)
    rows = []
    fields: list[dict[str, np.ndarray] | None] = []
    for k, sample_id in enumerate(sample_ids):
        values = {name: float(inputs[name][k]) for name in names}
        row, field = evaluate_sample(evaluator, base, values, keep_pressure)
        rows.append({"sample_id": int(sample_id), **values, **row})
        fields.append(field if keep_pressure else None)
    first = next((f for f in fields if f is not None), None)
    return ChunkResult(
        index=index,
        rows=rows,
        pressure=_stack_fields([None if f is None else f["pressure"] for f in fields]),
        theta=None if first is None else np.asarray(first["theta"], dtype=float),
        z=None if first is None else np.asarray(first["z"], dtype=float),
        wall_time=time.perf_counter() - start,
        cpu_time=time.process_time() - cpu_start,
        worker=f"{socket.gethostname()}:{os.getpid()}",
        peak_rss=_peak_rss(),
    )


def _stack_fields(fields: list[np.ndarray | None]) -> np.ndarray | None:
    fields = [None if f is None else np.asarray(f, dtype=float) for f in fields]
    shapes = {f.shape for f in fields if f is not None}
    if not shapes:
        return None
    if len(shapes) > 1:  # one grid per dataset: the base case fixes it
        raise ValueError(f"pressure fields of one chunk differ in shape: {sorted(shapes)}")
    shape = shapes.pop()
    out = np.full((len(fields), *shape), np.nan)
    for k, f in enumerate(fields):
        if f is not None:
            out[k] = f
    return out


def _peak_rss() -> int:
    try:
        import resource
    except ImportError:  # pragma: no cover - Windows has no getrusage
        return 0
    # ru_maxrss is in KiB on Linux and in bytes on macOS.
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return int(rss if sys.platform == "darwin" else rss * 1024)
