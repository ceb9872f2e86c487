"""The discrete Reynolds operator: 5-point stencil, periodic in θ, prescribed pressures at the ends and grooves.

The equation (docs/conventions.md) ∂θ(C1 ∂θp) + ∂z(C2 ∂zp) = ∂θC0 is written with k1 = −C1 > 0, k2 = −C2 > 0 as

    −[k1_{j+½}(p_{j+1} − p_j) − k1_{j−½}(p_j − p_{j−1})]/Δθ² − [k2_{i+½}(p_{i+1} − p_i) − k2_{i−½}(p_i − p_{i−1})]/Δz²
        = (C0_{j+½} − C0_{j−½})/Δθ,

with k1, k2 and C0 evaluated from the surfaces at the faces (half-points), which keeps second order and makes
the scheme a conservative finite volume: the face fluxes telescope, so the discrete flow balances exactly.
The matrix is symmetric with a positive diagonal and non-positive off-diagonals (an M-matrix), which the
Reynolds cavitation solve relies on. Rows exist only for the unknown nodes (not on an end plane, not in a
groove); couplings to prescribed nodes go to the right-hand side. Assembly is vectorized COO → CSC.

The squeeze term is linear in the rotor velocity, so the right-hand side is kept as parts:
b(v) = b_couette + b_fixed + v_x b_x + v_y b_y, and a velocity perturbation needs no new factorization.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from ..errors import ContactError
from ..geometry.bearing import Bearing
from ..geometry.rotor import RotorState, rotor_surface, rotor_surface_from_trig
from . import kernels
from .film import SERIES, reynolds_coefficients, reynolds_coefficients_and_derivative
from .grid import Grid, previous_plane
from .problem import FilmProblem


@dataclass(frozen=True, eq=False)
class FilmOperator:
    """The assembled linear system for one rotor position (arrays read-only).

    matrix : CSC, (n_free, n_free) — the operator on the unknown nodes
    free : (n_theta * n_z,) int — unknown index of each node, −1 where the pressure is prescribed
    fixed_pressure : (n_theta, n_z) Pa — prescribed pressures (end planes, grooves), 0 at unknown nodes
    rhs_couette, rhs_fixed, rhs_squeeze_x, rhs_squeeze_y : (n_free,) — right-hand-side parts; the squeeze parts
        are per unit velocity (s/m · Pa-equation units)
    film_thickness : (n_theta, n_z) m at the nodes; stator_surface, rotor_surface likewise
    theta_edge : (n_theta, n_z) or None — groove edges inside the θ-segments (see
        :class:`~hydrobearing.geometry.grooves.GrooveCoverage`), for the force quadrature; None without grooves
    face_derivatives : :func:`face_coefficient_derivatives` at this state (evaluated with the coefficients, for
        the linearized problems)
    theta_conductance : (n_theta, n_z) — the coupling g between nodes (j, i) and (j + 1, i) (the matrix holds −g
        where both are unknown), for the sub-cell rupture line (:mod:`hydrobearing.reynolds.rupture`)
    """

    grid: Grid
    matrix: sp.csc_matrix
    free: np.ndarray
    fixed_pressure: np.ndarray
    rhs_couette: np.ndarray
    rhs_fixed: np.ndarray
    rhs_squeeze_x: np.ndarray
    rhs_squeeze_y: np.ndarray
    film_thickness: np.ndarray
    stator_surface: np.ndarray
    rotor_surface: np.ndarray
    theta_edge: np.ndarray | None = None
    face_derivatives: FaceCoefficients | None = None
    theta_conductance: np.ndarray | None = None

    @property
    def n_free(self) -> int:
        return self.matrix.shape[0]

    @property
    def prescribed(self) -> np.ndarray:
        """(n_theta, n_z) bool: nodes whose pressure is prescribed (end planes, grooves)."""
        return (self.free < 0).reshape(self.grid.shape)

    def rhs(self, velocity: tuple[float, float] = (0.0, 0.0)) -> np.ndarray:
        """Right-hand side for a rotor-centre velocity (ẋ, ẏ), m/s."""
        vx, vy = velocity
        b = self.rhs_couette + self.rhs_fixed
        if vx:
            b = b + vx * self.rhs_squeeze_x
        if vy:
            b = b + vy * self.rhs_squeeze_y
        return b

    def residual(self, pressure: np.ndarray, velocity: tuple[float, float] = (0.0, 0.0)) -> np.ndarray:
        """A p − b on the unknowns for a full pressure field (n_theta, n_z) (prescribed values ignored)."""
        p_free = np.asarray(pressure).ravel()[self.free >= 0]
        return self.matrix @ p_free - self.rhs(velocity)

    def expand(self, p_free: np.ndarray) -> np.ndarray:
        """Full (n_theta, n_z) field from unknown values and the prescribed ones."""
        full = self.fixed_pressure.ravel().copy()
        mask = self.free >= 0
        full[mask] = p_free
        return full.reshape(self.grid.shape)


def surfaces(bearing: Bearing, state: RotorState, theta: np.ndarray, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Stator and rotor surfaces R_o, R_θ (m) on the outer product of ``theta`` and ``z``."""
    t, zz = np.meshgrid(theta, z, indexing="ij")
    r_o = bearing.profile.surface(t, zz)
    r_i = rotor_surface(t, zz, state, bearing.rotor_radius, bearing.length)
    return r_o, r_i


