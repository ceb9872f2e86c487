"""Results of a sweep: equilibrium, K, C and stability against one swept parameter, one row per value.

Column names and units come from :mod:`hydrobearing.names`; :meth:`SweepTable.to_csv` writes them.
"""

from __future__ import annotations

import csv
import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InvalidParameterError
from ..names import DAMPING, STIFFNESS

#: Names of the eight coefficients in [[xx, xy], [yx, yy]] order, as columns and in the ROSS layout.
STIFFNESS_NAMES = STIFFNESS
DAMPING_NAMES = DAMPING

#: Scalar columns of a sweep table, in CSV order (the eight coefficients and their dimensionless forms follow).
SCALAR_COLUMNS = (
    "speed",
    "x",
    "y",
    "eccentricity_ratio",
    "attitude_angle_deg",
    "sommerfeld",
    "force_radial",
    "force_tangential",
    "min_film",
    "max_pressure",
    "whirl_ratio",
    "critical_mass",
    "kxx_minus_kxy",
    "kyy_minus_kyx",
    "stable",
    "converged",
    "pressure_solves",
    "factorizations",
)


@dataclass(frozen=True, eq=False)
class SweepTable:
    """Results of a sweep over one parameter (usually the speed), one row per value.

    ``columns`` maps a name to a (n,) array: the :data:`SCALAR_COLUMNS`, the eight coefficients ``kxx`` …
    ``cyy`` (N/m, N·s/m) and their dimensionless forms ``kxx_bar`` … ``cyy_bar`` (K̄ = K F / W,
    C̄ = C F ω / W). ``message`` holds, per row, why a point failed ("" where it solved; failed rows are NaN).
    ``load`` (N) and ``rotor_mass`` (kg per bearing, W / g unless given) apply to every row.
    """

    columns: dict[str, np.ndarray]
    message: tuple[str, ...]
    load: float
    clearance: float
    rotor_mass: float
    name: str = ""

    def __getitem__(self, key: str) -> np.ndarray:
        return self.columns[key]

    def __len__(self) -> int:
        return len(self.message)

    @property
    def stiffness(self) -> np.ndarray:
        """(n, 2, 2) N/m."""
        return np.stack([self.columns[k] for k in STIFFNESS_NAMES], axis=-1).reshape(-1, 2, 2)

    @property
    def damping(self) -> np.ndarray:
        """(n, 2, 2) N·s/m."""
        return np.stack([self.columns[k] for k in DAMPING_NAMES], axis=-1).reshape(-1, 2, 2)

    def with_column(self, name: str, values: Sequence[float] | np.ndarray) -> SweepTable:
        """A copy with one more column (placed first, e.g. the swept parameter), shape (n,)."""
        values = np.asarray(values)
        if values.shape != (len(self),):
            raise InvalidParameterError(f"{name} must have shape ({len(self)},); got {values.shape}")
        return dataclasses.replace(self, columns={name: values, **self.columns})

    def to_csv(self, path: str | Path) -> Path:
        """Write the table (one header line, one row per point, a last ``message`` column); returns the path."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        names = list(self.columns)
        with path.open("w", newline="") as fh:
            writer = csv.writer(fh)
            writer.writerow([*names, "message"])
            for i in range(len(self)):
                writer.writerow([csv_cell(self.columns[k][i]) for k in names] + [self.message[i]])
        return path


def csv_cell(v: Any) -> str:
    """One CSV cell: booleans as true/false, integers as such, floats by repr (round-trips)."""
    if isinstance(v, (bool, np.bool_)):
        return str(bool(v)).lower()
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    return repr(float(v))
