"""The uniform (θ, z) finite-difference grid.

θ has ``n_theta`` nodes θ_j = j Δθ, j = 0 … n_theta − 1, Δθ = 2π / n_theta, periodic. z has ``n_z`` nodes
z_i = i Δz, i = 0 … n_z − 1, Δz = L / (n_z − 1), the two end planes included (they carry p_in and p_out).
Arrays on the grid have shape (n_theta, n_z).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .._checks import check_int, check_positive

#: Coarsest grid accepted. Below 16 angular nodes the film of a loaded bearing (converging wedge over a
#: quarter turn) is described by a handful of points and forces are off by tens of percent.
MIN_N_THETA = 16
#: At least 3 interior planes between the two ends.
MIN_N_Z = 5


@dataclass(frozen=True)
class Grid:
    """Uniform grid with ``n_theta`` angular and ``n_z`` axial nodes over a bearing of ``length`` L (m)."""

    n_theta: int
    n_z: int
    length: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "n_theta", check_int("n_theta", self.n_theta, MIN_N_THETA))
        object.__setattr__(self, "n_z", check_int("n_z", self.n_z, MIN_N_Z))
        object.__setattr__(self, "length", check_positive("length", self.length, unit="m"))

    @property
    def shape(self) -> tuple[int, int]:
        return (self.n_theta, self.n_z)

    @property
    def size(self) -> int:
        return self.n_theta * self.n_z

    @property
    def dtheta(self) -> float:
        """Angular spacing Δθ, rad."""
        return 2.0 * math.pi / self.n_theta

    @property
    def dz(self) -> float:
        """Axial spacing Δz, m."""
        return self.length / (self.n_z - 1)

    @cached_property
    def theta(self) -> np.ndarray:
        """Node angles, (n_theta,), rad."""
        return _ro(np.arange(self.n_theta) * self.dtheta)

    @cached_property
    def z(self) -> np.ndarray:
        """Node axial positions, (n_z,), m."""
        return _ro(np.linspace(0.0, self.length, self.n_z))

    @cached_property
    def theta_half(self) -> np.ndarray:
        """Angles of the θ-faces θ_{j+½}, (n_theta,), rad (face j lies between nodes j and j+1)."""
        return _ro((np.arange(self.n_theta) + 0.5) * self.dtheta)

    @cached_property
    def z_half(self) -> np.ndarray:
        """Axial positions of the z-faces z_{i+½}, (n_z − 1,), m."""
        return _ro((np.arange(self.n_z - 1) + 0.5) * self.dz)

    @cached_property
    def theta_trig(self) -> np.ndarray:
        """(cos θ, sin θ) at the nodes, (2, n_theta, 1): the weights of the force components."""
        return _ro(np.stack([np.cos(self.theta), np.sin(self.theta)])[:, :, None])

    @cached_property
    def z_weights(self) -> np.ndarray:
        """Trapezoid weights in z, (n_z,), m."""
        w = np.full(self.n_z, self.dz)
        w[[0, -1]] *= 0.5
        return _ro(w)

    def integrate(self, field: np.ndarray) -> np.ndarray:
        """∫∫ field dθ dz over the grid (periodic rectangle rule in θ, trapezoid in z); sums the last two axes."""
        return np.tensordot(np.asarray(field), self.z_weights, axes=([-1], [0])).sum(axis=-1) * self.dtheta


def previous_plane(a: np.ndarray) -> np.ndarray:
    """a at node j − 1 along θ (periodic; the second-to-last axis): np.roll(a, 1, axis=-2) without its overhead."""
    return np.concatenate((a[..., -1:, :], a[..., :-1, :]), axis=-2)


def _ro(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a
