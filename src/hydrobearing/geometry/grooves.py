"""Axial supply grooves: angular bands of the bore held at a supply pressure (prescribed-pressure regions)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .._checks import check_finite, check_range
from ..errors import InvalidParameterError


@dataclass(frozen=True)
class Groove:
    """An axial groove centred at ``angle`` (rad, CCW from +x), ``width`` wide (rad), fed at ``pressure`` (Pa).

    It spans the central ``axial_fraction`` of the length (1: all of it between the end planes, which keep
    p_in / p_out). A groove fed above the end pressures that runs into the end planes makes the pressure jump
    at the corners, where the axial flow is singular: its side flow grows without bound as the grid is
    refined (log-like, measured) — real grooves stop short of the ends, so use axial_fraction < 1 there.
    """

    angle: float
    width: float
    pressure: float = 0.0
    axial_fraction: float = 1.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "angle", check_finite("groove.angle", self.angle))
        object.__setattr__(
            self, "width", check_range("groove.width", self.width, 0.0, math.pi, unit="rad", closed="neither")
        )
        object.__setattr__(self, "pressure", check_finite("groove.pressure", self.pressure))
        object.__setattr__(
            self,
            "axial_fraction",
            check_range("groove.axial_fraction", self.axial_fraction, 0.0, 1.0, closed="right"),
        )

    def covers_axially(self, z: np.ndarray, length: float) -> np.ndarray:
        """Boolean mask of the axial positions ``z`` (m) inside the groove."""
        half = 0.5 * self.axial_fraction * length
        return np.abs(np.asarray(z, float) - 0.5 * length) <= half + 1e-12 * length

    def covers(self, theta: np.ndarray) -> np.ndarray:
        """Boolean mask of the angles ``theta`` (rad) inside the groove."""
        d = np.angle(np.exp(1j * (np.asarray(theta, float) - self.angle)))  # wrapped to (-π, π]
        return np.abs(d) <= 0.5 * self.width + 1e-12


#: A node closer to a groove edge than this fraction of the grid spacing is taken as inside the groove. The
#: edge then moves by at most this fraction of a spacing (an error far below the O(Δθ²) discretization error
#: at any grid accepted), and the edge coupling 1/s of the ghost-point stencil stays below 1/EDGE_SNAP, so
#: the matrix stays well conditioned.
EDGE_SNAP = 1e-3


@dataclass(frozen=True, eq=False)
class GrooveCoverage:
    """Where the grooves hold the pressure on a grid, and where their edges lie between the nodes.

    mask : (n_theta, n_z) bool — nodes held at a groove's pressure; pressure : (n_theta, n_z) Pa (0 elsewhere)
    theta_edge : (n_theta, n_z) — on the θ-segment from node (j, i) to (j + 1, i), the position of a groove edge
        as a fraction t in (0, 1) of Δθ from node j; NaN where no edge crosses the segment
    z_edge : (n_theta, n_z − 1) — likewise on the z-segment from (j, i) to (j, i + 1), a fraction of Δz

    An edge segment joins a groove node to a free node. The discrete equation of the free node couples to the
    groove pressure at the edge's true position (a ghost-point Dirichlet condition, :mod:`hydrobearing.
    reynolds.assembly`), and the force quadrature integrates the piecewise-linear field through the edge
    point (:mod:`hydrobearing.reynolds.quadrature`): so the groove's effective width no longer jumps with the
    grid, and the coefficients converge at second order instead of oscillating with the edge's place in a cell.
    """

    mask: np.ndarray
    pressure: np.ndarray
    theta_edge: np.ndarray
    z_edge: np.ndarray


def groove_coverage(grooves: Sequence[Groove], theta: np.ndarray, z: np.ndarray, length: float) -> GrooveCoverage:
    """The :class:`GrooveCoverage` of ``grooves`` on the uniform periodic θ nodes ``theta`` (rad) and the axial
    nodes ``z`` (m, both end planes included).

    Raises when a groove is narrower than the grid spacing (it would hold no node, and its two edges would
    fall in one cell), when it covers no interior plane, or when grooves overlap.
    """
    theta = np.asarray(theta, float)
    z = np.asarray(z, float)
    n_t, n_z = theta.size, z.size
    spacing = 2 * math.pi / n_t
    dz = float(z[1] - z[0])
    mask = np.zeros((n_t, n_z), bool)
    value = np.zeros((n_t, n_z))
    theta_edge = np.full((n_t, n_z), np.nan)
    z_edge = np.full((n_t, n_z - 1), np.nan)
    for k, g in enumerate(grooves):
        if g.width < spacing * (1 - 1e-9):
            raise InvalidParameterError(
                f"groove {k} width must be at least the grid spacing {spacing:.4g} rad "
                f"({math.degrees(spacing):.3g} deg); got {g.width!r} rad — refine n_theta or widen the groove"
            )
        # Signed offsets from the groove, in spacings: inside where |offset| <= half-width (+ the snap).
        d_theta = np.angle(np.exp(1j * (theta - g.angle))) / spacing  # wrapped to (-π, π]
        half_theta = 0.5 * g.width / spacing
        in_theta = np.abs(d_theta) <= half_theta + EDGE_SNAP
        d_z = (z - 0.5 * length) / dz
        half_z = 0.5 * g.axial_fraction * length / dz
        in_z = np.abs(d_z) <= half_z + EDGE_SNAP
        in_z[[0, -1]] = False  # the end planes keep p_in / p_out
        if not in_z.any():
            raise InvalidParameterError(
                f"groove {k} axial_fraction must cover at least one interior plane; got {g.axial_fraction!r}"
            )
        m = in_theta[:, None] & in_z[None, :]
        if (mask & m).any():
            raise InvalidParameterError(f"grooves must not overlap; groove {k} overlaps an earlier one")
        mask |= m
        value[m] = g.pressure
        # θ-segments j -> j+1 with exactly one end in the groove; the edge is half_theta from the centre.
        # The clips only absorb the snap: the free end of a segment stays at least EDGE_SNAP from the edge.
        east = np.roll(in_theta, -1)
        enter = ~in_theta & east  # the lower edge (offset -half_theta) lies between node j and j+1
        leave = in_theta & ~east  # the upper edge (offset +half_theta) lies between node j and j+1
        t = np.full(n_t, np.nan)
        t[enter] = np.clip(-half_theta - d_theta[enter], EDGE_SNAP, 1.0)
        t[leave] = np.clip(half_theta - d_theta[leave], 0.0, 1.0 - EDGE_SNAP)
        rows = np.flatnonzero(enter | leave)
        theta_edge[np.ix_(rows, np.flatnonzero(in_z))] = t[rows, None]
        # z-segments i -> i+1, interior only (a segment to an end plane joins two prescribed nodes or none).
        north = in_z[1:]
        south = in_z[:-1]
        enter_z = ~south & north
        leave_z = south & ~north
        enter_z[0] = leave_z[-1] = False
        tz = np.full(n_z - 1, np.nan)
        tz[enter_z] = np.clip(-half_z - d_z[:-1][enter_z], EDGE_SNAP, 1.0)
        tz[leave_z] = np.clip(half_z - d_z[:-1][leave_z], 0.0, 1.0 - EDGE_SNAP)
        cols = np.flatnonzero(enter_z | leave_z)
        z_edge[np.ix_(np.flatnonzero(in_theta), cols)] = tz[None, cols]
    for a in (mask, value, theta_edge, z_edge):
        a.setflags(write=False)
    return GrooveCoverage(mask, value, theta_edge, z_edge)


def groove_pressure(
    grooves: Sequence[Groove], theta: np.ndarray, z: np.ndarray, length: float
) -> tuple[np.ndarray, np.ndarray]:
    """Mask (n_theta, n_z) of the grid nodes held by a groove and the pressure there (Pa, 0 elsewhere).

    See :func:`groove_coverage` (which also locates the edges) for what is refused.
    """
    cover = groove_coverage(grooves, theta, z, length)
    return cover.mask, cover.pressure
