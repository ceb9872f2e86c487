"""The film with n axial Galerkin terms, one bearing at a time: the reference a richer base film is measured by.

Why it exists: the general surrogate corrects the one-term film of :mod:`.galerkin_film`, whose single axial
shape (1 − ζ²) lifts a cavitated dip all at once where the real film lifts it off the mid-plane first; its
worst hidden point is there (docs/surrogates-general.md, "A better film as the base?"). This module answers
how much closer more axial terms get, before anything is batched: ``benchmarks/galerkin_terms.py`` measures it
on hidden points. It is not used by the surrogate: batched as it stands, four terms would cost more than the
solver (docs/surrogates-general.md, the same section).

Model (thin film, the bore's deviation given as for :mod:`.galerkin_film`; docs/conventions.md frame and
signs). With H(θ) = 1 + δ(θ) − X cos θ − Y sin θ, ζ = 2 z / L and the pressure in units of μ ω R² / F²,

    p(θ, ζ) = (1 − ζ²) Σₖ Pₖ(θ) Bₖ(ζ²),   Bₖ the Bernstein polynomials of degree n − 1,  Pₖ ≥ 0,

and the Galerkin projection of Reynolds' equation on each term gives, with M_ij = ∫ φᵢ φⱼ dζ,
S_ij = ∫ φᵢ' φⱼ' dζ, b_i = ∫ φᵢ dζ (φₖ = (1 − ζ²) Bₖ(ζ²)),

    Σⱼ M_ij ∂θ(H³ ∂θPⱼ) − (D/L)² S_ij H³ Pⱼ = 6 b_i (∂θH + 2 ∂τH).

n = 1 is the one-term film (its P is 7.5 times this P₁). Pₖ ≥ 0 for every k is sufficient for p ≥ 0; for
n ≤ 2 it is also necessary, for n ≥ 3 it is a slightly smaller cone. Reynolds cavitation is then the
complementarity P ≥ 0, A P − b ≥ 0, Pᵀ(A P − b) = 0 with A the discretized (symmetric positive definite)
operator, solved by a primal-dual active set with sparse solves — why hand-written: SciPy has no
complementarity solver, and the active set is the method :mod:`.galerkin_film` uses. The film force on the
rotor is f = −(μ ω R³ L / (2 F²)) Σₖ bₖ ∮ Pₖ (cos θ, sin θ) dθ; the equilibrium under a downward load W by
Newton on (X, Y); K̄ = K F / W and C̄ = C F ω / W by central differences.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from math import comb

import numpy as np
import scipy.sparse as sp
from numpy.polynomial import legendre
from numpy.polynomial import polynomial as poly
from scipy.sparse.linalg import spsolve

from ..errors import InvalidParameterError
from .galerkin_film import BORE_SAMPLES, MIN_FILM, N_THETA, bore_angles

#: Relative force residual at which the equilibrium is converged.
TOLERANCE = 1e-9
_ACTIVE_SET_STEPS = 80
_NEWTON_STEPS = 40
_MAX_STEP = 0.1  # of the clearance per Newton step
_DIFFERENCE = 1e-6  # of the clearance (and of ωF for the velocities): central-difference step
_STEP = 2.0 * math.pi / N_THETA
_ANGLES = bore_angles()
_COS, _SIN = np.cos(_ANGLES[0::2]), np.sin(_ANGLES[0::2])
_COS_HALF, _SIN_HALF = np.cos(_ANGLES[1::2]), np.sin(_ANGLES[1::2])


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
    the attitude angle in degrees from the load line.
    """

    eccentricity_ratio: float
    attitude_angle_deg: float
    stiffness: np.ndarray
    damping: np.ndarray
    min_film: float
    newton_steps: int


