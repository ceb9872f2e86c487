"""The rupture line within the cell, for the linearized problems of K and C (Reynolds cavitation).

The discrete obstacle problem puts its free boundary on the nodes: the first cavitated node K next to a film node
j holds p = p_cav. That is enough for the film force (its error is O(Δ²): p and ∂p/∂n both vanish at the true
boundary), but not for its derivative. A perturbation of the rotor moves p by δp, which vanishes at the true
rupture line and has a non-zero slope there, so holding δp = 0 at K instead is an O(Δθ) error in K and C that
jumps as the line crosses nodes (observed orders 0.06–1.2 on grooved bearings).

Where the true line lies inside the cell is read from the complementarity multiplier. At a cavitated node,
w_K = (A p − b)_K ≥ 0 is the part of the cell's source that no film flux balances; a fully cavitated cell has
w_K = w_full = p_cav (A 1)_K − b_K (every neighbour at p_cav). Their ratio φ = w_K / w_full is the cavitated
fraction of K's control volume, so along θ the line lies at x_K ± (½ − φ) Δθ, on j's side when φ > ½.
In one dimension, with a constant source, this is exact: the discrete solution is the continuous one for a
boundary moved onto the node plus a linear term, and φ = ½ + δ/Δθ for a boundary δ before the node (|δ| ≤ ½ Δθ
by the two inequalities of the problem). The multiplier locates the boundary where extrapolating the pressure
cannot: near a strong rupture the discrete field is nearly linear up to K.

From j the line is then s = 3/2 − φ spacings away (½ ≤ s ≤ 3/2), and the linearized problem holds δp = 0 there
by the linear ghost value δp_K = δp_j (s − 1)/s (the Dirichlet condition of Gibou, Fedkiw, Cheng & Kang,
J. Comput. Phys. 176, 2002, also used for the groove edges): row j's coupling to K moves to its diagonal,
g (1 − s)/s, so the matrix stays symmetric and positive definite. The force quadrature of δp follows it: on the
segment from j, δp is linear from δp_j to zero at s. Only the θ-segments are moved (the rupture line of a journal
bearing runs across them); a cavitated node with film on both θ sides is left on the node.

Measured on the grooved lemon bore at a fixed position (tests/test_grooves.py fits it): the observed order of K
and C rises from 0.06–1.99 to 1.83–2.18 on three grid sequences. The Newton step of the equilibrium keeps the
node-based linearization: that is the exact derivative of the discrete force, which its convergence needs.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .factor import factorize, principal_submatrix, subset_band_factor


@dataclass(frozen=True, eq=False)
class RuptureSegments:
    """The θ-segments from a film node j to a cavitated node K = j ± 1, with the rupture line inside them.

    j, i : (m,) grid indices (θ, z) of the film node; step : (m,) +1 where K = j + 1, −1 where K = j − 1;
    fraction : (m,) s, the distance from j to the line in θ-spacings (½ … 3/2); conductance : (m,) g, the
    (positive) coupling between j and K in the operator.
    """

    j: np.ndarray
    i: np.ndarray
    step: np.ndarray
    fraction: np.ndarray
    conductance: np.ndarray

    @property
    def size(self) -> int:
        return int(self.j.size)


def rupture_segments(solution) -> RuptureSegments:
    """The rupture segments of a Reynolds-cavitation ``solution`` (a
    :class:`~hydrobearing.reynolds.pressure.PressureSolution`), located from its complementarity multiplier."""
    op = solution.operator
    shape = op.grid.shape
    n_t = shape[0]
    unknown = (op.free >= 0).reshape(shape)
    film = np.zeros(shape, bool)
    film[unknown] = solution.active
    cavitated = unknown & ~film
    p_cav = solution.options.p_cav
    b = op.rhs(solution.velocity)
    w = np.zeros(shape)
    full = np.zeros(shape)
    w[unknown] = op.matrix @ np.asarray(solution.raw_pressure)[unknown] - b
    full[unknown] = p_cav * (op.matrix @ np.ones(op.n_free)) - b
    # Cavitated fraction of each cell; only meaningful where the cell has a source to cavitate (w_full > 0).
    phi = np.divide(w, full, out=np.full(shape, np.nan), where=cavitated & (full > 0.0))
    parts = []
    for step in (1, -1):
        k_cav = np.roll(cavitated, -step, axis=0)  # the node j + step is cavitated
        k_phi = np.roll(phi, -step, axis=0)
        beyond = np.roll(film, -2 * step, axis=0)  # film on K's far side too: the deficit is shared, skip
        j, i = np.nonzero(film & k_cav & ~beyond & np.isfinite(k_phi))
        if j.size:
            s = np.clip(1.5 - k_phi[j, i], 0.5, 1.5)
            east = j if step == 1 else (j - 1) % n_t  # the face between j and K is east of min(j, K)
            g = op.theta_conductance[east, i]
            parts.append((j, i, np.full(j.size, step), s, g))
    if not parts:
        empty = np.zeros(0)
        return RuptureSegments(empty.astype(int), empty.astype(int), empty.astype(int), empty, empty)
    return RuptureSegments(*(np.concatenate(a) for a in zip(*parts, strict=True)))


def subcell_factor(solution, segments: RuptureSegments):
    """Factor of the film matrix with the rupture line moved into the cells (``solution.active`` numbering): one
    factorization (:func:`~hydrobearing.reynolds.factor.factorize`)."""
    op = solution.operator
    active = np.asarray(solution.active)
    position = np.cumsum(active) - 1  # unknown index → row of the film sub-matrix
    unknown_of = op.free.reshape(op.grid.shape)[segments.j, segments.i]
    s = segments.fraction
    extra = np.bincount(position[unknown_of], weights=segments.conductance * (1.0 - s) / s, minlength=int(active.sum()))
    direct = subset_band_factor(op.matrix, active, extra)
    if direct is not None:
        return direct
    matrix = principal_submatrix(op.matrix, active)  # a new CSC matrix: its data may change
    # The diagonal in place (sorted indices, one entry per position): adding a sparse diagonal and converting
    # back would cost as much as a third of the factorization.
    columns = np.repeat(np.arange(matrix.shape[0]), np.diff(matrix.indptr))
    matrix.data[np.flatnonzero(matrix.indices == columns)] += extra
    return factorize(matrix)


def corrected_force_gradient(gradient: np.ndarray, grid, segments: RuptureSegments, rotor_radius: float) -> np.ndarray:
    """∂f/∂p (2, n_theta, n_z), N/Pa, of the linearized field with δp linear from j to zero at s on each rupture
    segment (instead of to zero at K): the weight of δp_j on that segment is ∫₀ˢ (1 − t/s) ℓ_c dt = s((3 − s) c_j
    + s c_K)/6 instead of (2 c_j + c_K)/6, ℓ_c the linear interpolant of (cos θ, sin θ)."""
    out = np.array(gradient, float)
    theta = grid.theta
    j, i, s = segments.j, segments.i, segments.fraction
    k = (j + segments.step) % grid.n_theta
    c_j = np.stack([np.cos(theta[j]), np.sin(theta[j])])
    c_k = np.stack([np.cos(theta[k]), np.sin(theta[k])])
    change = s * ((3.0 - s) * c_j + s * c_k) / 6.0 - (2.0 * c_j + c_k) / 6.0
    scale = -rotor_radius * grid.z_weights[i] * grid.dtheta
    np.add.at(out, (slice(None), j, i), change * scale)
    return out