def grid_surfaces(problem: FilmProblem, state: RotorState, where: str) -> tuple[np.ndarray, np.ndarray]:
    """Stator and rotor surfaces R_o, R_θ (m) on the grid's nodes, θ-faces or z-faces (``where``).

    The stator part is the problem's (evaluated once); the rotor surface is
    :func:`~hydrobearing.geometry.rotor.rotor_surface_from_trig` on its cos/sin.
    """
    st = problem.stator[where]
    xc = state.x + state.tilt_x * st.dz
    yc = state.y + state.tilt_y * st.dz
    return st.radius, rotor_surface_from_trig(st.cos_theta, st.sin_theta, xc, yc, problem.bearing.rotor_radius)


def _check_film(h: np.ndarray, theta: np.ndarray, z: np.ndarray, where: str) -> None:
    if not np.all(np.isfinite(h)) or h.min() <= 0.0:
        k = int(np.nanargmin(np.where(np.isfinite(h), h, -np.inf)))
        j, i = np.unravel_index(k, h.shape)
        raise ContactError(
            f"film thickness must be > 0 everywhere (the rotor touches the stator); got "
            f"{h.flat[k]:.4g} m at theta = {np.degrees(theta[j]):.1f} deg, z = {z[i]:.4g} m ({where})"
        )


@dataclass(frozen=True, eq=False)
class FaceCoefficients:
    """Stencil coefficients at the faces (arrays (n_theta, n_z) unless noted).

    g_theta : conductance −C1/Δθ² between nodes (j, i) and (j+1, i); g_z : −C2/Δz² between (j, i) and (j, i+1),
    (n_theta, n_z − 1); c0 : C0 at the θ-faces; rotor : R_θ at the θ-faces (for the squeeze term).
    """

    g_theta: np.ndarray
    g_z: np.ndarray
    c0: np.ndarray
    rotor: np.ndarray


def face_coefficients(
    problem: FilmProblem,
    state: RotorState,
    speed: float,
    rotor_shift: tuple[np.ndarray, np.ndarray] | None = None,
) -> FaceCoefficients:
    """Face coefficients for the rotor in ``state`` spinning at ``speed`` ω (rad/s). ``rotor_shift`` adds
    (ΔR_θ at θ-faces, at z-faces), m — used to differentiate the coefficients with respect to the rotor surface.
    Raises ContactError if h ≤ 0. The squeeze velocity is not included (see :func:`stencil_residual`)."""
    return _face_terms(problem, state, speed, rotor_shift, derivative=False)[0]


def face_coefficient_derivatives(problem: FilmProblem, state: RotorState, speed: float) -> FaceCoefficients:
    """∂(face coefficients)/∂R_θ per unit change of the rotor surface at each face (stator fixed), analytic
    (:func:`~hydrobearing.reynolds.film.reynolds_coefficients_derivative`): multiplied by ∂R_θ/∂q_k at the faces
    it gives the derivative of :func:`face_coefficients` along q_k (``rotor`` holds ∂R_θ/∂R_θ = 1). Raises
    ContactError if h ≤ 0. :func:`assemble` keeps them on the operator (``face_derivatives``)."""
    return _face_terms(problem, state, speed, None, derivative=True)[1]


