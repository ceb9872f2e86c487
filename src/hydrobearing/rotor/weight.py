"""Weight share: the static reactions of the shaft and disk masses on the bearings, gravity along −y.

The reactions come from ROSS's static analysis (``Rotor.run_static``), which replaces every bearing by a
rigid vertical support and solves the beam under its own weight (consistent mass matrix times g). With two
bearings the rotor is statically determinate and the shares are the lever rule (tested against hand
arithmetic); with more, they are the rigid-support reactions of the continuous beam.
"""

from __future__ import annotations

import warnings

import numpy as np
from scipy.linalg import LinAlgWarning

from .._checks import readonly
from ..dynamics.stability import GRAVITY
from .model import build_rotor, import_ross
from .spec import RotorSpec

#: ROSS's static analysis hard-codes g = 9.8065 m/s²; its reactions are rescaled to the project's g.
ROSS_GRAVITY = 9.8065


def rotor_mass(spec: RotorSpec) -> float:
    """Shaft plus disk mass, kg."""
    shaft = sum(spec.material.density * e.area * e.length for e in spec.elements)
    return shaft + sum(d.mass for d in spec.disks)


def weight_share(spec: RotorSpec) -> np.ndarray:
    """Upward reaction at each bearing (N, [[bearings]] order) carrying the rotor's weight on rigid supports.

    The shares add up to the rotor's weight m g. A negative share means the rotor lifts that support.
    """
    from .bearings import fixed_coefficients

    import_ross()
    dummy = fixed_coefficients(np.eye(2), np.zeros((2, 2)), np.asarray(spec.analysis.speeds[:2]))
    rotor = build_rotor(spec, [dummy] * len(spec.bearings))
    with warnings.catch_warnings():
        # ROSS's rigid supports are springs of 1e20 N/m: scipy flags the matrix as ill-conditioned, yet the
        # reactions match the lever rule to 1e-9 (tests/test_rotor_verification.py).
        warnings.simplefilter("ignore", LinAlgWarning)
        rotor.run_static()
    # ROSS 2.3 stores the support forces on the rotor (not on the results): along y, upward positive.
    forces = rotor.bearing_forces_nodal
    shares = [float(np.ravel(forces[f"node_{b.node}"])[0]) * GRAVITY / ROSS_GRAVITY for b in spec.bearings]
    return readonly(shares)
