"""A fast approximate film: one axial Galerkin term, Reynolds or Gumbel cavitation, batched over bearings.

Why it exists: the general surrogate learns the solver's answer as a correction to a cheap physical model's
(docs/surrogates-general.md). That model must turn where the solver turns (a wear pocket's edge, a lobe's
second wedge) and be smooth where the solver is smooth; the short-bearing film does the first only in part
(it has no circumferential pressure flow). This one keeps both flows and costs about 1.6 ms of CPU a bearing
(0.7 ms with Gumbel cavitation), batched.

Model (thin film, the bore's deviation from a circle given, docs/conventions.md frame and signs). With the
film scaled by the clearance, H(θ) = 1 + δ(θ) − X cos θ − Y sin θ, δ = (R_o(θ) − R_o) / F, X = x / F, and
the pressure taken as p(θ, z) = P(θ) (1 − ζ²), ζ = 2 z / L, the Galerkin projection of Reynolds' equation on
(1 − ζ²) is

    ∂θ(H³ ∂θP) − α H³ P = ∂θH + 2 ∂τH,   α = 2.5 / (L/D)²,   τ = ω t,

with P in units of 7.5 μ ω R² / F². It is exact in the short-bearing limit (Ocvirk, :mod:`.analytic`). The
film force on the rotor is f = −(5 μ ω R³ L / F²) ∮ P (cos θ, sin θ) dθ, so that the equilibrium under a
downward load W is ∮ P (cos θ, sin θ) dθ = −(0, 1 / (5 π S)), S = μ ω L R³ / (π W F²).

Cavitation (Reynolds / Swift–Stieber): P ≥ 0, λ = A P − b ≥ 0, P λ = 0, with A P = b the discretized
equation. Where a wear pocket's edge makes the pressure dip, it can touch zero inside a pressure zone; in one
dimension a single such node changes K and C by a finite step, where the two-dimensional film (whose new
cavity starts as a small patch) changes smoothly. So the complementarity is smoothed (Fischer–Burmeister,
φ = κP + λ − √(κ²P² + λ² + 2μ²) = 0, μ = :data:`SMOOTHING` × Δθ² in units of the film slope ∂θH): the
smoothing measured best for the surrogate (docs/surrogates-general.md) and K, C follow by implicit
differentiation, exactly for the smoothed film. Gumbel cavitation (the solver's ``gumbel`` model) solves the
full film and drops its negative pressure afterwards; its K and C have no such steps and are not smoothed.

Numerics: conservative central differences on :data:`N_THETA` nodes (the bore sampled at twice as many
angles gives the film at nodes and half nodes); the sharp complementarity by a primal-dual active set on a
hierarchy of grids (90, 180 and 360 nodes: the cavitation boundary moves a few nodes per iteration, so
coarse grids move it far), the smoothed one by Newton at the finest; the equilibrium by Newton on (X, Y) with the
film's own stiffness, nested over the same grids. Each linear system is cyclic tridiagonal; all bearings'
systems are solved by one banded solve (:func:`scipy.linalg.solve_banded`, block-diagonal) and a
Sherman–Morrison correction per block for the periodic corners — why hand-written: no library routine solves
many small periodic tridiagonal complementarity problems in one call, and a loop over bearings in Python
would cost more than the solves.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.linalg import solve_banded

from ..errors import InvalidParameterError

#: Nodes of the finest grid over 0 ≤ θ < 2π.
N_THETA = 360
#: Samples of the bore's deviation a caller gives: nodes and half nodes of the finest grid,
#: θ_k = (k + ½) 2π / BORE_SAMPLES (even k: nodes, odd k: half nodes).
BORE_SAMPLES = 2 * N_THETA
#: Width of the smoothed complementarity, in units of the film slope ∂θH.
SMOOTHING = 0.2
#: Cavitation models of the film (the solver's names).
CAVITATION = ("reynolds", "gumbel")
#: Thinnest film allowed while iterating, / F: a Newton step that would go further is pulled back.
MIN_FILM = 0.02
#: Relative force residual at which the equilibrium is converged (on the finest grid).
TOLERANCE = 1e-9
_COARSE_TOLERANCE = 1e-4
_STRIDES = (4, 2, 1)
_NEWTON_STEPS = 25
_MAX_STEP = 0.2  # of the clearance per Newton step
_ACTIVE_SET_STEPS = (12, 400)  # warm start, then from the film's wedge
_SMOOTH_STEPS = 60
_WARM_SMOOTH_STEPS = 12
_START = (0.3, 45.0)  # ε, φ deg: the equilibrium's start on the coarsest grid


def bore_angles() -> np.ndarray:
    """The :data:`BORE_SAMPLES` angles (rad) at which a bore's deviation is given."""
    return (np.arange(BORE_SAMPLES) + 0.5) * (2.0 * math.pi / BORE_SAMPLES)


