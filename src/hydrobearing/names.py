"""One table of names: every input and output the project reads or writes, defined once.

Each :class:`Input` says where the key lives in a case file, its unit (the key's own: degrees for a key ending
in ``_deg``), its valid range in that unit, its command-line flag, its symbol and the dimensionless group it
enters. Each :class:`Output` says its unit, where it sits in a 2 × 2 matrix, its dimensionless form and how a
figure shows it. The case reader, the dataset and UQ specs, the surrogate command line, the thresholds, the
plots and the studies all take their names, units and ranges from here, so a rule changes in one place.

Frames, signs and the dimensionless groups: ``docs/conventions.md``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from ._checks import check_range

#: Row-major order of a 2 × 2 coefficient matrix [[xx, xy], [yx, yy]].
MATRIX_INDEX = ("xx", "xy", "yx", "yy")


@dataclass(frozen=True)
class Display:
    """How a figure or a report table shows a quantity: ``value_si * scale`` in ``unit``."""

    unit: str
    scale: float = 1.0


@dataclass(frozen=True)
class Input:
    """One input of a case.

    name : the key (also the column of a dataset, the parameter of a UQ spec, the query column of a surrogate)
    table : the case-file table that holds it (``bearing``, ``fluid``, ``operation``, ``model``)
    unit : the key's own unit ("" for a pure number)
    low, high, closed : valid range in ``unit``; ``closed`` is "both", "left", "right" or "neither"
    description, symbol : for messages, help texts and figure labels
    group : the dimensionless group the input enters (docs/conventions.md), "" if none
    """

    name: str
    table: str
    unit: str
    low: float
    high: float
    closed: str
    description: str
    symbol: str
    group: str = ""
    display: Display | None = None

    @property
    def path(self) -> tuple[str, str]:
        """(table, key) in a case file."""
        return self.table, self.name

    @property
    def flag(self) -> str:
        """Command-line flag, e.g. ``--wear-angle-deg``."""
        return "--" + self.name.replace("_", "-")

    @property
    def range(self) -> tuple[float, float, str]:
        return self.low, self.high, self.closed

    @property
    def label(self) -> str:
        """Figure label in engineering units, e.g. ``wear depth d0, µm``."""
        d = self.display or Display(self.unit)
        return f"{self.description} {self.symbol}, {d.unit}" if d.unit else f"{self.description} {self.symbol}"

    def check(self, value: Any, where: str | None = None) -> float:
        """``value`` as a float if it is a number in range; else InvalidParameterError naming the key and its
        range in the key's unit. Booleans and strings are refused, not coerced."""
        return check_range(where or self.name, value, self.low, self.high, unit=self.unit, closed=self.closed)


@dataclass(frozen=True)
class Output:
    """One scalar output (a column of a dataset row, a sweep table, a UQ study).

    unit : SI unit ("" for a pure number); matrix, index : "stiffness" | "damping" and the (i, j) entry for the
    eight coefficients; dimensionless : the name of the dimensionless column ("" if none); count : an integer
    work count.
    """

    name: str
    unit: str
    description: str
    symbol: str = ""
    matrix: str = ""
    index: tuple[int, int] | None = None
    dimensionless: str = ""
    count: bool = False
    display: Display | None = None

    @property
    def label(self) -> str:
        d = self.display or Display(self.unit)
        head = f"{self.description} {self.symbol}".strip()
        return f"{head}, {d.unit}" if d.unit else head


_INF = math.inf
_MICRO = Display("µm", 1e6)
_MM = Display("mm", 1e3)

