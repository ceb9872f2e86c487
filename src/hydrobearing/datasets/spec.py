"""Dataset specification: a TOML file turned into frozen dataclasses, validated before any work.

A spec names a base case, the inputs that vary (each a ``[low, high]`` range, or a single value to hold
it fixed), the design that places the samples, which outputs to keep, and the chunk size of the
Parquet parts::

    name = "paper-comparison"
    description = "..."

    [base]                      # the base case inline, or  case = "file.toml"  (relative to the spec)
    [base.bearing]
    geometry = "elliptical"
    ...

    [inputs]
    speed = [50.0, 550.0]       # rad/s
    load = [10.0, 300.0]        # N
    preload = [0.0, 0.7]        # -
    wear_depth = [0.0, 50e-6]   # m
    wear_angle_deg = 10.0       # fixed

    [design]
    method = "lhs"              # "lhs" | "sobol" | "grid"
    samples = 10000             # lhs, sobol
    seed = 2024
    levels = 5                  # grid only: an int, or a table {input = levels}

    [outputs]
    pressure = false            # pressure fields into a Zarr store

    [run]
    chunk_size = 50             # samples per Parquet part

Unknown keys, missing required inputs and invalid ranges raise
:class:`~hydrobearing.errors.InvalidParameterError` naming the key. The corners of the input box are
also checked with :func:`hydrobearing.case.load_case`, so the solver's own validation (preload < 1,
wear deeper than the clearance allows, ...) refuses a spec before any sample is solved.
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .._checks import check_bool, check_choice, check_int, check_keys, check_range
from ..errors import HydrobearingError, InvalidParameterError
from ..fileio.toml import in_file, read_toml
from ..fileio.toml import table as table_of
from ..names import GROUPS, INPUTS
from ..runtime.memory import check_table

#: Where each input lands in the base case: input name -> (table, key); every input of the table of names.
INPUT_PATHS: dict[str, tuple[str, str]] = {name: q.path for name, q in INPUTS.items()}
#: Dimensionless inputs that set a dimensional key from the rest of the case (names.GROUPS): name -> the input
#: it sets. A general design samples these, so that its box is a box of the groups the solution depends on
#: (see :func:`~.evaluate.case_for_sample` for the formulas).
DERIVED_INPUTS: dict[str, str] = {g.name: g.sets for g in GROUPS.values() if g.sets}
#: Inputs every spec must name (a range, or a value to hold fixed), directly or through a derived input.
REQUIRED_INPUTS = ("speed", "load", "preload", "wear_depth")
#: Units, for messages and plots (the key's own unit).
INPUT_UNITS = {**{name: q.unit for name, q in INPUTS.items()}, **dict.fromkeys(DERIVED_INPUTS, "")}
# Physical range of each input on its own, checked before the corner cases go to load_case; the solver's
# validation catches the combinations (e.g. wear against clearance).
_INPUT_LIMITS: dict[str, tuple[float, float, str]] = {
    **{name: q.range for name, q in INPUTS.items()},
    **{name: GROUPS[name].range for name in DERIVED_INPUTS},
}

DESIGN_METHODS = ("lhs", "sobol", "grid")
LHS_OPTIMIZATIONS = ("random-cd", "none")
_TOP_KEYS = ("name", "description", "base", "inputs", "design", "outputs", "run")
_DESIGN_KEYS = ("method", "samples", "seed", "optimization", "levels", "log_inputs")
_OUTPUT_KEYS = ("pressure",)
_RUN_KEYS = ("chunk_size",)
_CASE_TABLES = ("bearing", "fluid", "operation", "grid", "model")
DEFAULT_CHUNK_SIZE = 50
# A spec is a plan for a job; one larger than this is almost surely a typo (and its design would not fit
# in memory as float64 columns anyway).
MAX_SAMPLES = 100_000_000


@dataclass(frozen=True)
class InputRange:
    """One input of the design: varied uniformly over ``[low, high]``, or fixed when ``low == high``.

    Attributes
    ----------
    name : str
        One of :data:`INPUT_PATHS` (``speed`` rad/s, ``load`` N, ``preload`` -, ``wear_depth`` m,
        ``wear_angle_deg`` deg, ``viscosity`` Pa·s, ``clearance`` m).
    low, high : float
        Bounds of the range, in the input's unit.
    """

    name: str
    low: float
    high: float

    def __post_init__(self) -> None:
        check_choice("input", self.name, (*INPUT_PATHS, *DERIVED_INPUTS))
        lo, hi, closed = _INPUT_LIMITS[self.name]
        unit = INPUT_UNITS[self.name]
        check_range(f"inputs.{self.name} low", self.low, lo, hi, unit=unit, closed=closed)
        check_range(f"inputs.{self.name} high", self.high, lo, hi, unit=unit, closed=closed)
        if self.low > self.high:
            raise InvalidParameterError(
                f"inputs.{self.name} must be [low, high] with low <= high; got [{self.low!r}, {self.high!r}]"
            )

    @property
    def fixed(self) -> bool:
        """True when the input is held at one value."""
        return self.low == self.high


@dataclass(frozen=True)
class Design:
    """How the samples are placed in the input box.

    Attributes
    ----------
    method : str
        ``"lhs"`` (Latin hypercube, ``scipy.stats.qmc.LatinHypercube``), ``"sobol"`` (scrambled Sobol'
        sequence) or ``"grid"`` (full factorial).
    samples : int
        Number of samples (``lhs``, ``sobol``); for ``grid`` the product of the levels.
    seed : int
        Seed of the design; the inputs depend on it alone.
    optimization : str
        ``lhs`` only: ``"random-cd"`` (space-filling, centred-discrepancy optimization) or ``"none"``.
    levels : tuple of int
        ``grid`` only: levels per varied input, in the order of ``DatasetSpec.inputs``; empty otherwise.
    log_inputs : tuple of str
        Varied inputs spread uniformly in log space (geometric) instead of linearly (a Sommerfeld number
        spanning decades, for instance); their ranges must be > 0.
    """

    method: str
    samples: int
    seed: int
    optimization: str = "random-cd"
    levels: tuple[int, ...] = ()
    log_inputs: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        check_choice("design.method", self.method, DESIGN_METHODS)
        check_int("design.samples", self.samples, 1, MAX_SAMPLES)
        check_int("design.seed", self.seed, 0)
        check_choice("design.optimization", self.optimization, LHS_OPTIMIZATIONS)
        for lv in self.levels:
            check_int("design.levels", lv, 1)


@dataclass(frozen=True)
class DatasetSpec:
    """A validated dataset specification (see the module docstring for the TOML form).

    Attributes
    ----------
    name, description : str
    base_json : str
        The base case as canonical JSON (a dict with the case tables); use :attr:`base` for a fresh copy.
    inputs : tuple of InputRange
        In the order of the spec file; varied and fixed alike become input columns.
    design : Design
    keep_pressure : bool
        Store each sample's pressure field (n_theta, n_z) in ``pressure.zarr``.
    chunk_size : int
        Samples per Parquet part (the unit of work and of resumption).
    """

    name: str
    description: str
    base_json: str
    inputs: tuple[InputRange, ...]
    design: Design
    keep_pressure: bool = False
    chunk_size: int = DEFAULT_CHUNK_SIZE

    def __post_init__(self) -> None:
        check_int("run.chunk_size", self.chunk_size, 1)

    @property
    def base(self) -> dict:
        """The base case as a new dict (callers may modify it)."""
        return json.loads(self.base_json)

    @property
    def input_names(self) -> tuple[str, ...]:
        return tuple(i.name for i in self.inputs)

    @property
    def varied(self) -> tuple[InputRange, ...]:
        return tuple(i for i in self.inputs if not i.fixed)

    @property
    def n_samples(self) -> int:
        return self.design.samples

    @property
    def n_chunks(self) -> int:
        return -(-self.n_samples // self.chunk_size)

    def to_dict(self) -> dict:
        """The spec as plain data (base case inlined), the form that is stored and hashed."""
        design: dict[str, Any] = {"method": self.design.method, "samples": self.design.samples}
        design["seed"] = self.design.seed
        if self.design.method == "lhs":
            design["optimization"] = self.design.optimization
        if self.design.method == "grid":
            design["levels"] = {i.name: lv for i, lv in zip(self.varied, self.design.levels, strict=True)}
        if self.design.log_inputs:  # only when used: the hashes of existing specs stay what they were
            design["log_inputs"] = list(self.design.log_inputs)
        return {
            "name": self.name,
            "description": self.description,
            "base": self.base,
            "inputs": {i.name: (i.low if i.fixed else [i.low, i.high]) for i in self.inputs},
            "design": design,
            "outputs": {"pressure": self.keep_pressure},
            "run": {"chunk_size": self.chunk_size},
        }

    @property
    def hash(self) -> str:
        """sha256 of the canonical JSON of :meth:`to_dict` (sorted keys, no spaces)."""
        return hashlib.sha256(canonical_json(self.to_dict()).encode()).hexdigest()


def canonical_json(data: Any) -> str:
    """JSON with sorted keys and no whitespace, refusing NaN: the same data always gives the same text."""
    return json.dumps(data, sort_keys=True, separators=(",", ":"), allow_nan=False)


def load_spec(source: str | Path | Mapping[str, Any], *, check_cases: bool = True) -> DatasetSpec:
    """Read and validate a dataset spec.

    Parameters
    ----------
    source : path or mapping
        A TOML file, or its content as a dict (a relative ``base.case`` path is then taken from the
        current directory).
    check_cases : bool
        Also validate the base case at every corner of the input box with
        :func:`hydrobearing.case.load_case` (no solve). Leave True except to inspect a broken spec.

    Returns
    -------
    DatasetSpec

    Raises
    ------
    InvalidParameterError
        Unknown keys, missing required inputs, an invalid range or design, or a corner case the solver
        refuses; the message names the key.
    """
    if isinstance(source, Mapping):
        data, root = copy.deepcopy(dict(source)), Path.cwd()
    else:
        path = Path(source)
        with in_file(path):
            return _build_spec(read_toml(path, "dataset spec"), path.parent, check_cases=check_cases)
    return _build_spec(data, root, check_cases=check_cases)


def _build_spec(data: dict, root: Path, *, check_cases: bool) -> DatasetSpec:
    check_keys("dataset spec", data, _TOP_KEYS)
    for table in ("base", "inputs", "design"):
        if table not in data:
            raise InvalidParameterError(f"dataset spec must have a [{table}] table")
        if not isinstance(data[table], Mapping):
            raise InvalidParameterError(f"{table} must be a table; got {data[table]!r}")
    name = data.get("name", "dataset")
    description = data.get("description", "")
    if not isinstance(name, str) or not name:
        raise InvalidParameterError(f"name must be a non-empty string; got {name!r}")
    if not isinstance(description, str):
        raise InvalidParameterError(f"description must be a string; got {description!r}")

    base = _read_base(data["base"], root)
    inputs = _read_inputs(data["inputs"])
    design = _read_design(data["design"], inputs)
    # The whole design (sample_id + inputs) is drawn and stored before any solve.
    check_table(f"design.samples = {design.samples}", design.samples, len(inputs) + 1)
    outputs = _table(data, "outputs", _OUTPUT_KEYS)
    keep_pressure = check_bool("outputs.pressure", outputs.get("pressure", False))
    run = _table(data, "run", _RUN_KEYS)
    chunk_size = check_int("run.chunk_size", run.get("chunk_size", DEFAULT_CHUNK_SIZE), 1)
    try:
        base_json = canonical_json(base)
    except (TypeError, ValueError) as exc:
        raise InvalidParameterError(f"base case must hold only finite numbers, strings, tables: {exc}") from None
    spec = DatasetSpec(name, description, base_json, inputs, design, keep_pressure, chunk_size)
    if check_cases:
        check_corner_cases(spec)
    return spec


def _table(data: Mapping, name: str, allowed: tuple[str, ...]) -> dict:
    return table_of(data, name, allowed, where="dataset spec")


def _read_base(table: Mapping, root: Path) -> dict:
    if "case" in table:
        if len(table) != 1:
            raise InvalidParameterError("[base] takes either case = FILE or inline case tables, not both")
        case_path = Path(table["case"])
        if not case_path.is_absolute():
            case_path = root / case_path
        base = read_toml(case_path, "base.case file")
    else:
        base = copy.deepcopy(dict(table))
    check_keys("[base]", base, _CASE_TABLES)
    for key, value in base.items():
        if not isinstance(value, Mapping):
            raise InvalidParameterError(f"base.{key} must be a table; got {value!r}")
    return base


def _read_inputs(table: Mapping) -> tuple[InputRange, ...]:
    check_keys("[inputs]", table, (*INPUT_PATHS, *DERIVED_INPUTS))
    for derived, target in DERIVED_INPUTS.items():
        if derived in table and target in table:
            raise InvalidParameterError(f"[inputs] takes {target} or {derived} (which sets it), not both")
    given = set(table) | {DERIVED_INPUTS[n] for n in table if n in DERIVED_INPUTS}
    missing = [n for n in REQUIRED_INPUTS if n not in given]
    if missing:
        raise InvalidParameterError(
            f"[inputs] must name {', '.join(REQUIRED_INPUTS)} (a [low, high] range or a fixed value); "
            f"missing: {', '.join(missing)}"
        )
    inputs = []
    for name, value in table.items():
        if isinstance(value, (list, tuple)):
            if len(value) != 2:
                raise InvalidParameterError(f"inputs.{name} must be [low, high] or a number; got {value!r}")
            low, high = value
        else:
            low = high = value
        for v in (low, high):
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise InvalidParameterError(f"inputs.{name} must be [low, high] or a number; got {value!r}")
        inputs.append(InputRange(name, float(low), float(high)))
    return tuple(inputs)


def _read_design(table: Mapping, inputs: tuple[InputRange, ...]) -> Design:
    check_keys("[design]", table, _DESIGN_KEYS)
    method = check_choice("design.method", table.get("method", "lhs"), DESIGN_METHODS)
    if "seed" not in table and method != "grid":
        raise InvalidParameterError("design.seed is required for lhs and sobol designs (reproducibility)")
    seed = check_int("design.seed", table.get("seed", 0), 0)
    varied = [i for i in inputs if not i.fixed]
    log_inputs = _read_log_inputs(table.get("log_inputs", []), varied)
    if method == "grid":
        if "samples" in table:
            raise InvalidParameterError("design.samples is not used by a grid design (give design.levels)")
        if "optimization" in table:
            raise InvalidParameterError("design.optimization applies to lhs only")
        levels = _read_levels(table.get("levels"), varied)
        return Design(method, math.prod(levels), seed, "none", levels, log_inputs)
    if "levels" in table:
        raise InvalidParameterError(f"design.levels applies to grid only; method is {method!r}")
    if "samples" not in table:
        raise InvalidParameterError(f"design.samples is required for a {method} design")
    samples = check_int("design.samples", table["samples"], 1, MAX_SAMPLES)
    if method == "sobol" and "optimization" in table:
        raise InvalidParameterError("design.optimization applies to lhs only")
    optimization = check_choice("design.optimization", table.get("optimization", "random-cd"), LHS_OPTIMIZATIONS)
    if method == "sobol":
        optimization = "none"
    return Design(method, samples, seed, optimization, (), log_inputs)


def _read_log_inputs(value: Any, varied: list[InputRange]) -> tuple[str, ...]:
    if not isinstance(value, (list, tuple)) or not all(isinstance(v, str) for v in value):
        raise InvalidParameterError(f"design.log_inputs must be a list of input names; got {value!r}")
    by_name = {i.name: i for i in varied}
    for name in value:
        if name not in by_name:
            raise InvalidParameterError(f"design.log_inputs entry {name!r} must be a varied input {sorted(by_name)}")
        if by_name[name].low <= 0:
            raise InvalidParameterError(
                f"design.log_inputs entry {name!r} needs a range > 0; got low {by_name[name].low!r}"
            )
    return tuple(value)


def _read_levels(value: Any, varied: list[InputRange]) -> tuple[int, ...]:
    if value is None:
        raise InvalidParameterError("design.levels is required for a grid design")
    if isinstance(value, Mapping):
        names = [i.name for i in varied]
        check_keys("design.levels", value, names)
        missing = [n for n in names if n not in value]
        if missing:
            raise InvalidParameterError(f"design.levels misses the varied input(s): {', '.join(missing)}")
        levels = tuple(check_int(f"design.levels.{n}", value[n], 2) for n in names)
    else:
        lv = check_int("design.levels", value, 2)
        levels = tuple(lv for _ in varied)
    if math.prod(levels) > MAX_SAMPLES:
        raise InvalidParameterError(f"design.levels give {math.prod(levels)} samples; at most {MAX_SAMPLES}")
    return levels


def check_corner_cases(spec: DatasetSpec) -> None:
    """Validate the base case at every corner of the input box with :func:`hydrobearing.case.load_case`.

    The corners bound every input taken alone; a constraint on a combination that is monotonic in each
    input (wear depth against clearance and preload, for instance) is then also met inside the box.

    Raises
    ------
    InvalidParameterError
        Naming the corner and the solver's reason.
    """
    from ..case import load_case  # the core layer; imported here so reading a spec stays cheap
    from .evaluate import case_for_sample

    base = spec.base
    axes = [(i.low,) if i.fixed else (i.low, i.high) for i in spec.inputs]
    names = spec.input_names
    for corner in itertools.product(*axes):
        values = dict(zip(names, corner, strict=True))
        try:
            load_case(case_for_sample(base, values))
        except HydrobearingError as exc:
            where = ", ".join(f"{n}={v:g}" for n, v in values.items())
            raise InvalidParameterError(f"the spec's input box gives an invalid case at {where}: {exc}") from None
