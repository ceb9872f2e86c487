"""The rotor as a ROSS model: shaft elements, disks and bearings with speed-dependent coefficients.

ROSS (ross-rotordynamics, the ``rotor`` extra) is the rotor engine; this module only translates a
:class:`~hydrobearing.rotor.spec.RotorSpec` and one :class:`~hydrobearing.rotor.bearings.CoefficientTable`
per bearing into ``ross.ShaftElement`` (Timoshenko beams: shear and rotary inertia on, Cowper's shear
coefficient), ``ross.DiskElement`` and ``ross.BearingElement(frequency=speeds)``. ROSS uses this project's
sign convention (the bearing force on the rotor is −K q − C q̇, docs/conventions.md), so K and C pass as
they are, and its x, y are this project's x (horizontal) and y (up).
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import sys
import warnings
from collections.abc import Iterator, Sequence
from typing import Any

from ..errors import HydrobearingError
from .bearings import CoefficientTable
from .spec import RotorSpec

#: Name of the ROSS material built from [shaft] material (ROSS refuses spaces in names).
MATERIAL_NAME = "hydrobearing_shaft"


class RossMissingError(HydrobearingError, ImportError):
    """ross-rotordynamics (the ``rotor`` extra) is not installed."""


@contextlib.contextmanager
def _stdout_to_stderr() -> Iterator[None]:
    """Send file descriptor 1 to 2 for the block, C-level writes included.

    Importing ROSS imports ccp, whose REFPROP probe (CoolProp's C++ loader) prints a dozen lines on the
    process's stdout when the proprietary REFPROP library is absent: that would corrupt ``--json`` output.
    """
    sys.stdout.flush()
    try:
        saved = os.dup(1)
    except OSError:  # pragma: no cover - no stdout at all
        yield
        return
    libc = ctypes.CDLL(None)
    try:
        os.dup2(2, 1)
        yield
    finally:
        libc.fflush(None)  # C stdio buffers go to stderr too, before fd 1 is restored
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)


def import_ross() -> Any:
    """``import ross`` with an install hint when the optional extra is missing; its import noise goes to
    stderr (see :func:`_stdout_to_stderr`) and ccp's REFPROP warning is silenced."""
    if "ross" in sys.modules:
        return sys.modules["ross"]
    try:
        with _stdout_to_stderr(), warnings.catch_warnings():
            warnings.filterwarnings("ignore", message=".*REFPROP", category=UserWarning)
            import ross
    except ImportError as exc:  # pragma: no cover - depends on the optional extra
        raise RossMissingError("the rotor layer needs ross-rotordynamics: pip install 'hydrobearing[rotor]'") from exc
    return ross


def shaft_elements(spec: RotorSpec) -> list[Any]:
    """One ``ross.ShaftElement`` per [shaft] element, node k at its left end."""
    rs = import_ross()
    m = spec.material
    material = rs.Material(name=MATERIAL_NAME, rho=m.density, E=m.youngs_modulus, Poisson=m.poisson_ratio)
    return [
        rs.ShaftElement(L=e.length, idl=e.inner_diameter, odl=e.outer_diameter, material=material, n=k)
        for k, e in enumerate(spec.elements)
    ]


def disk_elements(spec: RotorSpec) -> list[Any]:
    """One ``ross.DiskElement`` per [[disks]] entry."""
    rs = import_ross()
    return [
        rs.DiskElement(n=d.node, m=d.mass, Id=d.diametral_inertia, Ip=d.polar_inertia, tag=f"disk{k}")
        for k, d in enumerate(spec.disks)
    ]


def bearing_element(node: int, table: CoefficientTable, tag: str) -> Any:
    """``ross.BearingElement`` at ``node`` with K, C over ``table.speeds`` (ROSS interpolates in between)."""
    rs = import_ross()
    arrays = {k: v.tolist() for k, v in table.arrays().items()}
    return rs.BearingElement(n=node, frequency=table.speeds.tolist(), tag=tag, **arrays)


def build_rotor(spec: RotorSpec, tables: Sequence[CoefficientTable]) -> Any:
    """The ``ross.Rotor`` of ``spec`` with one coefficient table per bearing (in [[bearings]] order)."""
    rs = import_ross()
    bearings = [
        bearing_element(b.node, t, f"bearing{k}") for k, (b, t) in enumerate(zip(spec.bearings, tables, strict=True))
    ]
    return rs.Rotor(shaft_elements(spec), disk_elements(spec), bearings)