INPUTS: dict[str, Input] = {
    i.name: i
    for i in (
        Input("stator_radius", "bearing", "m", 0.0, _INF, "neither", "stator radius", "R_o", "F/R, S", _MM),
        Input("clearance", "bearing", "m", 0.0, _INF, "neither", "radial clearance", "F", "F/R, S", _MICRO),
        Input("length", "bearing", "m", 0.0, _INF, "neither", "bearing length", "L", "L/D, S", _MM),
        Input("preload", "bearing", "", 0.0, 1.0, "left", "preload", "m", "m"),
        Input("wear_depth", "bearing", "m", 0.0, _INF, "left", "wear depth", "d0", "d0/F", _MICRO),
        # Dufrane wear from the bottom of the bore: beyond ±90° it would be on the upper half (geometry/profiles.py).
        Input("wear_angle_deg", "bearing", "deg", -90.0, 90.0, "both", "wear angle", "γ", "γ"),
        Input("viscosity", "fluid", "Pa·s", 0.0, _INF, "neither", "viscosity", "μ", "S", Display("mPa·s", 1e3)),
        Input("density", "fluid", "kg/m³", 0.0, _INF, "neither", "density", "ρ"),
        Input("speed", "operation", "rad/s", 0.0, _INF, "neither", "rotor speed", "ω", "S"),
        Input("load", "operation", "N", 0.0, _INF, "neither", "static load", "W", "S", Display("kN", 1e-3)),
        Input("load_angle_deg", "operation", "deg", -360.0, 360.0, "both", "load direction", "", ""),
        Input("p_in", "model", "Pa", -_INF, _INF, "neither", "pressure at z = 0", "p_in", "", Display("MPa", 1e-6)),
        Input("p_out", "model", "Pa", -_INF, _INF, "neither", "pressure at z = L", "p_out", "", Display("MPa", 1e-6)),
        Input("p_cav", "model", "Pa", -_INF, _INF, "neither", "cavitation pressure", "p_cav", "", Display("MPa", 1e-6)),
    )
}


@dataclass(frozen=True)
class Group:
    """One dimensionless group of the similarity solution (docs/conventions.md, "Dimensionless groups").

    name : the key (a dataset input that sets ``sets`` from the rest of the case, and a surrogate's group)
    formula : how it is formed from the inputs, for messages
    sets : the dimensional input a dataset design sets from it ("" for a group that is an input itself)
    low, high, closed : valid range
    """

    name: str
    symbol: str
    formula: str
    sets: str
    low: float
    high: float
    closed: str
    description: str

    @property
    def range(self) -> tuple[float, float, str]:
        return self.low, self.high, self.closed


GROUPS: dict[str, Group] = {
    g.name: g
    for g in (
        Group(
            "sommerfeld_number",
            "S",
            "S = viscosity·speed·length·stator_radius³/(π·load·clearance²)",
            "load",
            0.0,
            _INF,
            "neither",
            "Sommerfeld number",
        ),
        Group(
            "length_to_diameter",
            "L/D",
            "L/D = length/(2·stator_radius)",
            "length",
            0.0,
            _INF,
            "neither",
            "length over diameter",
        ),
        Group(
            "clearance_ratio",
            "F/R",
            "F/R = clearance/stator_radius",
            "clearance",
            0.0,
            1.0,
            "neither",
            "clearance over radius",
        ),
        Group(
            "wear_ratio",
            "d0/F",
            "d0/F = wear_depth/clearance",
            "wear_depth",
            0.0,
            _INF,
            "left",
            "wear depth over clearance",
        ),
    )
}

_MN_M = Display("MN/m", 1e-6)
_KNS_M = Display("kN·s/m", 1e-3)


