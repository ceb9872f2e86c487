"""Design charts: ε, φ, K̄, C̄, h_min/F and the friction and flow groups against the Sommerfeld number.

The charts a bearing engineer reaches for (Raimondi & Boyd, Someya) tabulate a bearing of fixed shape —
L/D, preload, wear, grooves — against S = μ ω L R_o³ / (π W F²) (docs/conventions.md, "Dimensionless
groups"). :func:`design_chart` produces them for any case file by holding the geometry, the oil and the
speed and sweeping the load: each S gives W = μ ω L R_o³ / (π S F²), and the equilibrium, K and C are
solved there. Small S is a heavy load (ε → 1), large S a light one (ε → 0).

Groups, with R = R_o the bore radius of S, F the clearance, W the load, ω the speed, L the length:
K̄ = K F / W, C̄ = C F ω / W, h_min / F, the friction group (R/F) f with f = T / (W R) (so T / (W F)), and
the flow group Q / (R F ω L) with Q the side flow. With the curved film these depend weakly (O(F/R)) on
the size as well as on S; the chart is exact for the case's own size.
"""

from __future__ import annotations

import csv
import dataclasses
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .._checks import check_positive
from ..case import Case, load_case, run_case
from ..errors import HydrobearingError, InvalidParameterError

__all__ = [
    "CHART_COLUMNS",
    "ChartTable",
    "design_chart",
    "load_for_sommerfeld",
    "parse_sommerfeld_range",
]

#: Columns of a chart table, in CSV order: S and the load it stands for, the dimensionless groups, then the
#: dimensional values at the case's size (m, N/m, N·s/m, N·m, m³/s) for whoever needs them.
CHART_COLUMNS = (
    "sommerfeld",
    "load",
    "eccentricity_ratio",
    "attitude_angle_deg",
    "kxx_bar",
    "kxy_bar",
    "kyx_bar",
    "kyy_bar",
    "cxx_bar",
    "cxy_bar",
    "cyx_bar",
    "cyy_bar",
    "min_film_bar",
    "friction_group",
    "flow_group",
    "kxx",
    "kxy",
    "kyx",
    "kyy",
    "cxx",
    "cxy",
    "cyx",
    "cyy",
    "min_film",
    "friction_torque",
    "side_flow",
)
_K = ("kxx", "kxy", "kyx", "kyy")
_C = ("cxx", "cxy", "cyx", "cyy")


