"""UQ study specification: TOML -> frozen dataclasses, every key and value checked before any work.

A study names a base case, the uncertain parameters with their distributions, an optional correlation
of their normal scores (Gaussian copula), the sampling, the evaluator (a surrogate or the solver), the
thresholds whose probabilities are wanted, and optional Sobol and ROSS-export sections::

    name = "paper-comparison"
    n_samples = 100000
    sampling = "sobol"          # random | lhs | sobol
    seed = 1
    rotor_mass_per_bearing = 10.0   # kg; default: load / g per sample

    [case]                      # inline base case, or  case = "path/to/case.toml" (or a dataset spec:
                                # its [base] case)
    operation = { speed = 261.8, load = 100.0 }

    [parameters.clearance]
    distribution = "truncnormal"    # normal | truncnormal | uniform | lognormal
    mean = 9e-5
    std = 2e-6
    lower = 8.5e-5
    upper = 9.5e-5

    [correlation]               # correlation of the normal scores
    parameters = ["load", "viscosity"]
    matrix = [[1.0, 0.3], [0.3, 1.0]]

    [evaluator]
    kind = "surrogate"          # surrogate | solver
    model = "models:/hydrobearing-pce@best"
    allow_outside = false
    # refine = true             # an ensemble: the solver answers the samples whose band is wider than
    # tolerance = 0.03          # this (K, C term / matrix max); workers = 2 for those solves

    [thresholds]
    min_film_limit = 5e-6       # m

    [sobol]
    n_base = 4096

    [export]
    speeds = [100.0, 200.0, 300.0]
    n_samples = 64

    [tracking]
    enabled = true
    experiment = "uq"

    [rotor]                     # optional: every sample's bearings in a ROSS rotor (see uq/rotor_spec.py)
    file = "rotor.toml"
    running_speed = 261.8

Lognormal parameters are given by the mean and standard deviation of the variable itself (not of its
logarithm), which is what a tolerance sheet states.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .._checks import check_bool, check_choice, check_int, check_keys, check_positive, check_range
from ..errors import InvalidParameterError
from ..fileio.toml import in_file, read_toml
from ..names import COEFFICIENTS as _COEFFICIENTS
from ..names import INPUTS
from ..runtime.memory import check_table
from .rotor_spec import ROTOR_SET_INPUTS, RotorStudySpec, rotor_study_from_table
from .viscosity import ViscosityLaw

#: The uncertain inputs a study may vary, with the base-case key each overrides and its valid range.
PARAMETERS: dict[str, dict[str, Any]] = {
    **{name: {"path": q.path, "range": q.range, "unit": q.unit} for name, q in INPUTS.items()},
    # Sets the viscosity through [viscosity_law] (hydrobearing.uq.viscosity); not a key of the case.
    "oil_temperature": {"path": ("fluid", "temperature"), "range": (-273.15, math.inf, "neither"), "unit": "°C"},
}
#: Parameters that set another input through a law of the spec, not a key of the case: name -> input set.
DERIVED_PARAMETERS = {"oil_temperature": "viscosity"}

DISTRIBUTIONS = ("normal", "truncnormal", "uniform", "lognormal")
_DIST_KEYS = {
    "normal": ("mean", "std"),
    "truncnormal": ("mean", "std", "lower", "upper"),
    "uniform": ("lower", "upper"),
    "lognormal": ("mean", "std"),
}
SAMPLINGS = ("random", "lhs", "sobol")
EVALUATORS = ("surrogate", "solver")

#: Outputs every evaluator returns (dimensional, SI); ``min_film`` when the evaluator provides it.
COEFFICIENTS = _COEFFICIENTS
OUTPUTS = ("eccentricity_ratio", "attitude_angle_deg", *COEFFICIENTS, "min_film")


def _check_number(name: str, value: Any) -> float:
    # TOML gives int or float; a quoted "90e-6" is a typo to refuse, not a number to coerce.
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise InvalidParameterError(f"{name} must be a finite number; got {value!r}")
    return float(value)


def _check_text(name: str, value: Any) -> str:
    if not isinstance(value, str) or not value.strip():
        raise InvalidParameterError(f"{name} must be a non-empty string; got {value!r}")
    return value


@dataclass(frozen=True)
class UncertainParameter:
    """One uncertain input and its marginal distribution (SI units, degrees for ``wear_angle_deg``).

    ``mean``/``std`` are the variable's own moments (for ``lognormal`` too); ``lower``/``upper`` bound
    ``uniform`` and ``truncnormal``.
    """

    name: str
    distribution: str
    mean: float | None = None
    std: float | None = None
    lower: float | None = None
    upper: float | None = None

    def __post_init__(self) -> None:
        check_choice("parameter name", self.name, PARAMETERS)
        check_choice(f"parameters.{self.name}.distribution", self.distribution, DISTRIBUTIONS)
        need = _DIST_KEYS[self.distribution]
        for key in ("mean", "std", "lower", "upper"):
            value = getattr(self, key)
            if key in need and value is None:
                raise InvalidParameterError(
                    f"parameters.{self.name}: a {self.distribution} distribution needs {', '.join(need)}; "
                    f"{key} is missing"
                )
            if key not in need and value is not None:
                raise InvalidParameterError(
                    f"parameters.{self.name}: a {self.distribution} distribution takes only "
                    f"{', '.join(need)}; got {key}"
                )
        low, high, closed = PARAMETERS[self.name]["range"]
        unit = PARAMETERS[self.name]["unit"]
        where = f"parameters.{self.name}"
        for key in need:
            _check_number(f"{where}.{key}", getattr(self, key))
        if self.std is not None:
            check_positive(f"{where}.std", self.std, unit=unit)
        if self.mean is not None:
            check_range(f"{where}.mean", self.mean, low, high, unit=unit, closed=closed)
        if self.lower is not None:
            # A bound may sit on an open end (uniform on (0, 1e-4] is fine: the end has zero probability).
            check_range(f"{where}.lower", self.lower, low, high, unit=unit, closed="both")
            check_range(f"{where}.upper", self.upper, low, high, unit=unit, closed="both")
            if not self.lower < self.upper:
                raise InvalidParameterError(
                    f"{where}.lower must be < upper; got lower={self.lower!r}, upper={self.upper!r}"
                )
        if self.distribution == "truncnormal" and not self.lower <= self.mean <= self.upper:
            raise InvalidParameterError(
                f"{where}.mean must be in [lower, upper] = [{self.lower:g}, {self.upper:g}]; got {self.mean!r}"
            )
        if self.distribution == "lognormal" and low < 0.0:
            raise InvalidParameterError(f"{where}: a lognormal distribution needs a positive quantity")

    def chaospy(self) -> Any:
        """The marginal as a chaospy distribution."""
        import chaospy

        if self.distribution == "normal":
            return chaospy.Normal(self.mean, self.std)
        if self.distribution == "truncnormal":
            return chaospy.TruncNormal(self.lower, self.upper, self.mean, self.std)
        if self.distribution == "uniform":
            return chaospy.Uniform(self.lower, self.upper)
        # Lognormal from the variable's own mean m and std s: sigma² = ln(1 + (s/m)²), mu = ln m − sigma²/2.
        sigma2 = math.log1p((self.std / self.mean) ** 2)
        return chaospy.LogNormal(math.log(self.mean) - 0.5 * sigma2, math.sqrt(sigma2))


@dataclass(frozen=True, eq=False)
class Correlation:
    """Correlation matrix of the normal scores of ``parameters`` (Gaussian copula, Nataf model)."""

    parameters: tuple[str, ...]
    matrix: np.ndarray

    def __post_init__(self) -> None:
        if len(set(self.parameters)) != len(self.parameters) or len(self.parameters) < 2:
            raise InvalidParameterError(
                f"correlation.parameters must name at least two distinct parameters; got {list(self.parameters)}"
            )
        try:
            m = np.array(self.matrix, dtype=float)
        except (TypeError, ValueError):
            raise InvalidParameterError(
                f"correlation.matrix must be a square table of numbers, one row of {len(self.parameters)} per "
                f"parameter; got {self.matrix!r}"
            ) from None
        n = len(self.parameters)
        if m.shape != (n, n):
            raise InvalidParameterError(
                f"correlation.matrix must be {n} x {n} (one row per parameter); got shape {m.shape}"
            )
        if not np.all(np.isfinite(m)) or not np.allclose(m, m.T, atol=1e-12):
            raise InvalidParameterError("correlation.matrix must be finite and symmetric")
        if not np.allclose(np.diag(m), 1.0, atol=1e-12) or np.any(np.abs(m) > 1.0):
            raise InvalidParameterError("correlation.matrix must have a unit diagonal and entries in [-1, 1]")
        if np.linalg.eigvalsh(m).min() <= 1e-10:
            raise InvalidParameterError("correlation.matrix must be positive definite")
        m.setflags(write=False)
        object.__setattr__(self, "matrix", m)
        object.__setattr__(self, "parameters", tuple(self.parameters))


@dataclass(frozen=True)
class EvaluatorSpec:
    """How samples are evaluated: a surrogate ``model`` (URI or path), or the ``solver``.

    ``allow_outside``: evaluate samples outside the surrogate's training box (flagged) instead of
    refusing the study. ``workers``/``scheduler``: the solver's local pool size / Dask scheduler address.
    ``refine`` (surrogate with error bars): re-solve with the solver every sample whose 95 % band is wider
    than ``tolerance`` (a K or C term's half-band / its matrix's largest entry, default 0.03; ε 0.01, φ 1°),
    with ``workers`` processes (:mod:`hydrobearing.surrogates.refine`).
    """

    kind: str
    model: str | None = None
    allow_outside: bool = False
    workers: int | None = None
    scheduler: str | None = None
    refine: bool = False
    tolerance: float | None = None

    def __post_init__(self) -> None:
        check_choice("evaluator.kind", self.kind, EVALUATORS)
        check_bool("evaluator.allow_outside", self.allow_outside)
        check_bool("evaluator.refine", self.refine)
        if self.model is not None:
            _check_text("evaluator.model", self.model)
        if self.scheduler is not None:
            _check_text("evaluator.scheduler", self.scheduler)
        if self.tolerance is not None:
            if not self.refine:
                raise InvalidParameterError("evaluator.tolerance applies with evaluator.refine = true only")
            _check_number("evaluator.tolerance", self.tolerance)
            check_positive("evaluator.tolerance", self.tolerance)
        if self.kind == "surrogate":
            if not self.model:
                raise InvalidParameterError("evaluator.model is required for a surrogate evaluator")
            if self.scheduler is not None or (self.workers is not None and not self.refine):
                raise InvalidParameterError(
                    "evaluator.workers/scheduler apply to the solver evaluator only (workers: also to a "
                    "surrogate's re-solves with evaluator.refine = true)"
                )
            if self.workers is not None:
                check_int("evaluator.workers", self.workers, 1)
        else:
            if self.refine:
                raise InvalidParameterError("evaluator.refine applies to the surrogate evaluator only")
            if self.model is not None:
                raise InvalidParameterError("evaluator.model applies to the surrogate evaluator only")
            if self.workers is not None:
                check_int("evaluator.workers", self.workers, 1)
            if self.workers is not None and self.scheduler is not None:
                raise InvalidParameterError("give evaluator.workers or evaluator.scheduler, not both")


@dataclass(frozen=True)
class Thresholds:
    """Limits whose exceedance probabilities are estimated.

    ``min_film_limit`` (m): probability that the minimum film is below it (needs ``min_film`` outputs).
    The probabilities of ``kxx − kxy < 0`` and of whirl instability at the running speed are always
    estimated when the coefficients are available.
    """

    min_film_limit: float | None = None

    def __post_init__(self) -> None:
        if self.min_film_limit is not None:
            _check_number("thresholds.min_film_limit", self.min_film_limit)
            check_positive("thresholds.min_film_limit", self.min_film_limit, unit="m")


@dataclass(frozen=True)
class SobolSpec:
    """Saltelli Monte Carlo Sobol indices: ``n_base`` base samples (a power of two), ``n_base (d + 2)``
    evaluations; ``n_bootstrap`` resamples for their confidence intervals."""

    enabled: bool = True
    n_base: int = 4096
    n_bootstrap: int = 200

    def __post_init__(self) -> None:
        check_bool("sobol.enabled", self.enabled)
        check_int("sobol.n_base", self.n_base, 16)
        if self.n_base & (self.n_base - 1):
            raise InvalidParameterError(f"sobol.n_base must be a power of two; got {self.n_base}")
        check_int("sobol.n_bootstrap", self.n_bootstrap, 0)


@dataclass(frozen=True, eq=False)
class ExportSpec:
    """ROSS ``ST_BearingElement`` export: the first ``n_samples`` samples re-evaluated at each speed."""

    speeds: np.ndarray
    n_samples: int = 64
    format: str = "json"

    def __post_init__(self) -> None:
        if not isinstance(self.speeds, (list, tuple, np.ndarray)):
            raise InvalidParameterError(f"export.speeds must be a list of speeds (rad/s); got {self.speeds!r}")
        for s in self.speeds:
            _check_number("export.speeds[]", s)
        speeds = np.array(self.speeds, dtype=float).ravel()
        if speeds.size == 0:
            raise InvalidParameterError("export.speeds must list at least one speed (rad/s)")
        for s in speeds:
            check_positive("export.speeds[]", s, unit="rad/s")
        if np.any(np.diff(speeds) <= 0):
            raise InvalidParameterError("export.speeds must be strictly increasing")
        check_int("export.n_samples", self.n_samples, 1)
        check_choice("export.format", self.format, ("json", "npz"))
        speeds.setflags(write=False)
        object.__setattr__(self, "speeds", speeds)


@dataclass(frozen=True)
class TrackingSpec:
    """MLflow: ``uri`` None uses the project's default (local SQLite store / MLFLOW_TRACKING_URI)."""

    enabled: bool = True
    uri: str | None = None
    experiment: str = "hydrobearing-uq"

    def __post_init__(self) -> None:
        check_bool("tracking.enabled", self.enabled)
        if self.uri is not None:
            _check_text("tracking.uri", self.uri)
        _check_text("tracking.experiment", self.experiment)