def _coefficients() -> tuple[Output, ...]:
    """The eight coefficients, then their dimensionless forms (K̄ = K F / W, C̄ = C F ω / W)."""
    kinds = (("stiffness", "k", "N/m", _MN_M, "K F / W"), ("damping", "c", "N·s/m", _KNS_M, "C F ω / W"))
    dimensional, dimensionless = [], []
    for matrix, letter, si, shown, group in kinds:
        for k, ij in enumerate(MATRIX_INDEX):
            name, where = f"{letter}{ij}", (k // 2, k % 2)
            symbol = f"{letter.upper()}_{ij}"
            dimensional.append(Output(name, si, matrix, symbol, matrix, where, f"{name}_bar", display=shown))
            bar = Output(f"{name}_bar", "", f"{matrix} {group}", symbol, f"{matrix}_dimensionless", where)
            dimensionless.append(bar)
    return (*dimensional, *dimensionless)


OUTPUTS: dict[str, Output] = {
    o.name: o
    for o in (
        Output("x", "m", "rotor centre x", "x", display=_MICRO),
        Output("y", "m", "rotor centre y", "y", display=_MICRO),
        Output("eccentricity_ratio", "", "eccentricity ratio", "ε"),
        Output("attitude_angle_deg", "deg", "attitude angle", "φ"),
        Output("sommerfeld", "", "Sommerfeld number", "S"),
        Output("fx", "N", "film force x", "f_x"),
        Output("fy", "N", "film force y", "f_y"),
        Output("force_radial", "N", "film force along the line of centres", "f_r"),
        Output("force_tangential", "N", "film force across the line of centres", "f_t"),
        *_coefficients(),
        Output("min_film", "m", "minimum film", "h_min", dimensionless="min_film_bar", display=_MICRO),
        Output("min_film_bar", "", "minimum film over clearance", "h_min/F"),
        # The design charts' groups (docs/conventions.md, "Dimensionless groups"); R = R_o, f = T / (W R).
        Output("friction_group", "", "friction group", "(R/F) f"),
        Output("flow_group", "", "side-flow group", "Q / (R F ω L)"),
        Output("max_pressure", "Pa", "peak pressure", "p_max", display=Display("MPa", 1e-6)),
        Output("friction_torque", "N·m", "friction torque", "T_f"),
        Output("power_loss", "W", "power loss", "P"),
        Output("side_flow", "m³/s", "side flow", "Q", display=Display("l/min", 6e4)),
        Output("whirl_ratio", "", "whirl frequency ratio", "Ω/ω"),
        Output("critical_mass", "kg", "critical mass per bearing (Lund)", "m_crit"),
        Output("kxx_minus_kxy", "N/m", "k_xx − k_xy", "", display=_MN_M),
        Output("kyy_minus_kyx", "N/m", "k_yy − k_yx", "", display=_MN_M),
        Output("iterations", "", "Newton iterations", count=True),
        Output("pressure_solves", "", "pressure solves", count=True),
        Output("factorizations", "", "sparse factorizations", count=True),
        Output("residual", "", "equilibrium residual |f + W| / W"),
    )
}

STIFFNESS = tuple(o.name for o in OUTPUTS.values() if o.matrix == "stiffness")
DAMPING = tuple(o.name for o in OUTPUTS.values() if o.matrix == "damping")
COEFFICIENTS = STIFFNESS + DAMPING
COUNTS = tuple(o.name for o in OUTPUTS.values() if o.count)

#: Columns of a dataset row, in order (a subset of OUTPUTS; ``to_row`` of a case result gives them all).
DATASET_OUTPUTS: tuple[str, ...] = (
    "x",
    "y",
    "eccentricity_ratio",
    "attitude_angle_deg",
    "sommerfeld",
    "fx",
    "fy",
    *COEFFICIENTS,
    *(f"{n}_bar" for n in COEFFICIENTS),
    "min_film",
    "max_pressure",
    "friction_torque",
    "power_loss",
    "side_flow",
    "whirl_ratio",
    "critical_mass",
    "kxx_minus_kxy",
    "iterations",
    "pressure_solves",
    "factorizations",
    "residual",
)


def unit(name: str) -> str:
    """SI unit of an input or output name ("" for a pure number)."""
    if name in INPUTS:
        return INPUTS[name].unit
    return OUTPUTS[name].unit


def label(name: str) -> str:
    """Figure label of an input or output in engineering units (falls back to the name)."""
    if name in INPUTS:
        return INPUTS[name].label
    if name in OUTPUTS:
        return OUTPUTS[name].label
    return name


def display(name: str) -> Display:
    """Display unit and scale of a name (its SI unit, scale 1, when none is set)."""
    q = INPUTS.get(name) or OUTPUTS.get(name)
    if q is None:
        return Display("")
    return q.display or Display(q.unit)
