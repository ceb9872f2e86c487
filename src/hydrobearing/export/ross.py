"""A speed sweep in the layout of ROSS's ``BearingElement`` (ross-rotordynamics).

``BearingElement(n, kxx=…, kxy=…, kyx=…, kyy=…, cxx=…, cxy=…, cyx=…, cyy=…, frequency=…)`` takes the eight
coefficients as arrays over ``frequency`` (rad/s) and interpolates between them. ROSS uses the same sign
convention as this project (the bearing force on the rotor is −K q − C q̇), so the arrays are copied as they
are, in SI (N/m, N·s/m). Rows of the sweep that did not solve (NaN) are left out: ROSS's interpolation
cannot take them. Usage::

    import json, ross
    data = json.load(open("sweep_ross.json"))
    bearing = ross.BearingElement(n=0, **{k: data[k] for k in ("frequency", "kxx", "kxy", "kyx", "kyy",
                                                                 "cxx", "cxy", "cyx", "cyy")})
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..dynamics.sweep_table import DAMPING_NAMES, STIFFNESS_NAMES, SweepTable
from ..errors import InvalidParameterError

#: Keys of the exported JSON, in order: the frequencies, then the eight coefficient arrays.
ROSS_KEYS = ("frequency", *STIFFNESS_NAMES, *DAMPING_NAMES)


def ross_bearing_dict(table: SweepTable) -> dict:
    """{"frequency": [...] rad/s, "kxx": [...] N/m, …, "cyy": [...] N·s/m} plus ``"units"`` and ``"name"``.

    Raises InvalidParameterError if no row of the sweep solved.
    """
    arrays = {"frequency": table["speed"], **{k: table[k] for k in ROSS_KEYS[1:]}}
    ok = np.asarray(table["converged"], bool) & np.all(np.isfinite(np.stack(list(arrays.values()))), axis=0)
    if not ok.any():
        raise InvalidParameterError("sweep must have at least one solved point to export; got none")
    # The rotor speed is the frequency: without fluid inertia the film coefficients depend on the speed only.
    d: dict = {k: [float(v) for v in np.asarray(a)[ok]] for k, a in arrays.items()}
    d["units"] = {"frequency": "rad/s", "stiffness": "N/m", "damping": "N*s/m"}
    d["name"] = table.name
    return d


def write_ross_json(table: SweepTable, path: str | Path) -> Path:
    """Write :func:`ross_bearing_dict` as JSON to ``path``; returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(ross_bearing_dict(table), indent=1) + "\n")
    return path