@dataclass(frozen=True)
class Grid:
    """The grid on every ``stride``-th node of the finest: which bore samples are its nodes and half nodes,
    their cos and sin, and Δθ (rad)."""

    nodes: slice
    half: slice
    cos: np.ndarray
    sin: np.ndarray
    cos_half: np.ndarray
    sin_half: np.ndarray
    step: float  # Δθ, rad

    @classmethod
    def of(cls, stride: int) -> Grid:
        angles = bore_angles()
        nodes, half = slice(0, None, 2 * stride), slice(stride, None, 2 * stride)
        a, b = angles[nodes], angles[half]
        return cls(nodes, half, np.cos(a), np.sin(a), np.cos(b), np.sin(b), 2.0 * math.pi / len(a))


_GRIDS = tuple(Grid.of(s) for s in _STRIDES)


@dataclass(frozen=True)
class FilmEquilibrium:
    """The approximate film's equilibrium of n bearings under a downward load (arrays of n rows).

    Attributes
    ----------
    eccentricity_ratio : ndarray, -
    attitude_angle_deg : ndarray, deg (from the load line, docs/conventions.md)
    stiffness : ndarray, shape (n, 4)
        K̄ = K F / W, entries xx, xy, yx, yy.
    damping : ndarray, shape (n, 4)
        C̄ = C F ω / W, entries xx, xy, yx, yy.
    min_film : ndarray, -
        h_min / F.
    converged : ndarray of bool
        The force residual fell below :data:`TOLERANCE`; other rows' values are not an equilibrium.
    newton_steps : int
        The most Newton steps any row took on the finest grid.
    """

    eccentricity_ratio: np.ndarray
    attitude_angle_deg: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray
    min_film: np.ndarray
    converged: np.ndarray
    newton_steps: int


