"""The film with n axial Galerkin terms, one bearing at a time: the reference a richer base film is measured by.

Why it exists: the general surrogate corrects the one-term film of :mod:`.galerkin_film`, whose single axial
shape (1 − ζ²) lifts a cavitated dip all at once where the real film lifts it off the mid-plane first; its
worst hidden point is there (docs/surrogates-general.md, "A better film as the base?"). This module answers
how much closer more axial terms get, before anything is batched: ``benchmarks/galerkin_terms.py`` measures it
on hidden points. It is not used by the surrogate: four terms cost about 45 ms of CPU a bearing sharp, 90 ms
smoothed, more than the solver (docs/surrogates-general.md, the same section).

Model (thin film, the bore's deviation given as for :mod:`.galerkin_film`; docs/conventions.md frame and
signs). With H(θ) = 1 + δ(θ) − X cos θ − Y sin θ, ζ = 2 z / L and the pressure in units of μ ω R² / F²,

    p(θ, ζ) = (1 − ζ²) Σₖ Pₖ(θ) Bₖ(ζ²),   Bₖ the Bernstein polynomials of degree n − 1,  Pₖ ≥ 0,

and the Galerkin projection of Reynolds' equation on each term gives, with M_ij = ∫ φᵢ φⱼ dζ,
S_ij = ∫ φᵢ' φⱼ' dζ, b_i = ∫ φᵢ dζ (φₖ = (1 − ζ²) Bₖ(ζ²)),

    Σⱼ M_ij ∂θ(H³ ∂θPⱼ) − (D/L)² S_ij H³ Pⱼ = 6 b_i (∂θH + 2 ∂τH).

n = 1 is the one-term film (its P is 7.5 times this P₁). Pₖ ≥ 0 for every k is sufficient for p ≥ 0; for
n ≤ 2 it is also necessary, for n ≥ 3 it is a slightly smaller cone. Reynolds cavitation is then the
complementarity P ≥ 0, A P − b ≥ 0, Pᵀ(A P − b) = 0 with A the discretized (symmetric positive definite)
operator, solved by a primal-dual active set with sparse LU factorizations — why hand-written: SciPy has no
complementarity solver, and the active set is the method :mod:`.galerkin_film` uses. Or, with ``smoothing``,
the one-term film's smoothed complementarity (Fischer–Burmeister) on every term, in variables scaled so that
n = 1 gives that film's equations. The film force on the rotor is
f = −(μ ω R³ L / (2 F²)) Σₖ bₖ ∮ Pₖ (cos θ, sin θ) dθ; the equilibrium under a downward load W by Newton on
(X, Y); K̄ = K F / W and C̄ = C F ω / W by implicit differentiation at the solution (the active set, or the
smoothed equations' weights, held), from the factorization the solution ended with.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from math import comb

import numpy as np
import scipy.sparse as sp
from numpy.polynomial import legendre
from numpy.polynomial import polynomial as poly
from scipy.sparse.linalg import splu

from ..errors import InvalidParameterError
from .galerkin_film import BORE_SAMPLES, MIN_FILM, Grid, fischer_burmeister

#: Relative force residual at which the equilibrium is converged.
TOLERANCE = 1e-9
_ACTIVE_SET_STEPS = 80
_SMOOTH_STEPS = 60
_NEWTON_STEPS = 40
_MAX_STEP = 0.1  # of the clearance per Newton step
#: Node strides a film may take: every node of :mod:`.galerkin_film`'s finest grid (360), every second or fourth.
STRIDES = (1, 2, 4)


def axial_basis(terms: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """M_ij = ∫ φᵢ φⱼ, S_ij = ∫ φᵢ' φⱼ' and b_i = ∫ φᵢ over −1 ≤ ζ ≤ 1 of φₖ = (1 − ζ²) Bₖ(ζ²), k < ``terms``.

    Exact: Gauss–Legendre with enough points for the products' degree.
    """
    if not (isinstance(terms, int) and 1 <= terms <= 8):
        raise InvalidParameterError(f"terms must be an integer in 1..8; got {terms!r}")
    zeta, weight = legendre.leggauss(2 * terms + 2)
    degree = terms - 1
    shapes, slopes = [], []
    for k in range(terms):
        coefficients = comb(degree, k) * poly.polymul(
            poly.polymul(poly.polypow([0.0, 0.0, 1.0], k), poly.polypow([1.0, 0.0, -1.0], degree - k)),
            [1.0, 0.0, -1.0],
        )
        shapes.append(poly.polyval(zeta, coefficients))
        slopes.append(poly.polyval(zeta, poly.polyder(coefficients)))
    shape, slope = np.array(shapes), np.array(slopes)
    return shape @ (weight[:, None] * shape.T), slope @ (weight[:, None] * slope.T), shape @ weight


@dataclass(frozen=True)
class TermsEquilibrium:
    """The n-term film's equilibrium of one bearing under a downward load.

    ``stiffness`` K̄ = K F / W and ``damping`` C̄ = C F ω / W, entries xx, xy, yx, yy; ``min_film`` h_min / F;
    the attitude angle in degrees from the load line; ``solves`` the sparse factorizations it took.
    """

    eccentricity_ratio: float
    attitude_angle_deg: float
    stiffness: np.ndarray
    damping: np.ndarray
    min_film: float
    newton_steps: int
    solves: int = 0


def smoothed_scales(
    mass: np.ndarray, stiff: np.ndarray, weights: np.ndarray, kappa: np.ndarray, step: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The variables the smoothed complementarity is taken in, per term: P'ₖ = Pₖ / cₖ, λ'ₖ = λₖ / dₖ with
    dₖ = 6 bₖ, cₖ = dₖ / M_kk, and κₖ = A's diagonal on an even film, 2 + (D/L)² S_kk / M_kk Δθ² (for n = 1
    exactly the one-term film's equations). Returns (c, d, κ); κ has the shape of ``kappa`` = (D/L)² with a
    last axis of terms."""
    d = 6.0 * weights
    ratio = np.diag(stiff) / np.diag(mass)
    return d / np.diag(mass), d, 2.0 + kappa[..., None] * ratio * step**2


