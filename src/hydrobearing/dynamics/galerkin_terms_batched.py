"""The smoothed n-term axial Galerkin film, batched over bearings: the shipped general surrogate's base.

Why it exists: networks correcting the smoothed four-term film of :mod:`.galerkin_terms` (180 nodes) instead of
the one-term film meet the whole accuracy goal on the general surrogate's hidden points, but one bearing at a
time that film costs about 30 ms of CPU, more than the solver (docs/surrogates-general.md, "A better film as
the base?"). This module solves many bearings at once, 6.6–7.0 ms a bearing (1,024 rows), against the
one-term film's 1.6 ms; :mod:`hydrobearing.surrogates.galerkin` uses it with ``terms`` > 1.

Model and equations: those of :mod:`.galerkin_terms` with its smoothed complementarity, on every
``stride``-th node of the finest grid, the answer of its :func:`~.galerkin_terms.equilibrium` with the same
``smoothing`` and ``stride`` (tested to 1e-9). The equilibrium starts at the one-term film's
(:func:`.galerkin_film.equilibrium`), the pressure at the one-term film's on this grid; Newton on (X, Y) with
the film's own implicit derivatives, which also give K̄ = K F / W and C̄ = C F ω / W, and carry P along each
step to start the next film's iteration (16 four-term solves a bearing against 18 without).

Numerics: every linear system is J Δ = r with J = diag(w_A) A + diag(w_I), A the symmetric positive definite
block-tridiagonal periodic operator (n unknowns a node) and w_A > 0: scaled by its rows it is
(A + diag(w_I / w_A)) Δ = r / w_A, symmetric positive definite. All bearings' systems without the periodic
corner blocks are solved by one banded Cholesky solve (:func:`scipy.linalg.solveh_banded`, block diagonal
over bearings), node 0 taken out as a border (n more right-hand sides) — why hand-written: no library routine
solves many small periodic block-tridiagonal systems in one call, and a loop over bearings in Python costs
more than the solves.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.linalg import solveh_banded

from ..errors import InvalidParameterError
from .galerkin_film import FilmEquilibrium, Grid, checked_bearings, fischer_burmeister, pull_back
from .galerkin_film import equilibrium as one_term_equilibrium
from .galerkin_terms import STRIDES, TOLERANCE, axial_basis, smoothed_scales

#: The smoothing measured best as a base (in units of Δθ² on 180 nodes: 0.2 Δθ² of the 360-node grid).
SMOOTHING = 0.05
_SMOOTH_STEPS = 80
_NEWTON_STEPS = 40
_MAX_STEP = 0.1  # of the clearance per Newton step
_WEIGHT_FLOOR = 1e-300  # w_A of a deeply cavitated unknown may underflow; its row is then J's identity part
_EXTRA_CAP = 1e30


def _bands(diag: np.ndarray, upper: np.ndarray, extra: np.ndarray) -> np.ndarray:
    """The upper banded form (:func:`scipy.linalg.solveh_banded`) of A + diag(extra) without its corner blocks,
    block diagonal over bearings: bands[2t − 1 + r − c, c] = A[r, c] for r ≤ c."""
    n, nodes, t, _ = diag.shape
    width = 2 * t - 1
    index = np.arange(n * nodes * t).reshape(n, nodes, t)
    d = diag + extra[..., None] * np.eye(t)
    bands = np.zeros((width + 1, n * nodes * t))
    for a in range(t):
        for b in range(a, t):
            bands[width + a - b, index[:, :, b].ravel()] = d[:, :, a, b].ravel()
        for b in range(t):  # node i's row a, node i + 1's column b (the corners apart)
            bands[width + a - t - b, index[:, 1:, b].ravel()] = upper[:, :-1, a, b].ravel()
    return bands


def _periodic_block_solve(diag: np.ndarray, upper: np.ndarray, extra: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """Solve (A + diag(extra)) x = rhs for n bearings; A periodic, symmetric, block tridiagonal.

    ``diag`` (n, N, t, t): the node blocks; ``upper`` (n, N, t, t): node i's coupling to i + 1 (the last
    node's to node 0); ``extra`` (n, N, t); ``rhs`` (n, N, t, k). Returns x, (n, N, t, k).

    Node 0 is taken out as a border: nodes 1 … N − 1 form a chain (banded, no corners), solved with t more
    right-hand sides for node 0's coupling to nodes 1 and N − 1, and node 0 from its t × t Schur complement.
    Why not Woodbury on the whole ring: its 2t more right-hand sides made each solve 4.4 times as costly
    (1,024 bearings, 180 nodes, four terms: 1.37 against 0.31 ms a bearing, measured).
    """
    n, nodes, t, _ = diag.shape
    k = rhs.shape[3]
    border = np.zeros((n, nodes - 1, t, t))  # node 0's columns in the chain's rows: A[1, 0] and A[N − 1, 0]
    border[:, 0] = upper[:, 0].swapaxes(1, 2)
    border[:, -1] = upper[:, -1]
    both = np.concatenate([rhs[:, 1:], border], axis=3).reshape(n * (nodes - 1) * t, k + t)
    chain = _bands(diag[:, 1:], upper[:, 1:], extra[:, 1:])
    solved = solveh_banded(chain, both, check_finite=False).reshape(n, nodes - 1, t, k + t)
    y, z = solved[..., :k], solved[..., k:]

    def row_zero(v: np.ndarray) -> np.ndarray:  # node 0's row of A applied to chain values v
        return np.einsum("nab,nbk->nak", upper[:, 0], v[:, 0]) + np.einsum("nba,nbk->nak", upper[:, -1], v[:, -1])

    schur = diag[:, 0] + extra[:, 0, :, None] * np.eye(t) - row_zero(z)
    x0 = np.linalg.solve(schur, rhs[:, 0] - row_zero(y))
    return np.concatenate([x0[:, None], y - np.einsum("nitj,njk->nitk", z, x0)], axis=1)


def _apply(diag: np.ndarray, upper: np.ndarray, p: np.ndarray) -> np.ndarray:
    """A p for the periodic symmetric block-tridiagonal A of (diag, upper); p (n, N, t)."""
    out = np.einsum("niab,nib->nia", diag, p)
    out += np.einsum("niab,nib->nia", upper, np.roll(p, -1, axis=1))
    out += np.einsum("niba,nib->nia", np.roll(upper, 1, axis=1), np.roll(p, 1, axis=1))
    return out


class _Films:
    """n bearings' films on one grid: the force at positions and its derivatives, the last pressure kept."""

    def __init__(self, bore: np.ndarray, length_to_diameter: np.ndarray, terms: int, smoothing: float, stride: int):
        self.bore, self.length_to_diameter, self.smoothing, self.stride = bore, length_to_diameter, smoothing, stride
        grid = Grid.of(stride)
        self.bore_nodes, self.bore_half = bore[:, grid.nodes], bore[:, grid.half]
        self.cos, self.sin, self.cos_half, self.sin_half = grid.cos, grid.sin, grid.cos_half, grid.sin_half
        self.step = grid.step
        self.kappa = 1.0 / length_to_diameter**2
        self.mass, self.stiff, self.weights = axial_basis(terms)
        self.p_scale, self.l_scale, self.diag_scale = smoothed_scales(
            self.mass, self.stiff, self.weights, self.kappa, self.step
        )
        self.p = np.zeros((len(bore), len(self.cos), terms))
        self.tangent = np.zeros((len(bore), len(self.cos), terms, 2))  # ∂P/∂(X, Y) at the last solution
        self.started = np.zeros(len(bore), dtype=bool)

    def film(self, x: np.ndarray, y: np.ndarray, rows: np.ndarray) -> np.ndarray:
        return 1.0 + self.bore_nodes[rows] - x[:, None] * self.cos - y[:, None] * self.sin

    def _operator(self, film: np.ndarray, half: np.ndarray, kappa: np.ndarray, d_film=None, d_half=None):
        """A's blocks (diag, upper) at the film, or their derivatives along (d_film, d_half)."""
        if d_film is None:
            g, f3 = half**3, film**3
        else:
            g, f3 = 3.0 * half**2 * d_half, 3.0 * film**2 * d_film
        diag = (g + np.roll(g, 1, axis=1))[..., None, None] * self.mass
        diag = diag + (kappa[:, None] * f3 * self.step**2)[..., None, None] * self.stiff
        return diag, (-g)[..., None, None] * self.mass

    def loads(self, x: np.ndarray, y: np.ndarray, rows: np.ndarray):
        """Σₖ bₖ ∮ Pₖ (cos θ, sin θ) dθ (n, 2), its derivatives with respect to (X, Y, Ẋ/ω, Ẏ/ω) (n, 2, 4), h_min / F
        and whether the film converged (n,), for the bearings ``rows`` at (X, Y)."""
        film = self.film(x, y, rows)
        half = 1.0 + self.bore_half[rows] - x[:, None] * self.cos_half - y[:, None] * self.sin_half
        kappa = self.kappa[rows]
        diag, upper = self._operator(film, half, kappa)
        rhs = (-6.0 * (half - np.roll(half, 1, axis=1)) * self.step)[..., None] * self.weights
        p = self.p[rows].copy()
        fresh = ~self.started[rows]
        if fresh.any() and p.shape[2] == 1:  # the full film, its negative pressure dropped
            full = _periodic_block_solve(diag[fresh], upper[fresh], np.zeros(p[fresh].shape), rhs[fresh][..., None])
            p[fresh] = np.maximum(full[..., 0], 0.0)
        elif fresh.any():  # the one-term film's pressure in every term (the same p): 40 batched solves → 29
            k = rows[fresh]
            one = _Films(self.bore[k], self.length_to_diameter[k], 1, self.smoothing, self.stride)
            one.loads(x[fresh], y[fresh], np.arange(len(k)))
            p[fresh] = np.repeat(one.p, p.shape[2], axis=2)
        diag_scale = self.diag_scale[rows][:, None, :]
        w_a, w_i = np.zeros(p.shape), np.zeros(p.shape)
        converged = np.zeros(len(rows), dtype=bool)
        todo = np.arange(len(rows))
        for _ in range(_SMOOTH_STEPS):
            residual, d_kp, d_lam, converged_at = fischer_burmeister(
                diag_scale[todo] * p[todo] / self.p_scale,
                (_apply(diag[todo], upper[todo], p[todo]) - rhs[todo]) / self.l_scale,
                self.smoothing,
                self.step,
            )
            wa = np.maximum(d_lam / self.l_scale, _WEIGHT_FLOOR)
            wi = diag_scale[todo] * d_kp / self.p_scale
            done = np.all(converged_at, axis=(1, 2))
            w_a[todo[done]], w_i[todo[done]], converged[todo[done]] = wa[done], wi[done], True
            todo, residual, wa, wi = todo[~done], residual[~done], wa[~done], wi[~done]
            if not todo.size:
                break
            extra = np.minimum(wi / wa, _EXTRA_CAP)
            p[todo] += _periodic_block_solve(diag[todo], upper[todo], extra, (-residual / wa)[..., None])[..., 0]
        self.p[rows], self.started[rows] = p, True
        columns = []
        for d_film, d_half in ((-self.cos, -self.cos_half), (-self.sin, -self.sin_half)):
            d_diag, d_upper = self._operator(film, half, kappa, d_film, np.broadcast_to(d_half, half.shape))
            d_rhs = (-6.0 * (d_half - np.roll(d_half, 1)) * self.step)[None, :, None] * self.weights
            columns.append(d_rhs - _apply(d_diag, d_upper, p))
        for trig in (self.cos, self.sin):  # the squeeze: b gains −12 ∂τH Δθ² bₖ, ∂τH = −(Ẋ cos θ + Ẏ sin θ)
            columns.append(np.broadcast_to((12.0 * trig * self.step**2)[None, :, None] * self.weights, p.shape))
        extra = np.minimum(w_i / np.maximum(w_a, _WEIGHT_FLOOR), _EXTRA_CAP)
        dp = _periodic_block_solve(diag, upper, extra, np.stack(columns, axis=3))
        self.tangent[rows] = dp[..., :2]
        axial, d_axial = p @ self.weights, np.einsum("nitk,t->nik", dp, self.weights)
        force = self.step * np.stack([axial @ self.cos, axial @ self.sin], axis=1)
        d_force = self.step * np.stack(
            [np.einsum("nik,i->nk", d_axial, self.cos), np.einsum("nik,i->nk", d_axial, self.sin)], axis=1
        )
        return force, d_force, film.min(axis=1), converged


