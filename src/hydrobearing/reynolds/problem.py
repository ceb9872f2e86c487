"""The film problem: what is fixed for a case (bearing, fluid, grid, model options) and what is derived from it once.

A :class:`FilmProblem` is built once per case and shared by every rotor state an equilibrium, a coefficient
computation or a sweep visits. On construction it derives, once and with an explicit lifetime (the
problem's):

- the :class:`StencilPattern` of the operator (which nodes are unknowns, the CSC structure), which depends on the
  grid, the grooves and the end pressures only;
- the stator surface R_o and the trigonometry of the nodes, θ-faces and z-faces (the stator does not move);
- the cavitation strategy (:mod:`hydrobearing.reynolds.cavitation`) of the options.

Construction refuses a grid on which the bearing cannot be represented (e.g. a groove narrower than the grid
spacing). Nothing is solved here. Frames and formulas: ``docs/conventions.md``.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

import numpy as np

from ..errors import InvalidParameterError
from ..geometry.bearing import Bearing
from ..geometry.grooves import groove_coverage
from .cavitation import CavitationModel
from .fluid import Fluid
from .grid import Grid
from .options import ModelOptions

#: The point sets on which surfaces are evaluated: the nodes, the θ-faces (j+½, i) and the z-faces (j, i+½).
WHERE = ("node", "theta_face", "z_face")


@dataclass(frozen=True, eq=False)
class StencilPattern:
    """Everything of the operator that depends only on the grid and on which nodes are prescribed.

    Index arrays over the unknown rows (C order of the (n_theta, n_z) grid): their node (j, i), their four
    neighbours, which neighbour couplings stay in the matrix, and the CSC structure with the index that takes
    the values (the diagonal, then every coupling) into CSC data order, skipping the couplings to prescribed
    nodes — so assembling a new position only computes values and gathers them, with no sorting.

    Groove edges (ghost-point Dirichlet condition, Gibou, Fedkiw, Cheng & Kang, J. Comput. Phys. 176, 2002):
    a free node whose neighbour lies in a groove couples to the groove pressure at the edge's true position,
    a fraction s in (0, 1] of the spacing away, through the linear ghost value p_g + (p_j − p_g)(s − 1)/s at
    the neighbour — i.e. its conductance on that segment is divided by s. Only couplings to prescribed nodes
    change, so the matrix stays symmetric and an M-matrix; the scheme is second order in the solution (first
    order locally at the edge rows only), and the edge position enters continuously instead of by whole nodes.
    ``theta_scale`` (n_theta, n_z) and ``z_scale`` (n_theta, n_z − 1) hold 1/s on the edge segments, 1 elsewhere.
    """

    free: np.ndarray  # (n_nodes,) unknown index or −1
    fixed_pressure: np.ndarray  # (n_theta, n_z) Pa
    j: np.ndarray
    i: np.ndarray
    west: np.ndarray  # (j − 1) mod n_theta of each row
    neighbours: np.ndarray  # (4 n_rows,) node index of E, W, N, S couplings
    in_matrix: np.ndarray  # (4 n_rows,) bool: coupling to an unknown
    data_index: np.ndarray  # CSC data order of the values [diagonal (n_rows), couplings (4 n_rows)]
    indices: np.ndarray
    indptr: np.ndarray
    rows4: np.ndarray  # (4 n_rows,) the row of each coupling
    theta_scale: np.ndarray
    z_scale: np.ndarray
    theta_edge: np.ndarray | None  # groove edge position on each θ-segment (GrooveCoverage.theta_edge) or None

    @property
    def n_free(self) -> int:
        return int(self.j.size)


def _edge_scale(t: np.ndarray, groove_at_start: np.ndarray) -> np.ndarray:
    """1/s per segment, s the fraction of the spacing between the segment's free node and the groove edge at
    position t (from the segment's start); 1 where no edge crosses the segment."""
    s = np.where(groove_at_start, 1.0 - t, t)
    return np.where(np.isnan(t), 1.0, 1.0 / np.where(np.isnan(t), 1.0, s))


@functools.lru_cache(maxsize=32)
def stencil_pattern(grid: Grid, grooves: tuple, p_in: float, p_out: float) -> StencilPattern:
    """The :class:`StencilPattern` for a grid, its grooves (Pa) and end pressures p_in, p_out (Pa).

    Kept for the last few (its arrays are read-only): the samples of a dataset or a sweep vary the bore, the load
    and the speed but share the grid, so building it once saves ~1 ms a sample (measured at 64 × 16)."""
    n_t, n_z = grid.shape
    fixed = np.zeros((n_t, n_z))
    fixed[:, 0] = p_in
    fixed[:, -1] = p_out
    is_fixed = np.zeros((n_t, n_z), bool)
    is_fixed[:, [0, -1]] = True
    theta_scale, z_scale, theta_edge = np.ones((n_t, n_z)), np.ones((n_t, n_z - 1)), None
    if grooves:
        cover = groove_coverage(grooves, grid.theta, grid.z, grid.length)
        is_fixed |= cover.mask
        fixed[cover.mask] = cover.pressure[cover.mask]
        theta_scale = _edge_scale(cover.theta_edge, cover.mask)
        z_scale = _edge_scale(cover.z_edge, cover.mask[:, :-1])
        theta_edge = cover.theta_edge
    free = np.full(n_t * n_z, -1, dtype=np.int64)
    unknown = ~is_fixed.ravel()
    n_free = int(unknown.sum())
    free[unknown] = np.arange(n_free)

    idx = np.arange(n_t * n_z).reshape(n_t, n_z)
    jj, ii = np.meshgrid(np.arange(n_t), np.arange(n_z), indexing="ij")
    j_r, i_r = jj[~is_fixed], ii[~is_fixed]  # i_r in 1 … n_z − 2 on unknown rows
    west = (j_r - 1) % n_t
    nbrs = np.concatenate([idx[(j_r + 1) % n_t, i_r], idx[west, i_r], idx[j_r, i_r + 1], idx[j_r, i_r - 1]])
    row = np.arange(n_free)
    rows4 = np.tile(row, 4)
    col = free[nbrs]
    in_matrix = col >= 0
    coo_rows = np.concatenate([row, rows4[in_matrix]])
    coo_cols = np.concatenate([row, col[in_matrix]])
    order = np.lexsort((coo_rows, coo_cols))  # CSC: by column, then row
    # 32-bit, the index type scipy gives a matrix of this size: it would convert 64-bit ones at every assembly.
    indices = coo_rows[order].astype(np.int32)
    indptr = np.searchsorted(coo_cols[order], np.arange(n_free + 1)).astype(np.int32)
    data_index = np.concatenate([row, n_free + np.flatnonzero(in_matrix)])[order]
    pattern = StencilPattern(
        free,
        fixed,
        j_r,
        i_r,
        west,
        nbrs,
        in_matrix,
        data_index,
        indices,
        indptr,
        rows4,
        theta_scale,
        z_scale,
        theta_edge,
    )
    for name in pattern.__dataclass_fields__:
        if getattr(pattern, name) is not None:
            getattr(pattern, name).setflags(write=False)
    return pattern


@dataclass(frozen=True, eq=False)
class StatorSurface:
    """The fixed part of the surfaces on one point set (read-only arrays, broadcastable to its shape).

    cos_theta, sin_theta : (n, 1); dz : (1, m), z − L/2 in m; radius : (n, m) stator surface R_o, m.
    """

    cos_theta: np.ndarray
    sin_theta: np.ndarray
    dz: np.ndarray
    radius: np.ndarray


def _stator_surface(bearing: Bearing, grid: Grid, where: str) -> StatorSurface:
    theta = grid.theta_half if where == "theta_face" else grid.theta
    z = grid.z_half if where == "z_face" else grid.z
    t, zz = np.meshgrid(theta, z, indexing="ij")
    r_o = np.ascontiguousarray(bearing.profile.surface(t, zz), dtype=float)
    cos_t, sin_t = np.cos(theta)[:, None], np.sin(theta)[:, None]
    dz = (z - 0.5 * bearing.length)[None, :]
    for a in (cos_t, sin_t, dz, r_o):
        a.setflags(write=False)
    return StatorSurface(cos_t, sin_t, dz, r_o)


@dataclass(frozen=True)
class FilmProblem:
    """Bearing, lubricant, grid and model options of one case, and what is derived from them once.

    Equal problems (same four inputs) are interchangeable. Derived, read-only: ``pattern`` (the
    :class:`StencilPattern`), ``stator`` ({point set in :data:`WHERE`: :class:`StatorSurface`}) and
    ``cavitation_model`` (the options' strategy). Raises
    :class:`~hydrobearing.errors.InvalidParameterError` when the grid does not fit the bearing (its length
    differs, or a groove is narrower than the spacing or covers no interior plane).
    """

    bearing: Bearing
    fluid: Fluid
    grid: Grid
    options: ModelOptions = ModelOptions()
    pattern: StencilPattern = field(init=False, repr=False, compare=False)
    stator: dict = field(init=False, repr=False, compare=False)
    cavitation_model: CavitationModel = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        for name, kind in (("bearing", Bearing), ("fluid", Fluid), ("grid", Grid), ("options", ModelOptions)):
            if not isinstance(getattr(self, name), kind):
                raise InvalidParameterError(
                    f"{name} must be a {kind.__name__}; got {type(getattr(self, name)).__name__}"
                )
        if not np.isclose(self.grid.length, self.bearing.length, rtol=1e-12, atol=0.0):
            raise InvalidParameterError(
                f"grid length must equal the bearing length {self.bearing.length:g} m; got {self.grid.length:g} m"
            )
        opts = self.options
        object.__setattr__(self, "pattern", stencil_pattern(self.grid, self.bearing.grooves, opts.p_in, opts.p_out))
        object.__setattr__(self, "stator", {w: _stator_surface(self.bearing, self.grid, w) for w in WHERE})
        object.__setattr__(self, "cavitation_model", opts.cavitation_model)

    def on_grid(self, grid: Grid, bearing: Bearing | None = None) -> FilmProblem:
        """The same fluid and options on another ``grid`` (and, if given, another ``bearing``)."""
        return FilmProblem(self.bearing if bearing is None else bearing, self.fluid, grid, self.options)
