"""Modal analysis per speed with ROSS's rotor matrices, and what a stability study reads from it.

:func:`campbell` solves ROSS's state matrix (``Rotor.A``: its M, K(Ω), C(Ω), G; dense eigen solve) at each
analysis speed and keeps the ``modes`` lowest damped *lateral* modes (ROSS 2.x elements carry axial and
torsional degrees of freedom too). :func:`critical_speeds` finds where a forward mode's damped natural
frequency crosses the 1× line; :func:`stability_threshold` where the smallest log decrement changes sign.
Both interpolate linearly between analysis speeds, so their resolution is the speed grid's.

ROSS evaluates each bearing's K and C at the rotor speed (the film has no inertia, so the coefficients do
not depend on the whirl frequency); the speeds asked here must lie within the speeds at which the
coefficients were computed (:func:`check_within`): ROSS's spline would extrapolate them silently.
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.linalg as la

from .._checks import readonly
from ..errors import InvalidParameterError

WHIRL_NAMES = {"Forward": "forward", "Backward": "backward", "Mixed": "mixed"}
#: ROSS mode types kept (its 6-dof elements also give axial and torsional modes).
LATERAL = "Lateral"
#: Share of an eigenvector's norm in the lateral dofs (x, y, α, β) for a mode to count as lateral. ROSS's own
#: classification lets through the axial and torsional rigid-body modes of a rotor without axial or torsional
#: support: with stiff elements they come out of the dense solve at a few rad/s instead of 0, with log
#: decrements of ±1e-7 that would fake a stability threshold (seen on a near-rigid Jeffcott rotor). Lateral,
#: axial and torsional motions are uncoupled in the linear model, so a real mode has a share of 1 or 0.
MIN_LATERAL_SHARE = 0.9
#: ``Rotor.run_modal`` drops eigenvalues with |λ| ≤ 0.1 rad/s (rigid-body modes); so does this module.
ROSS_ZERO_EIGENVALUE = 0.1


def check_within(speeds: Sequence[float], available: Sequence[float], what: str = "analysis speed") -> None:
    """Refuse a speed outside [min, max] of the speeds at which the bearing coefficients exist (rad/s)."""
    lo, hi = float(np.min(available)), float(np.max(available))
    bad = [float(s) for s in np.atleast_1d(speeds) if not lo <= float(s) <= hi]
    if bad:
        raise InvalidParameterError(
            f"{what} must be in [{lo:g}, {hi:g}] rad/s, the speeds at which the bearing coefficients exist "
            f"(ROSS would extrapolate them); got {bad[0]:g}"
        )


@dataclass(frozen=True, eq=False)
class ModeSet:
    """The kept modes at one speed: damped frequency wd (rad/s), undamped wn (rad/s), log decrement,
    whirl ("forward" | "backward" | "mixed"), and per mode the normalized major-axis amplitude of the orbit
    at each node (shape (modes, n_nodes), max 1)."""

    speed: float
    damped: np.ndarray
    undamped: np.ndarray
    log_decrement: np.ndarray
    whirl: tuple[str, ...]
    amplitude: np.ndarray


def one_blas_thread():
    """One BLAS thread for a block of small dense eigen solves: on a 2-core machine under load, a 156 × 156
    ``eig`` took 0.63 s wall with the default threads and 0.06 s with one (measured). Set once around a loop:
    entering the limit costs more than one solve."""
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # pragma: no cover - threadpoolctl comes with the data extra
        return contextlib.nullcontext()
    return threadpool_limits(limits=1, user_api="blas")


def _lateral_share(vector: np.ndarray, number_dof: int) -> float:
    """‖(x, y, α, β)‖ / ‖vector‖ over every node (dofs x, y, z, α, β, θ per node in ROSS 2.x)."""
    if number_dof != 6:
        return 1.0
    v = np.abs(np.asarray(vector))
    total = np.linalg.norm(v)
    lateral = np.linalg.norm(np.concatenate([v[k::6] for k in (0, 1, 3, 4)]))
    return float(lateral / total) if total > 0 else 0.0


def _whirl_and_axis(displacement: np.ndarray, number_dof: int) -> tuple[str, np.ndarray]:
    """Whirl of one mode and the orbit's semi-major axis at each node, as ROSS's ``Orbit`` defines them.

    With u, v the complex x, y amplitudes at a node, the orbit turns forward (with the rotor) where
    Im(ū v) < 0 (ROSS: 0 < arg v − arg u < π is backward); a mode is forward or backward when every node
    agrees, mixed otherwise. The semi-major axis is √λ_max(T Tᵀ), T = [[Re u, −Im u], [Re v, −Im v]].
    """
    u = displacement[0::number_dof]
    v = displacement[1::number_dof]
    sense = np.imag(np.conj(u) * v)
    whirl = "forward" if np.all(sense < 0) else "backward" if np.all(sense >= 0) else "mixed"
    # λ_max of the 2×2 symmetric T Tᵀ in closed form.
    a = u.real**2 + u.imag**2
    c = v.real**2 + v.imag**2
    b = u.real * v.real + u.imag * v.imag
    major = np.sqrt(0.5 * (a + c) + np.sqrt(0.25 * (a - c) ** 2 + b**2))
    return whirl, major


def modes_at(rotor: Any, speed: float, modes: int) -> ModeSet:
    """The ``modes`` lowest damped lateral modes of the ROSS ``rotor`` at ``speed`` (rad/s).

    The eigenvalues of ROSS's state matrix ``rotor.A(speed)`` (its M, K(Ω), C(Ω), G assembled by ROSS),
    filtered and sorted as ``Rotor.run_modal`` does (|λ| > 0.1, positive damped frequency, lowest first),
    without building ROSS's ``Shape`` objects, which cost most of ``run_modal``'s time (tested to give
    ROSS's own frequencies, log decrements and whirl).
    """
    evalues, evectors = la.eig(rotor.A(speed=speed))
    ndof, number_dof = rotor.ndof, rotor.number_dof
    candidates = np.flatnonzero((np.abs(evalues) > ROSS_ZERO_EIGENVALUE) & (evalues.imag > 0))
    candidates = candidates[np.argsort(evalues.imag[candidates], kind="stable")]
    keep = [i for i in candidates if _lateral_share(evectors[:ndof, i], number_dof) > MIN_LATERAL_SHARE][:modes]
    if len(keep) < modes:
        raise InvalidParameterError(
            f"analysis.modes must be at most {len(keep)} for this rotor (its underdamped lateral modes at "
            f"{speed:g} rad/s); got {modes}"
        )
    lam = evalues[keep]
    wn = np.abs(lam)
    zeta = -lam.real / wn
    with np.errstate(invalid="ignore", divide="ignore"):
        log_dec = 2 * np.pi * zeta / np.sqrt(1 - zeta**2)
    whirls, amplitude = [], []
    for i in keep:
        whirl, major = _whirl_and_axis(evectors[:ndof, i], number_dof)
        whirls.append(whirl)
        amplitude.append(major / major.max() if major.max() > 0 else major)
    return ModeSet(
        speed=float(speed),
        damped=readonly(lam.imag),
        undamped=readonly(wn),
        log_decrement=readonly(log_dec),
        whirl=tuple(whirls),
        amplitude=readonly(amplitude),
    )


@dataclass(frozen=True, eq=False)
class Campbell:
    """Damped natural frequencies (rad/s), log decrements and whirl per speed, shapes (n_speeds, modes)."""

    speeds: np.ndarray
    damped: np.ndarray
    log_decrement: np.ndarray
    whirl: tuple[tuple[str, ...], ...]
    eigen_solves: int

    @property
    def min_log_decrement(self) -> np.ndarray:
        """Smallest log decrement of the kept modes at each speed, (n_speeds,)."""
        return self.log_decrement.min(axis=1)


def campbell(rotor: Any, speeds: Sequence[float], modes: int) -> Campbell:
    """Run :func:`modes_at` at every speed (rad/s)."""
    sets = [modes_at(rotor, s, modes) for s in speeds]
    return Campbell(
        speeds=readonly(speeds),
        damped=readonly([m.damped for m in sets]),
        log_decrement=readonly([m.log_decrement for m in sets]),
        whirl=tuple(m.whirl for m in sets),
        eigen_solves=len(sets),
    )


def critical_speeds(table: Campbell) -> list[dict[str, Any]]:
    """Where a forward mode crosses the 1× line: wd_j(Ω) = Ω, linear between analysis speeds.

    Modes are followed by their rank (j-th lowest damped frequency): the j-th lowest of continuous curves is
    continuous, so each crossing of a rank curve is a crossing of some mode, whichever mode holds that rank
    there. A crossing counts when the mode is forward at either end of the interval. Returns, sorted by
    speed, ``{"speed": rad/s, "mode": j, "log_decrement": at the crossing, "amplification_factor": π / δ}``.
    """
    s, wd, ld = table.speeds, table.damped, table.log_decrement
    found = []
    for j in range(wd.shape[1]):
        f = wd[:, j] - s
        for i in range(len(s) - 1):
            if f[i] == 0.0 or f[i] * f[i + 1] < 0.0:
                forward = table.whirl[i][j] == "forward" or table.whirl[i + 1][j] == "forward"
                if not forward:
                    continue
                t = f[i] / (f[i] - f[i + 1])
                log_dec = float(ld[i, j] + t * (ld[i + 1, j] - ld[i, j]))
                found.append(
                    {
                        "speed": float(s[i] + t * (s[i + 1] - s[i])),
                        "mode": j,
                        "log_decrement": log_dec,
                        "amplification_factor": amplification_factor(log_dec),
                    }
                )
    return sorted(found, key=lambda c: c["speed"])


def stability_threshold(table: Campbell) -> tuple[float | None, str]:
    """The lowest speed at which the smallest log decrement turns negative (rad/s), and a one-line verdict.

    None with "stable over ..." when every kept mode is damped at every speed, and None with "unstable at
    the lowest analysis speed ..." when the threshold lies below the speed range.
    """
    s, d = table.speeds, table.min_log_decrement
    if d[0] < 0.0:
        return None, f"unstable at the lowest analysis speed {s[0]:g} rad/s: the threshold lies below the range"
    for i in range(len(s) - 1):
        if d[i + 1] < 0.0:
            t = d[i] / (d[i] - d[i + 1])
            speed = float(s[i] + t * (s[i + 1] - s[i]))
            return speed, f"threshold at {speed:.6g} rad/s ({speed * 30.0 / math.pi:.6g} rpm)"
    return None, f"stable over {s[0]:g}…{s[-1]:g} rad/s (every kept mode has a positive log decrement)"


#: API 684: a mode whose amplification factor is below 2.5 is critically damped and needs no separation margin.
API684_MIN_AMPLIFICATION = 2.5


def amplification_factor(log_decrement: float) -> float:
    """AF ≈ π / δ, the peak response amplification of a mode with log decrement δ (API 684's estimate for
    light damping); infinite for δ ≤ 0."""
    return math.pi / log_decrement if log_decrement > 0 else math.inf


def needs_margin(critical: dict[str, Any]) -> bool:
    """Whether a critical speed (from :func:`critical_speeds`) is one API 684's separation margin applies to:
    amplification factor ≥ 2.5."""
    return critical["amplification_factor"] >= API684_MIN_AMPLIFICATION


def separation_margins(criticals: Sequence[float], running_speed: float) -> list[float]:
    """|Ω_c − Ω_run| / Ω_run for each critical speed (API 684 compares it with a required margin)."""
    return [abs(c - running_speed) / running_speed for c in criticals]