def _face_terms(problem, state, speed, rotor_shift, derivative):
    """(FaceCoefficients, their derivative per unit ΔR_θ or None). Both point sets go through the film functions in
    one call (one pass of their series over the θ- and z-faces together: on the default grids the cost is the
    number of array operations, not their length)."""
    grid, fluid, options = problem.grid, problem.fluid, problem.options
    # Groove edges within the cell: the conductance to a groove node is divided by the edge fraction s
    # (ghost-point condition, :class:`~hydrobearing.reynolds.problem.StencilPattern`).
    pat = problem.pattern
    theta_factor = -pat.theta_scale / grid.dtheta**2
    z_factor = -pat.z_scale / grid.dz**2
    surface_speed = speed * problem.bearing.rotor_radius
    if kernels.ENABLED and derivative and rotor_shift is None and options.film == "curved":
        st, sz = problem.stator["theta_face"], problem.stator["z_face"]
        ok, *terms = kernels.face_terms(
            (st.radius, st.cos_theta, st.sin_theta, st.dz),
            (sz.radius, sz.cos_theta, sz.sin_theta, sz.dz),
            (state.x, state.y, state.tilt_x, state.tilt_y),
            problem.bearing.rotor_radius,
            fluid.viscosity,
            surface_speed,
            theta_factor,
            z_factor,
            SERIES,
        )
        if ok:  # (otherwise the numpy path below raises the ContactError that says where)
            g_t, g_z, c0, ri_t, slope_t, slope_z, slope_c0 = terms
            per_surface = FaceCoefficients(slope_t, slope_z, slope_c0, np.ones_like(ri_t))
            return FaceCoefficients(g_t, g_z, c0, ri_t), per_surface
    # θ-faces (j+½, i) and z-faces (j, i+½); the surfaces are analytic, so they are evaluated there directly.
    ro_t, ri_t = grid_surfaces(problem, state, "theta_face")
    ro_z, ri_z = grid_surfaces(problem, state, "z_face")
    if rotor_shift is not None:
        ri_t, ri_z = ri_t + rotor_shift[0], ri_z + rotor_shift[1]
    _check_film(ro_t - ri_t, grid.theta_half, grid.z, "face")
    _check_film(ro_z - ri_z, grid.theta, grid.z_half, "face")
    n_t = ri_t.size
    r_o = np.concatenate([ro_t.ravel(), ro_z.ravel()])
    r_i = np.concatenate([ri_t.ravel(), ri_z.ravel()])
    film = reynolds_coefficients_and_derivative if derivative else reynolds_coefficients
    terms = film(r_o, r_i, fluid.viscosity, surface_speed, options.film)
    shape_z = ri_z.shape

    def split(values, k):  # C0, C1 at the θ-faces, C2 at the z-faces
        return values[k][:n_t].reshape(grid.shape) if k < 2 else values[k][n_t:].reshape(shape_z)

    faces = FaceCoefficients(split(terms, 1) * theta_factor, split(terms, 2) * z_factor, split(terms, 0), ri_t)
    if not derivative:
        return faces, None
    slopes = terms[3:]
    per_surface = FaceCoefficients(
        split(slopes, 1) * theta_factor, split(slopes, 2) * z_factor, split(slopes, 0), np.ones_like(ri_t)
    )
    return faces, per_surface


def stencil_residual(
    faces: FaceCoefficients, pressure: np.ndarray, grid: Grid, velocity: tuple[float, float] = (0.0, 0.0)
) -> np.ndarray:
    """A p − b of the discrete equation at every node, (n_theta, n_z), for a full field ``pressure`` (Pa).

    Meaningful on the unknown rows only (interior planes outside grooves). Linear in the face coefficients, so
    applied to coefficient *derivatives* it gives the derivative of the residual. The coefficient arrays may carry
    leading axes (several derivatives at once, e.g. (k, n_theta, n_z)); the result then has them too.
    """
    p = np.asarray(pressure, float)
    gt, gz = faces.g_theta, faces.g_z
    east = np.concatenate((p[1:], p[:1]), axis=0)
    flux_t = gt * (east - p)  # east face of node j
    out = previous_plane(flux_t) - flux_t
    flux_z = gz * (p[:, 1:] - p[:, :-1])  # (n_t, n_z-1): face i+½
    out[..., 1:-1] -= flux_z[..., 1:] - flux_z[..., :-1]
    c0 = faces.c0
    vx, vy = velocity
    if vx or vy:
        c0 = c0 + faces.rotor * (vx * np.sin(grid.theta_half) - vy * np.cos(grid.theta_half))[:, None]
    out -= (c0 - previous_plane(c0)) / grid.dtheta
    return out