@dataclass(frozen=True, eq=False)
class ChartTable:
    """A design chart, one row per Sommerfeld number.

    ``columns`` maps each of :data:`CHART_COLUMNS` to a (n,) array (NaN where a point failed);
    ``message`` says per row why a point failed ("" where it solved). ``speed`` (rad/s), ``clearance``
    (m), ``radius`` (R_o, m), ``length`` (m) and ``viscosity`` (Pa·s) are the case's, held for every row;
    ``source`` says where the values come from ("solver", or the surrogate's description).
    """

    columns: dict[str, np.ndarray]
    message: tuple[str, ...]
    name: str
    speed: float
    clearance: float
    radius: float
    length: float
    viscosity: float
    source: str = "solver"

    def __getitem__(self, key: str) -> np.ndarray:
        return self.columns[key]

    def __len__(self) -> int:
        return len(self.message)

    @property
    def length_to_diameter(self) -> float:
        """L / D with D = 2 R_o."""
        return self.length / (2.0 * self.radius)

    def to_csv(self, path: str | Path) -> Path:
        """One header line, one row per S, a last ``message`` column; returns the path."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        names = list(self.columns)
        with path.open("w", newline="") as fh:
            writer = csv.writer(fh)
            writer.writerow([*names, "message"])
            for i in range(len(self)):
                writer.writerow([repr(float(self.columns[k][i])) for k in names] + [self.message[i]])
        return path


def parse_sommerfeld_range(text: str) -> np.ndarray:
    """``"START:STOP:COUNT"`` → COUNT Sommerfeld numbers spaced evenly in log S from START to STOP.

    Charts against S are read on a log axis, so the points are spaced evenly there.
    """
    parts = text.split(":")
    if len(parts) != 3:
        raise InvalidParameterError(f"--sommerfeld must be START:STOP:COUNT, e.g. 0.01:10:40; got {text!r}")
    try:
        start, stop, count = float(parts[0]), float(parts[1]), int(parts[2])
    except ValueError:
        raise InvalidParameterError(
            f"--sommerfeld must be START:STOP:COUNT with numbers START, STOP > 0 and an integer COUNT ≥ 2; got {text!r}"
        ) from None
    if not (math.isfinite(start) and math.isfinite(stop) and 0.0 < start < stop):
        raise InvalidParameterError(f"--sommerfeld needs 0 < START < STOP (dimensionless); got {text!r}")
    if count < 2:
        raise InvalidParameterError(f"--sommerfeld COUNT must be ≥ 2; got {count}")
    return np.geomspace(start, stop, count)


def load_for_sommerfeld(case: Case, sommerfeld: float) -> float:
    """The load W (N) at which ``case`` runs at Sommerfeld number S: W = μ ω L R_o³ / (π S F²)."""
    s = check_positive("sommerfeld", sommerfeld)
    b = case.bearing
    return case.fluid.viscosity * case.speed * b.length * b.stator_radius**3 / (math.pi * s * b.clearance**2)


def _row(case: Case, result: Mapping[str, Any]) -> dict[str, float]:
    b, w, omega = case.bearing, case.load, case.speed
    f, r = b.clearance, b.stator_radius
    k = np.asarray(result["stiffness"], float).ravel()
    c = np.asarray(result["damping"], float).ravel()
    row = {
        "sommerfeld": float(result["sommerfeld"]),
        "load": float(w),
        "eccentricity_ratio": float(result["eccentricity_ratio"]),
        "attitude_angle_deg": float(result["attitude_angle_deg"]),
        "min_film_bar": float(result["min_film"]) / f,
        "friction_group": float(result["friction_torque"]) / (w * f),
        "flow_group": float(result["side_flow"]) / (r * f * omega * b.length),
        "min_film": float(result["min_film"]),
        "friction_torque": float(result["friction_torque"]),
        "side_flow": float(result["side_flow"]),
    }
    row.update(zip(_K, k.tolist(), strict=True))
    row.update(zip(_C, c.tolist(), strict=True))
    row.update({f"{n}_bar": v * f / w for n, v in zip(_K, k, strict=True)})
    row.update({f"{n}_bar": v * f * omega / w for n, v in zip(_C, c, strict=True)})
    return row


def design_chart(
    case: Case | str | Path | Mapping[str, Any],
    sommerfeld: Sequence[float] | np.ndarray,
    *,
    progress: Callable[[int, int, float], None] | None = None,
) -> ChartTable:
    """Solve ``case`` at each Sommerfeld number by changing only its load; returns the chart table.

    Parameters
    ----------
    case : a :class:`~hydrobearing.case.Case`, a TOML path or a dict with ``[operation] load`` (the load
        itself is replaced; its angle, the geometry, oil, speed, grid and model are kept).
    sommerfeld : (n,) dimensionless, > 0.
    progress : called as ``progress(done, total, sommerfeld)`` after each point (for a progress display).

    Returns
    -------
    ChartTable
        A point the film cannot carry, or whose equilibrium does not converge, is a NaN row with the reason
        in ``message``; nothing is raised for it.
    """
    base = case if isinstance(case, Case) else load_case(case)
    if base.load is None:
        raise InvalidParameterError("case must give [operation] load for a design chart (the load is swept)")
    values = np.atleast_1d(np.asarray(sommerfeld, float))
    if values.size == 0:
        raise InvalidParameterError("sommerfeld must hold at least one value; got none")
    rows, messages = [], []
    for i, s in enumerate(values):
        point = dataclasses.replace(base, load=load_for_sommerfeld(base, float(s)))
        try:
            result = run_case(point)
            if not result["converged"]:
                raise HydrobearingError(f"equilibrium did not converge: {result['message']}")
            rows.append(_row(point, result))
            messages.append("")
        except HydrobearingError as exc:
            # A heavy-load point the film cannot carry must not lose the rest of the chart.
            rows.append({"sommerfeld": float(s), "load": float(point.load)})
            messages.append(str(exc))
        if progress is not None:
            progress(i + 1, values.size, float(s))
    columns = {k: np.array([r.get(k, math.nan) for r in rows], dtype=float) for k in CHART_COLUMNS}
    b = base.bearing
    return ChartTable(
        columns,
        tuple(messages),
        base.name,
        float(base.speed),
        float(b.clearance),
        float(b.stator_radius),
        float(b.length),
        float(base.fluid.viscosity),
    )
