"""Rotor file: TOML → frozen dataclasses, every key and range checked before any solve.

Tables (SI units; speeds in rad/s)::

    name = "test-rig"                       # optional
    description = "..."                     # optional

    [shaft]
    material = { density = 7850.0, youngs_modulus = 2.05e11, poisson_ratio = 0.29 }   # kg/m³, Pa, -
    elements = [                            # nodes 0 … n at the element ends, left to right
        { length = 0.1, outer_diameter = 0.05 },                      # m; inner_diameter optional, default 0
        { length = 0.1, outer_diameter = 0.05, inner_diameter = 0.02 },
    ]

    [[disks]]
    node = 1
    mass = 20.0                             # kg
    polar_inertia = 0.1                     # kg·m²
    diametral_inertia = 0.05                # kg·m²

    [[bearings]]
    node = 0
    case = "bearing.toml"                   # a hydrobearing case, relative to this file: K and C solved at
                                            # each analysis speed; or surrogate = "models/demo/pce" beside it
    [[bearings]]
    node = 2
    kxx = 1e7                               # fixed coefficients, N/m and N·s/m; missing ones are 0
    kyy = 1e7
    cxx = 1e3
    cyy = 1e3

    [analysis]
    speeds = "50:550:21"                    # a list, or "START:STOP:COUNT" (rad/s, both ends included)
    modes = 4                               # damped modes kept per speed, lowest first
    running_speed = 261.8                   # rad/s; mode shapes and the API 684 margin (default: top speed)

Unknown tables or keys and out-of-range values are refused with the key, its valid range and unit.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .._checks import check_int, check_keys, check_positive, check_range, readonly
from ..errors import InvalidParameterError
from ..fileio.toml import read_toml

#: Names of the eight bearing coefficients in [[xx, xy], [yx, yy]] order (N/m, then N·s/m).
STIFFNESS_KEYS = ("kxx", "kxy", "kyx", "kyy")
DAMPING_KEYS = ("cxx", "cxy", "cyx", "cyy")
COEFFICIENT_KEYS = (*STIFFNESS_KEYS, *DAMPING_KEYS)

_TOP_KEYS = ("name", "description", "shaft", "disks", "bearings", "analysis")
_SHAFT_KEYS = ("material", "elements")
_MATERIAL_KEYS = ("density", "youngs_modulus", "poisson_ratio")
_ELEMENT_KEYS = ("length", "outer_diameter", "inner_diameter")
_DISK_KEYS = ("node", "mass", "polar_inertia", "diametral_inertia")
_BEARING_KEYS = ("node", "case", "surrogate", *COEFFICIENT_KEYS)
_ANALYSIS_KEYS = ("speeds", "modes", "running_speed")
#: Most modes a study may ask for: ROSS's eigen solve is asked for twice as many eigenvalues.
MAX_MODES = 40


def _number(name: str, value: Any) -> float:
    # TOML gives int or float; a quoted "7850" is a typo to refuse, not a number to coerce.
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise InvalidParameterError(f"{name} must be a finite number; got {value!r}")
    return float(value)


def _positive(name: str, value: Any, unit: str) -> float:
    return check_positive(name, _number(name, value), unit=unit)


def _text(name: str, value: Any) -> str:
    if not isinstance(value, str) or not value.strip():
        raise InvalidParameterError(f"{name} must be a non-empty string; got {value!r}")
    return value


@dataclass(frozen=True)
class Material:
    """Shaft material: density kg/m³, Young's modulus Pa, Poisson's ratio in (-1, 0.5)."""

    density: float
    youngs_modulus: float
    poisson_ratio: float

    def __post_init__(self) -> None:
        _positive("shaft.material.density", self.density, "kg/m³")
        _positive("shaft.material.youngs_modulus", self.youngs_modulus, "Pa")
        _number("shaft.material.poisson_ratio", self.poisson_ratio)
        check_range("shaft.material.poisson_ratio", self.poisson_ratio, -1.0, 0.5, closed="neither")

    @property
    def shear_modulus(self) -> float:
        """G = E / (2 (1 + ν)), Pa."""
        return self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))


@dataclass(frozen=True)
class ShaftSection:
    """One Timoshenko beam element of the shaft: lengths and diameters in m."""

    length: float
    outer_diameter: float
    inner_diameter: float = 0.0
    index: int = 0

    def __post_init__(self) -> None:
        where = f"shaft.elements[{self.index}]"
        _positive(f"{where}.length", self.length, "m")
        _positive(f"{where}.outer_diameter", self.outer_diameter, "m")
        _number(f"{where}.inner_diameter", self.inner_diameter)
        check_range(f"{where}.inner_diameter", self.inner_diameter, 0.0, self.outer_diameter, unit="m", closed="left")

    @property
    def area(self) -> float:
        """Cross-section, m²."""
        return math.pi / 4.0 * (self.outer_diameter**2 - self.inner_diameter**2)

    @property
    def second_moment(self) -> float:
        """Second moment of area I, m⁴."""
        return math.pi / 64.0 * (self.outer_diameter**4 - self.inner_diameter**4)


@dataclass(frozen=True)
class Disk:
    """A rigid disk at ``node``: mass kg, polar and diametral moments of inertia kg·m²."""

    node: int
    mass: float
    polar_inertia: float
    diametral_inertia: float
    index: int = 0

    def __post_init__(self) -> None:
        where = f"disks[{self.index}]"
        _positive(f"{where}.mass", self.mass, "kg")
        for key in ("polar_inertia", "diametral_inertia"):
            _number(f"{where}.{key}", getattr(self, key))
            check_range(f"{where}.{key}", getattr(self, key), 0.0, math.inf, unit="kg·m²", closed="left")


@dataclass(frozen=True)
class BearingSupport:
    """A bearing at ``node``: a hydrobearing case (solved, or predicted by ``surrogate``) or fixed K, C.

    ``case`` and ``surrogate`` are resolved paths (the surrogate may also be an MLflow URI);
    ``stiffness`` (N/m) and ``damping`` (N·s/m) are (2, 2) arrays for a fixed bearing, None otherwise.
    """

    node: int
    case: Path | None = None
    surrogate: str | None = None
    stiffness: np.ndarray | None = None
    damping: np.ndarray | None = None
    index: int = 0

    @property
    def hydrodynamic(self) -> bool:
        return self.case is not None

    def __post_init__(self) -> None:
        where = f"bearings[{self.index}]"
        if (self.case is None) == (self.stiffness is None):
            raise InvalidParameterError(
                f'{where} must give either case = "file.toml" or fixed coefficients '
                f"({', '.join(COEFFICIENT_KEYS)}), not both and not neither"
            )
        if self.surrogate is not None and self.case is None:
            raise InvalidParameterError(f"{where}.surrogate needs case (the bearing whose coefficients it predicts)")


@dataclass(frozen=True, eq=False)
class AnalysisSpec:
    """Speeds (rad/s, strictly increasing), damped modes kept per speed, running speed (rad/s)."""

    speeds: np.ndarray
    modes: int = 4
    running_speed: float | None = None

    def __post_init__(self) -> None:
        check_int("analysis.modes", self.modes, 1, MAX_MODES)
        speeds = np.asarray(self.speeds, dtype=float)
        if speeds.ndim != 1 or speeds.size < 2:
            raise InvalidParameterError(f"analysis.speeds must hold at least 2 speeds (rad/s); got {speeds.size}")
        for s in speeds:
            check_positive("analysis.speeds[]", s, unit="rad/s")
        if np.any(np.diff(speeds) <= 0):
            raise InvalidParameterError("analysis.speeds must be strictly increasing (rad/s)")
        object.__setattr__(self, "speeds", readonly(speeds))
        if self.running_speed is None:
            object.__setattr__(self, "running_speed", float(speeds[-1]))
        else:
            _number("analysis.running_speed", self.running_speed)
            check_range(
                "analysis.running_speed", self.running_speed, speeds[0], speeds[-1], unit="rad/s", closed="both"
            )


@dataclass(frozen=True)
class RotorSpec:
    """A validated rotor file. Nodes are 0 … len(elements) at the element ends, from the left."""

    material: Material
    elements: tuple[ShaftSection, ...]
    disks: tuple[Disk, ...]
    bearings: tuple[BearingSupport, ...]
    analysis: AnalysisSpec
    name: str = ""
    description: str = ""
    source: Path | None = None

    @property
    def n_nodes(self) -> int:
        return len(self.elements) + 1

    @property
    def node_positions(self) -> np.ndarray:
        """Axial position of each node, m, shape (n_nodes,), node 0 at 0."""
        return np.concatenate([[0.0], np.cumsum([e.length for e in self.elements])])

    def __post_init__(self) -> None:
        if not self.elements:
            raise InvalidParameterError("shaft.elements must list at least one element")
        if len(self.bearings) < 1:
            raise InvalidParameterError("a rotor needs at least one [[bearings]] entry")
        last = len(self.elements)
        for kind, items in (("disks", self.disks), ("bearings", self.bearings)):
            for item in items:
                check_int(f"{kind}[{item.index}].node", item.node, 0, last)
        nodes = [b.node for b in self.bearings]
        if len(set(nodes)) != len(nodes):
            raise InvalidParameterError(f"bearings must sit at distinct nodes; got nodes {nodes}")


def parse_speeds(value: Any) -> np.ndarray:
    """``analysis.speeds``: a list of numbers, or ``"START:STOP:COUNT"`` (linspace, ends included), rad/s."""
    if isinstance(value, str):
        parts = value.split(":")
        if len(parts) != 3:
            raise InvalidParameterError(f'analysis.speeds must be a list or "START:STOP:COUNT" (rad/s); got {value!r}')
        try:
            start, stop = float(parts[0]), float(parts[1])
            count = int(parts[2])
        except ValueError:
            raise InvalidParameterError(
                f'analysis.speeds must be a list or "START:STOP:COUNT" (rad/s); got {value!r}'
            ) from None
        check_positive("analysis.speeds START", start, unit="rad/s")
        check_range("analysis.speeds STOP", stop, start, math.inf, unit="rad/s", closed="neither")
        check_int("analysis.speeds COUNT", count, 2)
        return np.linspace(start, stop, count)
    if not isinstance(value, (list, tuple)):
        raise InvalidParameterError(f'analysis.speeds must be a list or "START:STOP:COUNT" (rad/s); got {value!r}')
    return np.array([_number("analysis.speeds[]", v) for v in value], dtype=float)


def _table(data: Mapping[str, Any], key: str, where: str, allowed: tuple[str, ...]) -> Mapping[str, Any]:
    value = data.get(key, {})
    if not isinstance(value, Mapping):
        raise InvalidParameterError(f"{where} must be a table; got {type(value).__name__}")
    check_keys(where, value, allowed)
    return value


def _require(table: Mapping[str, Any], where: str, key: str) -> Any:
    if key not in table:
        raise InvalidParameterError(f"{where}.{key} is required")
    return table[key]


def _list_of_tables(data: Mapping[str, Any], key: str) -> list[Mapping[str, Any]]:
    value = data.get(key, [])
    if not isinstance(value, list) or not all(isinstance(v, Mapping) for v in value):
        raise InvalidParameterError(f"{key} must be an array of tables ([[{key}]]); got {type(value).__name__}")
    return value


def _bearing(table: Mapping[str, Any], k: int, base_dir: Path) -> BearingSupport:
    where = f"bearings[{k}]"
    check_keys(f"[[bearings]] entry {k}", table, _BEARING_KEYS)
    node = _require(table, where, "node")
    given = [name for name in COEFFICIENT_KEYS if name in table]
    if "case" in table:
        if given:
            raise InvalidParameterError(f"{where} gives case and fixed coefficients ({', '.join(given)}); give one")
        path = Path(_text(f"{where}.case", table["case"]))
        path = path if path.is_absolute() else base_dir / path
        if not path.is_file():
            raise InvalidParameterError(f"{where}.case must be an existing case file; got {str(path)!r}")
        surrogate = table.get("surrogate")
        if surrogate is not None:
            surrogate = _text(f"{where}.surrogate", surrogate)
            local = Path(surrogate) if Path(surrogate).is_absolute() else base_dir / surrogate
            # A path beside the rotor file wins; anything else is passed on (an MLflow URI or a cwd path).
            surrogate = str(local) if local.exists() else surrogate
        return BearingSupport(node=node, case=path, surrogate=surrogate, index=k)
    if "surrogate" in table:
        raise InvalidParameterError(f"{where}.surrogate needs case (the bearing whose coefficients it predicts)")
    if not given:
        raise InvalidParameterError(
            f'{where} must give either case = "file.toml" or fixed coefficients ({", ".join(COEFFICIENT_KEYS)})'
        )
    values = {name: _number(f"{where}.{name}", table.get(name, 0.0)) for name in COEFFICIENT_KEYS}
    stiffness = readonly([[values["kxx"], values["kxy"]], [values["kyx"], values["kyy"]]])
    damping = readonly([[values["cxx"], values["cxy"]], [values["cyx"], values["cyy"]]])
    return BearingSupport(node=node, stiffness=stiffness, damping=damping, index=k)


def rotor_from_dict(data: Mapping[str, Any], base_dir: str | Path = ".", source: Path | None = None) -> RotorSpec:
    """Validate a parsed rotor file; relative case and surrogate paths resolve in ``base_dir``.

    Raises
    ------
    InvalidParameterError
        On an unknown table or key, a missing key, or a value outside its range.
    """
    base_dir = Path(base_dir)
    check_keys("the rotor file", data, _TOP_KEYS)
    if "shaft" not in data:
        raise InvalidParameterError("the rotor file needs a [shaft] table")
    shaft = _table(data, "shaft", "[shaft]", _SHAFT_KEYS)
    material_table = _table(shaft, "material", "shaft.material", _MATERIAL_KEYS)
    material = Material(**{k: _require(material_table, "shaft.material", k) for k in _MATERIAL_KEYS})
    elements = []
    for k, e in enumerate(_list_of_tables(shaft, "elements")):
        check_keys(f"shaft.elements[{k}]", e, _ELEMENT_KEYS)
        elements.append(
            ShaftSection(
                length=_require(e, f"shaft.elements[{k}]", "length"),
                outer_diameter=_require(e, f"shaft.elements[{k}]", "outer_diameter"),
                inner_diameter=e.get("inner_diameter", 0.0),
                index=k,
            )
        )
    disks = []
    for k, d in enumerate(_list_of_tables(data, "disks")):
        check_keys(f"[[disks]] entry {k}", d, _DISK_KEYS)
        disks.append(Disk(**{key: _require(d, f"disks[{k}]", key) for key in _DISK_KEYS}, index=k))
    bearings = tuple(_bearing(b, k, base_dir) for k, b in enumerate(_list_of_tables(data, "bearings")))
    if "analysis" not in data:
        raise InvalidParameterError("the rotor file needs an [analysis] table (speeds, modes)")
    an = _table(data, "analysis", "[analysis]", _ANALYSIS_KEYS)
    analysis = AnalysisSpec(
        speeds=parse_speeds(_require(an, "analysis", "speeds")),
        modes=an.get("modes", 4),
        running_speed=an.get("running_speed"),
    )
    return RotorSpec(
        material=material,
        elements=tuple(elements),
        disks=tuple(disks),
        bearings=bearings,
        analysis=analysis,
        name=str(data.get("name", "")),
        description=str(data.get("description", "")),
        source=source,
    )


def load_rotor(path: str | Path) -> RotorSpec:
    """Read and validate a rotor TOML file (see the module docstring)."""
    path = Path(path)
    return rotor_from_dict(read_toml(path, "rotor file"), base_dir=path.parent, source=path)