def _cyclic_solve(lower: np.ndarray, diag: np.ndarray, upper: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """Solve n periodic tridiagonal systems, rows (n, N), right-hand sides (n, N, k).

    lower[:, i] couples node i to i − 1 (lower[:, 0] to N − 1), upper[:, i] to i + 1 (upper[:, N − 1] to 0).
    One banded solve of the block-diagonal system without the corners, then Sherman–Morrison per block.
    """
    n, size = diag.shape
    corner_low, corner_up = lower[:, 0], upper[:, -1]
    gamma = -diag[:, 0]
    d = diag.copy()
    d[:, 0] -= gamma
    d[:, -1] -= corner_up * corner_low / gamma
    up, lo = upper.copy(), lower.copy()
    up[:, -1], lo[:, 0] = 0.0, 0.0
    bands = np.zeros((3, n * size))
    bands[0, 1:] = up.reshape(-1)[:-1]
    bands[1] = d.reshape(-1)
    bands[2, :-1] = lo.reshape(-1)[1:]
    u = np.zeros((n, size))
    u[:, 0], u[:, -1] = gamma, corner_up
    k = rhs.shape[2]
    both = np.concatenate([rhs.reshape(n * size, k), u.reshape(n * size, 1)], axis=1)
    solved = solve_banded((1, 1), bands, both, check_finite=False).reshape(n, size, k + 1)
    y, z = solved[..., :k], solved[..., k]
    v_last = corner_low / gamma
    vy = y[:, 0, :] + v_last[:, None] * y[:, -1, :]
    vz = z[:, 0] + v_last * z[:, -1]
    return y - (vy / (1.0 + vz)[:, None])[:, None, :] * z[:, :, None]


def _operator(film: np.ndarray, film_half: np.ndarray, alpha: np.ndarray, step: float, free=None):
    """Rows of A = −∂θ(H³ ∂θ ·) + α H³, times Δθ²; nodes not ``free`` become identity rows (P = 0)."""
    g = film_half**3
    g_before = np.roll(g, 1, axis=1)
    diag = g + g_before + alpha[:, None] * step * step * film**3
    lower, upper = -g_before, -g
    if free is None:
        return lower, diag, upper
    return np.where(free, lower, 0.0), np.where(free, diag, 1.0), np.where(free, upper, 0.0)


def _apply(rows, p: np.ndarray) -> np.ndarray:
    lower, diag, upper = rows
    return lower * np.roll(p, 1, axis=1) + diag * p + upper * np.roll(p, -1, axis=1)


def _source(film_half: np.ndarray, step: float) -> np.ndarray:
    """b = −∂θH Δθ² (the wedge; the squeeze enters through the velocity derivatives only)."""
    return -(film_half - np.roll(film_half, 1, axis=1)) * step


def _rows(rows, pick):
    """The operator's rows (lower, diag, upper) of the bearings ``pick``."""
    return tuple(r[pick] for r in rows)


def _active_set(film, film_half, alpha, step, full, b, free, limit):
    """Sharp complementarity by a primal-dual active set from ``free``; (P, free, settled) per bearing.
    ``full`` are the rows of A over all nodes, ``b`` the source. A bearing whose set has settled leaves the
    iteration (its solves stop): the boundary of most settles in a few steps, a few walk far."""
    p, free, settled = np.zeros(film.shape), free.copy(), np.zeros(len(free), dtype=bool)
    todo = np.arange(len(free))
    for _ in range(limit):
        f = free[todo]
        rows = _operator(film[todo], film_half[todo], alpha[todo], step, f)
        pt = _cyclic_solve(*rows, np.where(f, b[todo], 0.0)[..., None])[..., 0]
        new = np.where(f, pt > 0.0, _apply(_rows(full, todo), pt) - b[todo] < 0.0)
        same = np.all(new == f, axis=1)
        p[todo] = np.where(f, pt, 0.0)
        settled[todo[same]] = True
        free[todo[~same]] = new[~same]
        todo = todo[~same]
        if not todo.size:
            break
    return p, free, settled


def _sharp(film, film_half, alpha, step, full, b, free):
    wedge = b > 0.0
    start = wedge if free is None else free
    p, free, settled = _active_set(film, film_half, alpha, step, full, b, start, _ACTIVE_SET_STEPS[0])
    if not settled.all():  # the boundary moved far: from the wedge, with room to walk
        k = np.flatnonzero(~settled)
        p[k], free[k], settled[k] = _active_set(
            film[k], film_half[k], alpha[k], step, _rows(full, k), b[k], wedge[k], _ACTIVE_SET_STEPS[1]
        )
    if not settled.all():
        raise ArithmeticError("the film's cavitation boundary did not settle")
    return p, free


def fischer_burmeister(kp: np.ndarray, lam: np.ndarray, smoothing: float, step: float):
    """The smoothed complementarity of scaled pairs (κP, λ), elementwise: φ = κP + λ − √(κ²P² + λ² + 2μ²) with
    μ = ``smoothing`` Δθ² (``step`` Δθ, rad), its derivatives ∂φ/∂(κP) and ∂φ/∂λ, and where φ is zero to
    rounding: a difference of terms of the size of κP, λ and the root. The n-term films use it too."""
    mu2 = 2.0 * (smoothing * step * step) ** 2
    root = np.sqrt(kp**2 + lam**2 + mu2)
    residual = kp + lam - root
    converged = np.abs(residual) <= 1e-12 * (np.abs(kp) + np.abs(lam) + root)
    return residual, 1.0 - kp / root, 1.0 - lam / root, converged


def _smoothed(alpha, step, full, b, p, smoothing, limit=_SMOOTH_STEPS):
    """Newton on the Fischer–Burmeister equations from P; (P, weight of A, weight of κ, converged) per bearing
    at the solution. A converged bearing leaves the iteration."""
    kappa = (2.0 + alpha * step * step)[:, None]  # A's diagonal on an even film: P and λ in one unit
    p, wa, wb = p.copy(), np.zeros(p.shape), np.zeros(p.shape)
    converged = np.zeros(len(p), dtype=bool)
    todo = np.arange(len(p))
    for _ in range(limit):
        rows, pt, kt = _rows(full, todo), p[todo], kappa[todo]
        lam = _apply(rows, pt) - b[todo]
        residual, d_kp, wbt, converged_at = fischer_burmeister(kt * pt, lam, smoothing, step)
        wat = kt * d_kp
        done = np.all(converged_at, axis=1)
        k = todo[done]
        wa[k], wb[k], converged[k] = wat[done], wbt[done], True
        todo, rows, wat, wbt, residual = todo[~done], _rows(rows, ~done), wat[~done], wbt[~done], residual[~done]
        if not todo.size:
            break
        lower, diag, upper = rows
        p[todo] += _cyclic_solve(wbt * lower, wbt * diag + wat, wbt * upper, -residual[..., None])[..., 0]
    return p, wa, wb, converged


def _loads(grid: Grid, bore, x, y, alpha, free, smoothing, start=None, gumbel=False):
    """Force −∮ P (cos, sin) dθ (n, 2), its derivatives (n, 2, 4) with respect to (X, Y, Ẋ/ωF, Ẏ/ωF), h_min / F,
    the sharp film's active set and P (the next call's warm starts: ``free``, and ``start`` when smoothed)."""
    film = 1.0 + bore[:, grid.nodes] - x[:, None] * grid.cos - y[:, None] * grid.sin
    film_half = 1.0 + bore[:, grid.half] - x[:, None] * grid.cos_half - y[:, None] * grid.sin_half
    step = grid.step
    full, b = _operator(film, film_half, alpha, step), _source(film_half, step)
    if gumbel:  # the full film's pressure, its negative part dropped afterwards (below)
        free = np.ones(film.shape, dtype=bool)
        p = _cyclic_solve(*full, b[..., None])[..., 0]
        wa, wb = np.zeros_like(p), np.ones_like(p)
    elif smoothing is None:
        p, free = _sharp(film, film_half, alpha, step, full, b, free)
        wa, wb = np.where(free, 0.0, 1.0), free.astype(float)  # identity rows where cavitated
    else:
        converged = np.zeros(len(film), dtype=bool)
        if start is not None:  # the previous Newton step's film: near, so a few steps settle it
            p, wa, wb, converged = _smoothed(alpha, step, full, b, start, smoothing, _WARM_SMOOTH_STEPS)
        if not converged.all():  # from the sharp film, which is close to the smoothed one
            k = np.flatnonzero(~converged)
            free = b > 0.0 if free is None else free.copy()
            sharp, free[k] = _sharp(film[k], film_half[k], alpha[k], step, _rows(full, k), b[k], free[k])
            if start is None:
                p, wa, wb = np.zeros(film.shape), np.zeros(film.shape), np.zeros(film.shape)
            p[k], wa[k], wb[k], converged[k] = _smoothed(alpha[k], step, _rows(full, k), b[k], sharp, smoothing)
            if not converged.all():
                raise ArithmeticError("the smoothed film did not converge")
    rhs = []
    for d_film, d_half in ((-grid.cos, -grid.cos_half), (-grid.sin, -grid.sin_half)):
        g3 = 3.0 * film_half**2 * d_half
        dap = -(g3 * (np.roll(p, -1, axis=1) - p) - np.roll(g3, 1, axis=1) * (p - np.roll(p, 1, axis=1)))
        dap += alpha[:, None] * step * step * 3.0 * film**2 * d_film * p
        db = -(d_half - np.roll(d_half, 1)) * step
        rhs.append(wb * (db - dap))
    for trig in (grid.cos, grid.sin):  # the squeeze: b gains −2 ∂τH Δθ², ∂τH = −(Ẋ cos θ + Ẏ sin θ)
        rhs.append(wb * np.broadcast_to(2.0 * trig * step * step, p.shape))
    lower, diag, upper = full
    dp = _cyclic_solve(wb * lower, wb * diag + wa, wb * upper, np.stack(rhs, axis=2))
    if gumbel:  # only the positive pressure carries (Gumbel): the force and its derivative over P > 0
        positive = p > 0.0
        p, dp = np.where(positive, p, 0.0), np.where(positive[..., None], dp, 0.0)
    force = -step * np.stack([p @ grid.cos, p @ grid.sin], axis=1)
    d_force = -step * np.stack([np.einsum("nik,i->nk", dp, grid.cos), np.einsum("nik,i->nk", dp, grid.sin)], axis=1)
    return force, d_force, film.min(axis=1), free, p


def pull_back(
    bore: np.ndarray, x: np.ndarray, y: np.ndarray, cos: np.ndarray, sin: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Positions (x, y) / F, shape (n,), moved towards the centre along their line until the thin film
    1 + bore − x cos θ − y sin θ is at least :data:`MIN_FILM` at every sampled angle (``bore`` (n, m), ``cos``
    and ``sin`` (m,)); positions with room enough stay."""
    reach = x[:, None] * cos + y[:, None] * sin
    with np.errstate(divide="ignore", invalid="ignore"):
        room = np.where(reach > 0.0, (1.0 + bore - MIN_FILM) / reach, np.inf)
    t = np.clip(room.min(axis=1), 0.0, 1.0)
    return t * x, t * y


def checked_bearings(
    bore: np.ndarray, length_to_diameter: np.ndarray, sommerfeld: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The bearings' inputs of a batched film as float arrays, refused unless bore is (n, :data:`BORE_SAMPLES`)
    and finite and L / D and S are (n,) and > 0."""
    bore = np.asarray(bore, dtype=float)
    ld = np.asarray(length_to_diameter, dtype=float)
    s = np.asarray(sommerfeld, dtype=float)
    if bore.ndim != 2 or bore.shape[1] != BORE_SAMPLES or ld.shape != (len(bore),) or s.shape != ld.shape:
        raise InvalidParameterError(f"need bore (n, {BORE_SAMPLES}), length_to_diameter (n,), sommerfeld (n,)")
    if not (np.all(ld > 0) and np.all(s > 0) and np.all(np.isfinite(bore))):
        raise InvalidParameterError("length_to_diameter and sommerfeld must be > 0 and the bore finite")
    return bore, ld, s


def equilibrium(
    bore: np.ndarray,
    length_to_diameter: np.ndarray,
    sommerfeld: np.ndarray,
    smoothing: float | None = SMOOTHING,
    cavitation: str = "reynolds",
) -> FilmEquilibrium:
    """The film's equilibrium and its K̄, C̄ for n bearings under a downward load.

    Parameters
    ----------
    bore : ndarray, shape (n, :data:`BORE_SAMPLES`)
        Each bore's (R_o(θ) − R_o) / F at :func:`bore_angles`.
    length_to_diameter : ndarray, shape (n,)
        L / D > 0.
    sommerfeld : ndarray, shape (n,)
        S = μ ω L R³ / (π W F²) > 0.
    smoothing : float or None
        Width of the smoothed complementarity (film-slope units); None: the sharp Reynolds condition.
    cavitation : {"reynolds", "gumbel"}
        Reynolds (Swift–Stieber) complementarity, or Gumbel's: the full film solved and its negative pressure
        dropped (the solver's ``gumbel`` model; no smoothing: its K and C have no steps to smooth).
    """
    bore, ld, s = checked_bearings(bore, length_to_diameter, sommerfeld)
    if cavitation not in CAVITATION:
        raise InvalidParameterError(f"cavitation must be one of {list(CAVITATION)}; got {cavitation!r}")
    gumbel = cavitation == "gumbel"
    smoothing = None if gumbel else smoothing
    alpha = 2.5 / ld**2
    target = np.column_stack([np.zeros_like(s), 1.0 / (5.0 * math.pi * s)])
    angles = bore_angles()
    cos, sin = np.cos(angles), np.sin(angles)
    eps0, phi0 = _START[0], math.radians(_START[1])
    x, y = pull_back(bore, np.full(len(s), eps0 * math.sin(phi0)), np.full(len(s), -eps0 * math.cos(phi0)), cos, sin)
    n = len(s)
    force, d_force, min_film = np.zeros((n, 2)), np.zeros((n, 2, 4)), np.zeros(n)
    free = None
    # Nested iteration: the sharp film's equilibrium on the coarser grids in turn, then the finest grid's film
    # (smoothed, sharp or Gumbel) from there (the sharp film's own equilibrium on the finest grid first, before
    # the smoothed one, cost 16 % more solves there for the same answer, within 1e-8). A bearing leaves a grid's
    # iteration once converged (its last loads are at its converged position): most need a few steps, a few many.
    stages = [(grid, None) for grid in _GRIDS[:-1]] + [(_GRIDS[-1], smoothing)]
    for k, (grid, smooth) in enumerate(stages):
        if free is not None and free.shape[1] < len(grid.cos):
            free = np.repeat(free, len(grid.cos) // free.shape[1], axis=1)
        tolerance = TOLERANCE if k == len(stages) - 1 else _COARSE_TOLERANCE
        start = None
        done, todo = np.zeros(n, dtype=bool), np.arange(n)
        for steps in range(1, _NEWTON_STEPS + 1):
            f, df, h, fr, pt = _loads(
                grid,
                bore[todo],
                x[todo],
                y[todo],
                alpha[todo],
                None if free is None else free[todo],
                smooth,
                None if start is None else start[todo],
                gumbel,
            )
            if free is None or free.shape != (n, fr.shape[1]):
                free = np.zeros((n, fr.shape[1]), dtype=bool)
            if start is None:
                start = np.zeros((n, pt.shape[1]))
            force[todo], d_force[todo], min_film[todo], free[todo], start[todo] = f, df, h, fr, pt
            residual = f - target[todo]
            now = np.linalg.norm(residual, axis=1) < tolerance * target[todo, 1]
            done[todo[now]] = True
            if now.all() or steps == _NEWTON_STEPS:
                break
            todo, residual, df = todo[~now], residual[~now], df[~now]
            dq = -np.linalg.solve(df[:, :, :2], residual[..., None])[..., 0]
            scale = np.minimum(1.0, _MAX_STEP / np.maximum(np.linalg.norm(dq, axis=1), 1e-300))
            x[todo], y[todo] = pull_back(bore[todo], x[todo] + scale * dq[:, 0], y[todo] + scale * dq[:, 1], cos, sin)
    size = np.linalg.norm(force, axis=1)
    d = -d_force / size[:, None, None]  # K̄ = −∂f/∂X / |f|, C̄ = −∂f/∂(Ẋ/ω) / |f| at |f| = W
    stiffness = np.column_stack([d[:, 0, 0], d[:, 0, 1], d[:, 1, 0], d[:, 1, 1]])
    damping = np.column_stack([d[:, 0, 2], d[:, 0, 3], d[:, 1, 2], d[:, 1, 3]])
    return FilmEquilibrium(
        eccentricity_ratio=np.hypot(x, y),
        attitude_angle_deg=np.degrees(np.arctan2(x, -y)),
        stiffness=stiffness,
        damping=damping,
        min_film=min_film,
        converged=done,
        newton_steps=steps,
    )


def loads(
    bore: np.ndarray,
    length_to_diameter: np.ndarray,
    x: np.ndarray,
    y: np.ndarray,
    smoothing: float | None = SMOOTHING,
    cavitation: str = "reynolds",
) -> tuple[np.ndarray, np.ndarray]:
    """The film's force and its derivatives at given positions (no equilibrium), on the finest grid.

    Returns ``force`` (n, 2) = −∮ P (cos θ, sin θ) dθ (the film force on the rotor over 5 μ ω R³ L / F²) and
    ``d_force`` (n, 2, 4), its derivatives with respect to (x, y, ẋ / ω, ẏ / ω) / F. Positions X = x / F.
    """
    bore = np.asarray(bore, dtype=float)
    ld = np.asarray(length_to_diameter, dtype=float)
    force, d_force, _, _, _ = _loads(
        _GRIDS[-1],
        bore,
        np.asarray(x, float),
        np.asarray(y, float),
        2.5 / ld**2,
        None,
        None if cavitation == "gumbel" else smoothing,
        gumbel=cavitation == "gumbel",
    )
    return force, d_force