def equilibrium(
    bore: np.ndarray,
    length_to_diameter: np.ndarray,
    sommerfeld: np.ndarray,
    terms: int = 4,
    smoothing: float = SMOOTHING,
    stride: int = 2,
) -> FilmEquilibrium:
    """The smoothed n-term film's equilibrium and its K̄, C̄ for n bearings under a downward load.

    Parameters
    ----------
    bore : ndarray, shape (n, :data:`~.galerkin_film.BORE_SAMPLES`)
        Each bore's (R_o(θ) − R_o) / F at :func:`~.galerkin_film.bore_angles`.
    length_to_diameter, sommerfeld : ndarray, shape (n,)
        L / D > 0 and S = μ ω L R³ / (π W F²) > 0.
    terms : int
        Axial terms, 1..8 (:func:`~.galerkin_terms.axial_basis`).
    smoothing : float
        Width of the smoothed complementarity in units of the film slope times Δθ² of this grid (> 0).
    stride : int
        One of :data:`~.galerkin_terms.STRIDES`: every, every second or every fourth node of 360.

    Rows whose film or equilibrium did not converge are flagged in ``converged``; their values are not an
    equilibrium.
    """
    bore, ld, s = checked_bearings(bore, length_to_diameter, sommerfeld)
    if not smoothing > 0:
        raise InvalidParameterError(f"smoothing must be > 0 (film-slope units); got {smoothing!r}")
    if stride not in STRIDES:
        raise InvalidParameterError(f"stride must be one of {list(STRIDES)}; got {stride!r}")
    films = _Films(bore, ld, terms, float(smoothing), stride)
    start = one_term_equilibrium(bore, ld, s)
    phi = np.radians(start.attitude_angle_deg)
    x, y = pull_back(
        films.bore_nodes,
        start.eccentricity_ratio * np.sin(phi),
        -start.eccentricity_ratio * np.cos(phi),
        films.cos,
        films.sin,
    )
    target = np.stack([np.zeros_like(s), -2.0 / (math.pi * s)], axis=1)  # Σ bₖ ∮ Pₖ (cos, sin) under the load W
    n = len(s)
    derivative, min_film = np.zeros((n, 2, 4)), np.zeros(n)
    done = np.zeros(n, dtype=bool)
    todo = np.arange(n)
    steps = 0
    for step in range(1, _NEWTON_STEPS + 1):
        steps = step
        force, d_force, h, ok = films.loads(x[todo], y[todo], todo)
        derivative[todo], min_film[todo] = d_force, h
        residual = force - target[todo]
        now = ok & (np.linalg.norm(residual, axis=1) < TOLERANCE * np.abs(target[todo, 1]))
        done[todo[now]] = True
        keep = ok & ~now  # a film that did not converge leaves the iteration, not converged
        todo, residual, d_force = todo[keep], residual[keep], d_force[keep]
        if not todo.size:
            break
        dq = -np.linalg.solve(d_force[:, :, :2], residual[..., None])[..., 0]
        dq *= np.minimum(1.0, _MAX_STEP / np.maximum(np.linalg.norm(dq, axis=1), 1e-300))[:, None]
        nx, ny = pull_back(films.bore_nodes[todo], x[todo] + dq[:, 0], y[todo] + dq[:, 1], films.cos, films.sin)
        # P's tangent along the step starts the next film's Newton iteration closer.
        films.p[todo] += np.einsum("nitk,nk->nit", films.tangent[todo], np.stack([nx - x[todo], ny - y[todo]], axis=1))
        x[todo], y[todo] = nx, ny
    # f = −c Σ bₖ ∮ Pₖ (cos, sin) and W = c |target|: K̄ = −∂f/∂X / W = ∂(Σ…)/∂X / |target|.
    d = derivative / np.abs(target[:, 1])[:, None, None]
    return FilmEquilibrium(
        eccentricity_ratio=np.hypot(x, y),
        attitude_angle_deg=np.degrees(np.arctan2(x, -y)),
        stiffness=d[:, :, :2].reshape(n, 4),
        damping=d[:, :, 2:].reshape(n, 4),
        min_film=min_film,
        converged=done,
        newton_steps=steps,
    )