class _Film:
    """One bearing's n-term film: the force at a position and velocity."""

    def __init__(self, bore: np.ndarray, length_to_diameter: float, terms: int) -> None:
        self.bore, self.terms = bore, terms
        self.kappa = 1.0 / length_to_diameter**2
        self.mass, self.stiff, self.weights = axial_basis(terms)

    def film(self, x: float, y: float) -> np.ndarray:
        return 1.0 + self.bore[0::2] - x * _COS - y * _SIN

    def force(self, x: float, y: float, x_dot: float = 0.0, y_dot: float = 0.0) -> np.ndarray:
        """Σₖ bₖ ∮ Pₖ (cos θ, sin θ) dθ at (X, Y) and (Ẋ, Ẏ) / ω (the force on the rotor is −(μωR³L/2F²) times it)."""
        film = self.film(x, y)
        half = 1.0 + self.bore[1::2] - x * _COS_HALF - y * _SIN_HALF
        g, g_before = half**3, np.roll(half**3, 1)
        n = N_THETA
        ring = sp.diags([g + g_before, -g[:-1], -g_before[1:]], [0, 1, -1], shape=(n, n), format="csr")
        ring = ring + sp.csr_matrix(([-g[-1], -g_before[0]], ([n - 1, 0], [0, n - 1])), shape=(n, n))
        operator = sp.kron(ring, self.mass) + self.kappa * sp.kron(sp.diags(film**3 * _STEP**2), self.stiff)
        operator = operator.tocsr()
        wedge = (half - np.roll(half, 1)) / _STEP
        squeeze = -(x_dot * _COS + y_dot * _SIN)
        rhs = np.kron(-6.0 * (wedge + 2.0 * squeeze) * _STEP**2, self.weights)
        free = np.repeat(wedge + 2.0 * squeeze < 0.0, self.terms)  # start: the converging wedge
        for _ in range(_ACTIVE_SET_STEPS):
            p = np.zeros_like(rhs)
            index = np.flatnonzero(free)
            if index.size:
                p[index] = spsolve(operator[index][:, index].tocsc(), rhs[index])
            new = np.where(free, p > 0.0, operator @ p - rhs < 0.0)
            if np.array_equal(new, free):
                break
            free = new
        else:
            raise ArithmeticError("the n-term film's cavitation boundary did not settle")
        axial = p.reshape(n, self.terms) @ self.weights
        return _STEP * np.array([axial @ _COS, axial @ _SIN])


def equilibrium(
    bore: np.ndarray,
    length_to_diameter: float,
    sommerfeld: float,
    terms: int = 4,
    start: tuple[float, float] = (0.2, -0.3),
) -> TermsEquilibrium:
    """The n-term film's equilibrium of one bearing and its K̄, C̄.

    ``bore``: (R_o(θ) − R_o) / F at :func:`~.galerkin_film.bore_angles` (:data:`~.galerkin_film.BORE_SAMPLES`
    values); L / D > 0; S = μ ω L R³ / (π W F²) > 0; ``start`` (X, Y) = (x, y) / F. Raises
    :class:`ArithmeticError` where Newton does not converge: no answer that is not an equilibrium.
    """
    bore = np.asarray(bore, dtype=float)
    if bore.shape != (BORE_SAMPLES,) or not np.all(np.isfinite(bore)):
        raise InvalidParameterError(f"bore must be {BORE_SAMPLES} finite values")
    if not (length_to_diameter > 0 and sommerfeld > 0):
        raise InvalidParameterError("length_to_diameter and sommerfeld must be > 0")
    film = _Film(bore, float(length_to_diameter), terms)
    target = np.array([0.0, -2.0 / (math.pi * sommerfeld)])  # Σ bₖ ∮ Pₖ (cos, sin) under the load W
    q = np.asarray(start, dtype=float)
    if film.film(*q).min() < MIN_FILM:
        raise InvalidParameterError(f"start {tuple(start)} leaves a film thinner than {MIN_FILM} F")

    def jacobian(q: np.ndarray) -> np.ndarray:
        h = _DIFFERENCE
        return np.column_stack(
            [(film.force(*(q + e)) - film.force(*(q - e))) / (2 * h) for e in (np.array([h, 0.0]), np.array([0.0, h]))]
        )

    for steps in range(1, _NEWTON_STEPS + 1):
        residual = film.force(*q) - target
        if np.linalg.norm(residual) < TOLERANCE * abs(target[1]):
            newton_steps = steps
            break
        dq = -np.linalg.solve(jacobian(q), residual)
        dq *= min(1.0, _MAX_STEP / max(float(np.linalg.norm(dq)), 1e-300))
        for _ in range(30):  # pulled back while the film would be thinner than MIN_FILM
            if film.film(*(q + dq)).min() >= MIN_FILM:
                break
            dq *= 0.5
        q = q + dq
    else:
        raise ArithmeticError(f"the n-term film found no equilibrium in {_NEWTON_STEPS} Newton steps")
    load = abs(target[1])
    h = _DIFFERENCE
    # f = −c Σ bₖ ∮ Pₖ (cos, sin) and W = c |target|: K̄ = −∂f/∂X / W = ∂(Σ…)/∂X / |target|.
    stiffness = jacobian(q) / load
    damping = (
        np.column_stack(
            [(film.force(*q, *e) - film.force(*q, *(-e))) / (2 * h) for e in (np.array([h, 0.0]), np.array([0.0, h]))]
        )
        / load
    )
    return TermsEquilibrium(
        eccentricity_ratio=float(math.hypot(*q)),
        attitude_angle_deg=float(math.degrees(math.atan2(q[0], -q[1]))),
        stiffness=stiffness.reshape(-1),
        damping=damping.reshape(-1),
        min_film=float(film.film(*q).min()),
        newton_steps=newton_steps,
    )