@dataclass(frozen=True, eq=False)
class UQSpec:
    """A complete UQ study. Build it with :func:`load_spec` (TOML) or :func:`spec_from_dict`."""

    name: str
    case: Mapping[str, Any]
    parameters: tuple[UncertainParameter, ...]
    evaluator: EvaluatorSpec
    n_samples: int = 10000
    sampling: str = "sobol"
    seed: int = 0
    correlation: Correlation | None = None
    thresholds: Thresholds = field(default_factory=Thresholds)
    rotor_mass_per_bearing: float | None = None
    confidence: float = 0.95
    outputs: tuple[str, ...] | None = None
    sobol: SobolSpec | None = None
    export: ExportSpec | None = None
    tracking: TrackingSpec = field(default_factory=TrackingSpec)
    source: dict[str, Any] = field(default_factory=dict)
    viscosity_law: ViscosityLaw | None = None
    rotor: RotorStudySpec | None = None  # [rotor]: rotor level (uq/rotor.py)

    def __post_init__(self) -> None:
        _check_text("name", self.name)
        if not self.parameters:
            raise InvalidParameterError("a UQ study needs at least one entry under [parameters]")
        names = [p.name for p in self.parameters]
        if len(set(names)) != len(names):
            raise InvalidParameterError(f"parameters must be distinct; got {names}")
        if "oil_temperature" in names:
            if self.viscosity_law is None:
                raise InvalidParameterError("parameters.oil_temperature needs a [viscosity_law] table (kind, a, b, c)")
            if "viscosity" in names:
                raise InvalidParameterError("give parameters.viscosity or parameters.oil_temperature, not both")
        check_int("n_samples", self.n_samples, 2)
        check_choice("sampling", self.sampling, SAMPLINGS)
        if self.sampling == "sobol" and self.n_samples & (self.n_samples - 1):
            # A Sobol' sequence keeps its balance properties only for powers of two.
            raise InvalidParameterError(
                f"n_samples must be a power of two with sampling = 'sobol'; got {self.n_samples}"
            )
        check_int("seed", self.seed, 0)
        # The samples, their outputs and (for Saltelli's Sobol' estimate) N (d + 2) evaluations are held at once.
        saltelli = len(self.parameters) + 2 if self.sobol is not None and self.sobol.enabled else 1
        check_table(f"n_samples = {self.n_samples}", self.n_samples * saltelli, len(self.parameters) + len(OUTPUTS))
        _check_number("confidence", self.confidence)
        check_range("confidence", self.confidence, 0.0, 1.0, closed="neither")
        if self.rotor_mass_per_bearing is not None:
            _check_number("rotor_mass_per_bearing", self.rotor_mass_per_bearing)
            check_positive("rotor_mass_per_bearing", self.rotor_mass_per_bearing, unit="kg")
        if self.correlation is not None:
            for p in self.correlation.parameters:
                if p not in names:
                    raise InvalidParameterError(f"correlation.parameters names {p!r}, which is not under [parameters]")
            if self.sobol is not None and self.sobol.enabled:
                raise InvalidParameterError(
                    "Sobol indices assume independent inputs; remove [correlation] or set sobol.enabled = false"
                )
        if self.outputs is not None:
            for o in self.outputs:
                check_choice("outputs[]", o, OUTPUTS)
        if self.export is not None and self.export.n_samples > self.n_samples:
            raise InvalidParameterError(
                f"export.n_samples must be <= n_samples = {self.n_samples}; got {self.export.n_samples}"
            )
        # --- [rotor] (uq/rotor.py) ---
        if self.rotor is not None:
            set_by_rotor = [n for n in names if n in ROTOR_SET_INPUTS]
            if set_by_rotor:
                raise InvalidParameterError(
                    f"parameters {', '.join(set_by_rotor)} cannot be uncertain in a [rotor] study: the rotor "
                    "sets the speed (its analysis speeds) and the load (its weight share or the case's)"
                )
            for n in self.rotor.independent:
                if n not in names:
                    raise InvalidParameterError(
                        f"rotor.independent must name parameters of the study ({', '.join(names)}); got {n!r}"
                    )
            if self.rotor.n_samples is not None and self.rotor.n_samples > self.n_samples:
                raise InvalidParameterError(
                    f"rotor.n_samples must be <= n_samples = {self.n_samples}; got {self.rotor.n_samples}"
                )
        # --- end [rotor] ---
        object.__setattr__(self, "parameters", tuple(self.parameters))

    @property
    def parameter_names(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.parameters)

    def base_value(self, name: str) -> float | None:
        """The base case's value of input ``name`` (None when the case does not set it)."""
        node: Any = self.case
        for key in PARAMETERS[name]["path"]:
            if not isinstance(node, Mapping) or key not in node:
                return None
            node = node[key]
        return float(node)