def _stencil_terms(faces: FaceCoefficients, problem: FilmProblem) -> tuple[np.ndarray, ...]:
    """(values (5 n_free,): the diagonal then the E, W, N, S couplings of each unknown row; the right-hand side's
    C0 difference; its squeeze parts per unit ẋ and ẏ, (n_free,) each) from the face coefficients."""
    grid, pat = problem.grid, problem.pattern
    j_r, i_r, west = pat.j, pat.i, pat.west
    # Squeeze (docs/conventions.md): C0 += r_i (ẋ sin θ − ẏ cos θ) at the θ-faces.
    trig = problem.stator["theta_face"]
    if kernels.ENABLED:  # the same arithmetic, compiled (kernels.py)
        return kernels.stencil_terms(
            faces.g_theta, faces.g_z, faces.c0, faces.rotor, trig.sin_theta, trig.cos_theta, j_r, i_r, west, grid.dtheta
        )
    gt, gz = faces.g_theta, faces.g_z
    g_e, g_w = gt[j_r, i_r], gt[west, i_r]
    g_n, g_s = gz[j_r, i_r], gz[j_r, i_r - 1]
    values = np.concatenate([g_e + g_w + g_n + g_s, -g_e, -g_w, -g_n, -g_s])

    def face_difference(face_values: np.ndarray) -> np.ndarray:
        return (face_values[j_r, i_r] - face_values[west, i_r]) / grid.dtheta

    ri_t = faces.rotor
    return (
        values,
        face_difference(faces.c0),
        face_difference(ri_t * trig.sin_theta),
        face_difference(-ri_t * trig.cos_theta),
    )


def assemble(problem: FilmProblem, state: RotorState, speed: float) -> FilmOperator:
    """Assemble the Reynolds operator for the rotor in ``state`` spinning at ``speed`` ω (rad/s).

    The right-hand side is kept in parts (:meth:`FilmOperator.rhs` adds the state's velocity). Raises
    :class:`~hydrobearing.errors.ContactError` where the film thickness is ≤ 0 at a node or a face.
    """
    grid = problem.grid
    r_o, r_i = grid_surfaces(problem, state, "node")
    h = r_o - r_i
    _check_film(h, grid.theta, grid.z, "node")
    faces, face_derivatives = _face_terms(problem, state, speed, None, derivative=True)
    pat = problem.pattern
    n_free = pat.j.size
    values, rhs_couette, rhs_sx, rhs_sy = _stencil_terms(faces, problem)
    matrix = sp.csc_matrix((values[pat.data_index], pat.indices, pat.indptr), shape=(n_free, n_free))
    # Couplings to prescribed nodes move to the right-hand side: b -= a_ij p_j.
    couplings = values[n_free:]
    out = ~pat.in_matrix
    rhs_fixed = -np.bincount(
        pat.rows4[out], weights=couplings[out] * pat.fixed_pressure.ravel()[pat.neighbours[out]], minlength=n_free
    )
    free, fixed = pat.free, pat.fixed_pressure

    arrays = dict(
        free=free,
        fixed_pressure=fixed,
        rhs_couette=rhs_couette,
        rhs_fixed=rhs_fixed,
        rhs_squeeze_x=rhs_sx,
        rhs_squeeze_y=rhs_sy,
        film_thickness=h,
        stator_surface=r_o,
        rotor_surface=r_i,
        theta_conductance=faces.g_theta,
    )
    for a in arrays.values():
        a.setflags(write=False)
    return FilmOperator(
        grid=grid, matrix=matrix, theta_edge=pat.theta_edge, face_derivatives=face_derivatives, **arrays
    )
