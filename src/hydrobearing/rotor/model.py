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
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.linalg as la

from .._checks import readonly
from ..errors import HydrobearingError
from .bearings import CoefficientTable
from .spec import RotorSpec

#: Lateral dofs of a ROSS 2.x node (x, y, z, α, β, θ): x, y, α, β.
LATERAL_DOFS = (0, 1, 3, 4)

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


@dataclass(frozen=True, eq=False)
class RotorMatrices:
    """ROSS's matrices of the rotor *without* its bearings, on the lateral dofs (x, y, α, β per node).

    Built once per rotor by :func:`rotor_matrices`. ROSS forms a rotor's matrices as these plus each
    bearing's 2×2 K(Ω) and C(Ω) at its node's x, y (``Rotor.K``, ``Rotor.C``), and its state matrix as
    ``[[0, I], [−M⁻¹K, −M⁻¹(C + Ω G)]]`` (``Rotor.A``); :meth:`with_bearings` does the same sums on these
    matrices, so a stochastic study builds ROSS's shaft and disks once instead of once per sample (a
    ``ross.Rotor`` build cost 0.2 s of the rig's 0.9 s per rotor). The bearing elements stay ROSS's own,
    so their interpolation between the coefficient speeds is ROSS's. The axial and torsional dofs of ROSS
    2.x elements are uncoupled from the lateral ones in every element matrix (checked when built), so the
    lateral eigenproblem holds exactly the lateral modes, and its size is 2/3 of ROSS's (tested against
    ``Rotor.A``).

    mass_inverse : 1/kg (and 1/(kg m²)); stiffness : N/m; damping : N s/m; gyroscopic : kg m² (× Ω)
    bearing_dofs : the (x, y) rows of each bearing, in [[bearings]] order
    """

    mass_inverse: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray
    gyroscopic: np.ndarray
    bearing_dofs: tuple[tuple[int, int], ...]
    nodes: tuple[int, ...]

    @property
    def ndof(self) -> int:
        return self.stiffness.shape[0]

    def with_bearings(self, spec: RotorSpec, tables: Sequence[CoefficientTable]) -> LateralRotor:
        """The rotor with one coefficient table per bearing (ROSS ``BearingElement``s)."""
        elements = tuple(
            bearing_element(b.node, t, f"bearing{k}")
            for k, (b, t) in enumerate(zip(spec.bearings, tables, strict=True))
        )
        return LateralRotor(self, elements)


@dataclass(frozen=True, eq=False)
class LateralRotor:
    """A rotor for :func:`~hydrobearing.rotor.modal.modes_at`: ``A(speed)``, ``ndof``, ``number_dof`` as
    a ``ross.Rotor`` has them, on the lateral dofs of :class:`RotorMatrices`."""

    matrices: RotorMatrices
    bearings: tuple[Any, ...]
    number_dof: int = len(LATERAL_DOFS)

    @property
    def ndof(self) -> int:
        return self.matrices.ndof

    def A(self, speed: float = 0.0) -> np.ndarray:
        """State matrix at ``speed`` (rad/s), as ``ross.Rotor.A`` forms it."""
        m = self.matrices
        k = m.stiffness.copy()
        c = m.damping + speed * m.gyroscopic
        for element, dofs in zip(self.bearings, m.bearing_dofs, strict=True):
            rows = np.ix_(dofs, dofs)
            k[rows] += _lateral_block(element, "k", speed)
            c[rows] += _lateral_block(element, "c", speed)
        n = m.ndof
        a = np.zeros((2 * n, 2 * n))
        a[:n, n:] = np.eye(n)
        a[n:, :n] = -m.mass_inverse @ k
        a[n:, n:] = -m.mass_inverse @ c
        return a


def _lateral_block(element: Any, kind: str, speed: float) -> np.ndarray:
    """[[·xx, ·xy], [·yx, ·yy]] of a ``ross.BearingElement`` at ``speed``, from the interpolants its ``K``
    and ``C`` read (calling them directly skips their unit-checking wrapper: 1 ms a call, a fifth of a
    rig rotor's modal analysis per speed)."""
    f = [getattr(element, f"{kind}{ij}_interpolated") for ij in ("xx", "xy", "yx", "yy")]
    return np.array([[f[0](speed), f[1](speed)], [f[2](speed), f[3](speed)]], dtype=float)


def rotor_matrices(spec: RotorSpec) -> RotorMatrices:
    """ROSS's mass, stiffness, damping and gyroscopic matrices of ``spec`` without bearings, lateral dofs.

    Raises
    ------
    HydrobearingError
        ROSS couples lateral and axial/torsional dofs in some element (then this reduction does not hold).
    """
    from .bearings import fixed_coefficients

    zero = fixed_coefficients(np.zeros((2, 2)), np.zeros((2, 2)), np.asarray(spec.analysis.speeds[:2]))
    rotor = build_rotor(spec, [zero] * len(spec.bearings))
    nd = rotor.number_dof
    lateral = np.array([i for i in range(rotor.ndof) if i % nd in LATERAL_DOFS]) if nd == 6 else np.arange(rotor.ndof)
    other = np.setdiff1d(np.arange(rotor.ndof), lateral)
    full = {"mass": rotor.M(0.0), "stiffness": rotor.K(0.0), "damping": rotor.C(0.0), "gyroscopic": rotor.G()}
    for name, matrix in full.items():
        if other.size and np.abs(matrix[np.ix_(lateral, other)]).max() > 0.0:
            raise HydrobearingError(f"ROSS couples lateral and axial/torsional dofs in the {name} matrix")
    lat = {name: matrix[np.ix_(lateral, lateral)] for name, matrix in full.items()}
    position = {int(g): i for i, g in enumerate(lateral)}
    # ROSS may reorder its bearing elements: find each [[bearings]] entry by the tag build_rotor gave it.
    by_tag = {e.tag: e for e in rotor.bearing_elements}
    elements = [by_tag[f"bearing{k}"] for k in range(len(spec.bearings))]
    dofs = tuple((position[e.dof_global_index[f"x_{e.n}"]], position[e.dof_global_index[f"y_{e.n}"]]) for e in elements)
    return RotorMatrices(
        mass_inverse=readonly(la.inv(lat["mass"])),
        stiffness=readonly(lat["stiffness"]),
        damping=readonly(lat["damping"]),
        gyroscopic=readonly(lat["gyroscopic"]),
        bearing_dofs=dofs,
        nodes=tuple(int(e.n) for e in elements),
    )