_TOP_KEYS = (
    "name",
    "case",
    "n_samples",
    "sampling",
    "seed",
    "parameters",
    "correlation",
    "evaluator",
    "thresholds",
    "rotor_mass_per_bearing",
    "confidence",
    "outputs",
    "sobol",
    "export",
    "tracking",
    "viscosity_law",
    "rotor",
)


def _table(data: Mapping[str, Any], key: str) -> Mapping[str, Any]:
    value = data.get(key, {})
    if not isinstance(value, Mapping):
        raise InvalidParameterError(f"[{key}] must be a table; got {type(value).__name__}")
    return value


def spec_from_dict(data: Mapping[str, Any], base_dir: str | Path | None = None) -> UQSpec:
    """Build a :class:`UQSpec` from a parsed TOML mapping; relative ``case`` paths resolve in ``base_dir``.

    Raises
    ------
    InvalidParameterError
        On an unknown key, a missing key, or a value out of its range.
    """
    check_keys("the UQ spec", data, _TOP_KEYS)
    for required in ("case", "parameters", "evaluator"):
        if required not in data:
            raise InvalidParameterError(f"the UQ spec needs a [{required}] entry")
    case = data["case"]
    if isinstance(case, str):
        path = Path(case)
        if not path.is_absolute() and base_dir is not None:
            path = Path(base_dir) / path
        case = read_toml(path, "case file")
        if isinstance(case.get("base"), Mapping) and "inputs" in case:
            # A dataset spec: its base case is the one the surrogate was trained on (grid, model included).
            case = dict(case["base"])
    elif not isinstance(case, Mapping):
        raise InvalidParameterError("case must be a table (inline case) or a path to a case TOML file")

    params = []
    for name, table in _table(data, "parameters").items():
        check_choice("parameter name", name, PARAMETERS)
        if not isinstance(table, Mapping):
            raise InvalidParameterError(f"[parameters.{name}] must be a table")
        check_keys(f"[parameters.{name}]", table, ("distribution", "mean", "std", "lower", "upper"))
        if "distribution" not in table:
            raise InvalidParameterError(f"parameters.{name}.distribution is required")
        params.append(UncertainParameter(name=name, **dict(table)))

    correlation = None
    if "correlation" in data:
        corr = _table(data, "correlation")
        check_keys("[correlation]", corr, ("parameters", "matrix"))
        if "parameters" not in corr or "matrix" not in corr:
            raise InvalidParameterError("[correlation] needs parameters and matrix")
        correlation = Correlation(parameters=tuple(corr["parameters"]), matrix=corr["matrix"])

    ev = _table(data, "evaluator")
    check_keys("[evaluator]", ev, ("kind", "model", "allow_outside", "workers", "scheduler", "refine", "tolerance"))
    if "kind" not in ev:
        raise InvalidParameterError("evaluator.kind is required ('surrogate' or 'solver')")
    evaluator = EvaluatorSpec(**dict(ev))

    th = _table(data, "thresholds")
    check_keys("[thresholds]", th, ("min_film_limit",))
    thresholds = Thresholds(**dict(th))

    sobol = None
    if "sobol" in data:
        sb = _table(data, "sobol")
        check_keys("[sobol]", sb, ("enabled", "n_base", "n_bootstrap"))
        sobol = SobolSpec(**dict(sb))

    export = None
    if "export" in data:
        ex = _table(data, "export")
        check_keys("[export]", ex, ("speeds", "n_samples", "format"))
        if "speeds" not in ex:
            raise InvalidParameterError("export.speeds is required (rad/s)")
        export = ExportSpec(**dict(ex))

    tr = _table(data, "tracking")
    check_keys("[tracking]", tr, ("enabled", "uri", "experiment"))
    tracking = TrackingSpec(**dict(tr))

    viscosity_law = None
    if "viscosity_law" in data:
        law = _table(data, "viscosity_law")
        check_keys("[viscosity_law]", law, ("kind", "a", "b", "c"))
        viscosity_law = ViscosityLaw(**dict(law))

    rotor = rotor_study_from_table(data["rotor"], base_dir) if "rotor" in data else None  # [rotor]
    outputs = data.get("outputs")
    kwargs = {
        k: data[k] for k in ("n_samples", "sampling", "seed", "rotor_mass_per_bearing", "confidence") if k in data
    }
    return UQSpec(
        name=str(data.get("name", "uq")),
        case=case,
        parameters=tuple(params),
        evaluator=evaluator,
        correlation=correlation,
        thresholds=thresholds,
        outputs=None if outputs is None else tuple(outputs),
        sobol=sobol,
        export=export,
        tracking=tracking,
        source=dict(data),
        viscosity_law=viscosity_law,
        rotor=rotor,
        **kwargs,
    )


def load_spec(path: str | Path) -> UQSpec:
    """Read a UQ spec TOML file (see the module docstring for its keys)."""
    path = Path(path)
    with in_file(path):
        return spec_from_dict(read_toml(path, "UQ spec"), base_dir=path.parent)