def _ring(g: np.ndarray) -> sp.csr_matrix:
    """The periodic ring −∂θ(g ∂θ ·) (times Δθ²) with g at the half nodes after each node."""
    n = len(g)
    g_before = np.roll(g, 1)
    ring = sp.diags([g + g_before, -g[:-1], -g_before[1:]], [0, 1, -1], shape=(n, n), format="csr")
    return ring + sp.csr_matrix(([-g[-1], -g_before[0]], ([n - 1, 0], [0, n - 1])), shape=(n, n))


class _Film:
    """One bearing's n-term film: the force at a position and its derivatives, the last state kept.

    The derivatives are implicit: with the active set (or the smoothed equations' weights) of the solution
    held, dP/dq = J⁻¹ (∂b/∂q − ∂A/∂q P), from the factorization the solution ended with. Each call starts from
    the last call's active set and pressure: the Newton steps of the equilibrium move them little.
    """

    def __init__(
        self, bore: np.ndarray, length_to_diameter: float, terms: int, smoothing: float | None, stride: int = 1
    ) -> None:
        self.terms, self.smoothing = terms, smoothing
        grid = Grid.of(stride)
        self.bore_nodes, self.bore_half = bore[grid.nodes], bore[grid.half]
        self.cos, self.sin, self.cos_half, self.sin_half = grid.cos, grid.sin, grid.cos_half, grid.sin_half
        self.step = step = grid.step
        n_nodes = len(self.cos)
        self.kappa = 1.0 / length_to_diameter**2
        self.mass, self.stiff, self.weights = axial_basis(terms)
        # The force functional Σₖ bₖ ∮ Pₖ (cos θ, sin θ) dθ.
        self.functional = step * np.vstack([np.kron(self.cos, self.weights), np.kron(self.sin, self.weights)])
        scales = smoothed_scales(self.mass, self.stiff, self.weights, np.asarray(self.kappa), step)
        self.p_scale, self.l_scale, self.diag_scale = (np.tile(v, n_nodes) for v in scales)
        self.free: np.ndarray | None = None
        self.p: np.ndarray | None = None
        self.solves = 0

    def film(self, x: float, y: float) -> np.ndarray:
        return 1.0 + self.bore_nodes - x * self.cos - y * self.sin

    def _system(self, x: float, y: float, x_dot: float, y_dot: float):
        film, step = self.film(x, y), self.step
        half = 1.0 + self.bore_half - x * self.cos_half - y * self.sin_half
        operator = sp.kron(_ring(half**3), self.mass) + self.kappa * sp.kron(sp.diags(film**3 * step**2), self.stiff)
        source = (half - np.roll(half, 1)) / step - 2.0 * (x_dot * self.cos + y_dot * self.sin)  # ∂θH + 2 ∂τH
        return film, half, operator.tocsr(), np.kron(-6.0 * source * step**2, self.weights), source

    def _sharp(self, operator: sp.csr_matrix, rhs: np.ndarray, source: np.ndarray):
        """Primal-dual active set from the last call's set (first: the converging wedge); P and its LU."""
        free = self.free if self.free is not None else np.repeat(source < 0.0, self.terms)
        for _ in range(_ACTIVE_SET_STEPS):
            p = np.zeros_like(rhs)
            index = np.flatnonzero(free)
            lu = None
            if index.size:  # a fully cavitated film has nothing to factorize
                lu = splu(operator[index][:, index].tocsc())
                self.solves += 1
                p[index] = lu.solve(rhs[index])
            new = np.where(free, p > 0.0, operator @ p - rhs < 0.0)
            if np.array_equal(new, free):
                self.free = free
                return p, index, lu
            free = new
        raise ArithmeticError("the n-term film's cavitation boundary did not settle")

    def _smoothed(self, operator: sp.csr_matrix, rhs: np.ndarray, p: np.ndarray):
        """Newton on the Fischer–Burmeister equations from P; P, the row weight of A and of the identity."""
        for _ in range(_SMOOTH_STEPS):
            residual, d_kp, d_lam, converged = fischer_burmeister(
                self.diag_scale * p / self.p_scale, (operator @ p - rhs) / self.l_scale, self.smoothing, self.step
            )
            w_identity = self.diag_scale * d_kp / self.p_scale
            w_operator = d_lam / self.l_scale
            jacobian = (sp.diags(w_operator) @ operator + sp.diags(w_identity)).tocsc()
            lu = splu(jacobian)
            self.solves += 1
            if np.all(converged):
                return p, w_operator, lu
            p = p - lu.solve(residual)
        raise ArithmeticError("the smoothed n-term film did not converge")

    def loads(self, x: float, y: float, x_dot: float = 0.0, y_dot: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """Σₖ bₖ ∮ Pₖ (cos θ, sin θ) dθ at (X, Y) and (Ẋ, Ẏ) / ω (the force on the rotor is −(μωR³L/2F²) times
        it), shape (2,), and its derivatives with respect to (X, Y, Ẋ/ω, Ẏ/ω), shape (2, 4)."""
        film, half, operator, rhs, source = self._system(x, y, x_dot, y_dot)
        if self.smoothing is None:
            p, index, lu = self._sharp(operator, rhs, source)
            weight = np.zeros_like(rhs)
            weight[index] = 1.0
        else:
            start = self.p
            if start is None:  # from the sharp film, which is close to the smoothed one
                start, _, _ = self._sharp(operator, rhs, source)
            p, weight, lu = self._smoothed(operator, rhs, start)
            index = np.arange(len(rhs))
        self.p = p
        columns, step = [], self.step
        for cos, sin in ((self.cos_half, self.cos), (self.sin_half, self.sin)):
            d_operator = sp.kron(_ring(-3.0 * half**2 * cos), self.mass) + self.kappa * sp.kron(
                sp.diags(-3.0 * film**2 * sin * step**2), self.stiff
            )
            d_wedge = (np.roll(cos, 1) - cos) / step
            columns.append(np.kron(-6.0 * d_wedge * step**2, self.weights) - d_operator @ p)
        for trig in (self.cos, self.sin):  # the squeeze: b gains −12 ∂τH Δθ² bₖ, ∂τH = −(Ẋ cos θ + Ẏ sin θ)
            columns.append(np.kron(12.0 * trig * step**2, self.weights))
        right = weight[:, None] * np.column_stack(columns)
        dp = np.zeros_like(right)
        if index.size:
            dp[index] = lu.solve(right[index])
        return self.functional @ p, self.functional @ dp


def equilibrium(
    bore: np.ndarray,
    length_to_diameter: float,
    sommerfeld: float,
    terms: int = 4,
    start: tuple[float, float] = (0.2, -0.3),
    smoothing: float | None = None,
    stride: int = 1,
) -> TermsEquilibrium:
    """The n-term film's equilibrium of one bearing and its K̄, C̄.

    ``bore``: (R_o(θ) − R_o) / F at :func:`~.galerkin_film.bore_angles` (:data:`~.galerkin_film.BORE_SAMPLES`
    values); L / D > 0; S = μ ω L R³ / (π W F²) > 0; ``start`` (X, Y) = (x, y) / F; ``smoothing`` None for the
    sharp Reynolds condition, else the width of the smoothed complementarity in film-slope units, as in
    :mod:`.galerkin_film` (its :data:`~.galerkin_film.SMOOTHING` gives the one-term film's equations at
    n = 1); ``stride`` one of :data:`STRIDES`: the film on every, every second or every fourth node of the
    finest grid (360, 180 or 90 nodes). Raises :class:`ArithmeticError` where Newton does not converge: no
    answer that is not an equilibrium.
    """
    bore = np.asarray(bore, dtype=float)
    if bore.shape != (BORE_SAMPLES,) or not np.all(np.isfinite(bore)):
        raise InvalidParameterError(f"bore must be {BORE_SAMPLES} finite values")
    if not (length_to_diameter > 0 and sommerfeld > 0):
        raise InvalidParameterError("length_to_diameter and sommerfeld must be > 0")
    if smoothing is not None and not smoothing > 0:
        raise InvalidParameterError(f"smoothing must be > 0 (film-slope units) or None; got {smoothing!r}")
    if stride not in STRIDES:
        raise InvalidParameterError(f"stride must be one of {list(STRIDES)}; got {stride!r}")
    film = _Film(bore, float(length_to_diameter), terms, smoothing, stride)
    target = np.array([0.0, -2.0 / (math.pi * sommerfeld)])  # Σ bₖ ∮ Pₖ (cos, sin) under the load W
    q = np.asarray(start, dtype=float)
    if film.film(*q).min() < MIN_FILM:
        raise InvalidParameterError(f"start {tuple(start)} leaves a film thinner than {MIN_FILM} F")
    newton_steps = 0
    for step in range(1, _NEWTON_STEPS + 1):
        force, derivative = film.loads(*q)
        residual = force - target
        if np.linalg.norm(residual) < TOLERANCE * abs(target[1]):
            newton_steps = step
            break
        dq = -np.linalg.solve(derivative[:, :2], residual)
        dq *= min(1.0, _MAX_STEP / max(float(np.linalg.norm(dq)), 1e-300))
        for _ in range(30):  # pulled back while the film would be thinner than MIN_FILM
            if film.film(*(q + dq)).min() >= MIN_FILM:
                break
            dq *= 0.5
        q = q + dq
    else:
        raise ArithmeticError(f"the n-term film found no equilibrium in {_NEWTON_STEPS} Newton steps")
    # f = −c Σ bₖ ∮ Pₖ (cos, sin) and W = c |target|: K̄ = −∂f/∂X / W = ∂(Σ…)/∂X / |target|.
    d = derivative / abs(target[1])
    return TermsEquilibrium(
        eccentricity_ratio=float(math.hypot(*q)),
        attitude_angle_deg=float(math.degrees(math.atan2(q[0], -q[1]))),
        stiffness=d[:, :2].reshape(-1),
        damping=d[:, 2:].reshape(-1),
        min_film=float(film.film(*q).min()),
        newton_steps=newton_steps,
        solves=film.solves,
    )
