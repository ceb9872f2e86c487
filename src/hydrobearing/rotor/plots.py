"""Rotor figures (PNG): Campbell diagram with log decrements, mode shapes at the running speed, and the
bearing coefficients against speed. Speeds in rpm with rad/s beside them; K in MN/m, C in kN·s/m.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from .analysis import API684_MARGIN, BearingReport, RotorResult
from .modal import Campbell, ModeSet
from .spec import DAMPING_KEYS, STIFFNESS_KEYS, RotorSpec

RPM = 30.0 / math.pi  # rpm per rad/s
MARKERS = {"forward": "^", "backward": "v", "mixed": "o"}


def _pyplot():
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def _rad_axis(ax, which: str = "x") -> None:
    """A secondary axis in rad/s beside an rpm axis."""
    if which == "x":
        sec = ax.secondary_xaxis("top", functions=(lambda r: r / RPM, lambda w: w * RPM))
        sec.set_xlabel("rotor speed, rad/s")
    else:
        sec = ax.secondary_yaxis("right", functions=(lambda r: r / RPM, lambda w: w * RPM))
        sec.set_ylabel("frequency, rad/s")


def _save(fig, path: Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    _pyplot().close(fig)
    return path


def _speed_marks(ax, running: float, threshold: float | None, criticals: Sequence[float]) -> None:
    ax.axvspan(
        running * (1 - API684_MARGIN) * RPM,
        running * (1 + API684_MARGIN) * RPM,
        color="0.85",
        zorder=0,
        label=f"running speed ±{100 * API684_MARGIN:.0f} % (API 684)",
    )
    ax.axvline(running * RPM, color="0.4", lw=1)
    if threshold is not None:
        ax.axvline(threshold * RPM, color="tab:red", ls="--", lw=1.2, label=f"threshold {threshold * RPM:.0f} rpm")
    for k, c in enumerate(criticals):
        ax.axvline(c * RPM, color="tab:green", ls=":", lw=1.2, label="critical speed" if k == 0 else None)


def campbell_figure(
    table: Campbell,
    path: str | Path,
    *,
    running_speed: float,
    threshold: float | None = None,
    criticals: Sequence[float] = (),
    title: str = "",
    band: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None,
) -> Path:
    """Campbell diagram (damped natural frequency vs speed, coloured by log decrement, ▲ forward / ▼ backward,
    with the 1× line) above the log decrement of each mode vs speed.

    ``band``: (speeds, low, high) arrays of shape (n,), (n, modes), (n, modes), rad/s: a sampled 5–95 %
    band of each mode's damped frequency, drawn behind the curves (stochastic studies).
    """
    plt = _pyplot()
    fig, (ax, ax2) = plt.subplots(2, 1, figsize=(8.0, 8.0), sharex=True, gridspec_kw={"height_ratios": [3, 2]})
    s = table.speeds * RPM
    wd = table.damped * RPM
    ld = table.log_decrement
    lim = max(0.05, float(np.nanmax(np.abs(ld))))
    norm = plt.Normalize(-lim, lim)
    if band is not None:
        bs, lo, hi = band
        for j in range(lo.shape[1]):
            ax.fill_between(
                bs * RPM,
                lo[:, j] * RPM,
                hi[:, j] * RPM,
                color="tab:blue",
                alpha=0.18,
                lw=0,
                label="5–95 % of samples" if j == 0 else None,
            )
    for j in range(wd.shape[1]):
        ax.plot(s, wd[:, j], color="0.6", lw=0.8, zorder=1)
        whirl = np.array([w[j] for w in table.whirl])
        for kind, marker in MARKERS.items():
            m = whirl == kind
            if m.any():
                sc = ax.scatter(
                    s[m],
                    wd[m, j],
                    c=ld[m, j],
                    cmap="RdYlGn",
                    norm=norm,
                    marker=marker,
                    s=36,
                    edgecolors="k",
                    linewidths=0.3,
                    zorder=3,
                )
    top = max(float(np.nanmax(wd)), float(s[-1]))
    ax.plot([0, s[-1]], [0, s[-1]], color="k", lw=1, label="1× (synchronous)")
    for kind, marker in MARKERS.items():
        ax.scatter([], [], marker=marker, color="0.5", label=f"{kind} whirl")
    _speed_marks(ax, running_speed, threshold, criticals)
    ax.set_ylim(0, 1.05 * top)
    ax.set_ylabel("damped natural frequency, rpm (cpm)")
    _rad_axis(ax, "y")
    _rad_axis(ax, "x")
    # The colour bar gets its own axes right of the rad/s axis, so the two labels do not overlap.
    cb = fig.colorbar(sc, cax=fig.add_axes((0.9, 0.45, 0.02, 0.4)))
    cb.set_label("log decrement")
    ax.legend(fontsize=7, loc="upper left")
    ax.grid(alpha=0.3)
    for j in range(ld.shape[1]):
        ax2.plot(s, ld[:, j], "o-", ms=3, label=f"mode {j + 1}")
    ax2.axhline(0.0, color="tab:red", lw=1)
    _speed_marks(ax2, running_speed, threshold, ())
    ax2.set_xlabel("rotor speed, rpm")
    ax2.set_ylabel("log decrement")
    ax2.legend(fontsize=7, ncol=2)
    ax2.grid(alpha=0.3)
    fig.suptitle(title or "Campbell diagram")
    fig.subplots_adjust(left=0.1, right=0.8, top=0.9, bottom=0.08, hspace=0.12)
    return _save(fig, path)


def mode_shape_figure(spec: RotorSpec, modes: ModeSet, path: str | Path, title: str = "") -> Path:
    """Normalized orbit major axis along the shaft for each kept mode at the running speed."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(8.0, 4.5))
    z = spec.node_positions * 1e3
    for j in range(len(modes.damped)):
        ax.plot(
            z,
            modes.amplitude[j],
            "o-",
            ms=3,
            label=f"mode {j + 1}: {modes.damped[j]:.4g} rad/s ({modes.damped[j] * RPM:.4g} cpm), "
            f"δ = {modes.log_decrement[j]:.3g}, {modes.whirl[j]}",
        )
    for k, b in enumerate(spec.bearings):
        ax.plot(z[b.node], 0, marker="^", ms=12, color="tab:brown", label="bearing" if k == 0 else None, ls="")
    for k, d in enumerate(spec.disks):
        ax.axvline(z[d.node], color="firebrick", lw=3, alpha=0.4, label="disk" if k == 0 else None)
    ax.set_xlabel("axial position, mm")
    ax.set_ylabel("orbit major axis (normalized)")
    ax.set_ylim(-0.05, 1.1)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="lower right")
    ax.set_title(title or f"Mode shapes at {modes.speed:.4g} rad/s ({modes.speed * RPM:.5g} rpm)")
    fig.tight_layout()
    return _save(fig, path)


def coefficient_figure(reports: Sequence[BearingReport], path: str | Path, title: str = "") -> Path:
    """K (MN/m) and C (kN·s/m) of every bearing against speed (rpm)."""
    plt = _pyplot()
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10.0, 4.5))
    styles = ["-", "--", ":", "-."]
    for k, r in enumerate(reports):
        s = r.table.speeds * RPM
        arrays = r.table.arrays()
        ls = styles[k % len(styles)]
        for j, name in enumerate(STIFFNESS_KEYS):
            ax1.plot(s, arrays[name] / 1e6, ls, color=f"C{j}", label=f"{name}, node {r.node}")
        for j, name in enumerate(DAMPING_KEYS):
            ax2.plot(s, arrays[name] / 1e3, ls, color=f"C{j}", label=f"{name}, node {r.node}")
    ax1.set_ylabel("stiffness, MN/m")
    ax2.set_ylabel("damping, kN·s/m")
    for ax in (ax1, ax2):
        ax.set_xlabel("rotor speed, rpm")
        _rad_axis(ax, "x")
        ax.axhline(0, color="k", lw=0.6)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=6, ncol=2)
    fig.suptitle(title or "Bearing coefficients against speed")
    fig.tight_layout()
    return _save(fig, path)


def rotor_figures(result: RotorResult, outdir: str | Path) -> dict[str, Path]:
    """``campbell.png``, ``mode_shapes.png``, ``coefficients.png`` in ``outdir``; returns role → path."""
    out = Path(outdir)
    v, spec = result.verdict, result.spec
    name = spec.name or "rotor"
    return {
        "campbell": campbell_figure(
            v.campbell,
            out / "campbell.png",
            running_speed=spec.analysis.running_speed,
            threshold=v.threshold,
            criticals=v.critical_speeds,
            title=f"{name}: Campbell diagram and log decrements",
        ),
        "mode_shapes": mode_shape_figure(
            spec,
            v.running,
            out / "mode_shapes.png",
            title=f"{name}: mode shapes at the running speed {spec.analysis.running_speed:.4g} rad/s "
            f"({spec.analysis.running_speed * RPM:.5g} rpm)",
        ),
        "coefficients": coefficient_figure(
            result.bearings, out / "coefficients.png", title=f"{name}: bearing coefficients against speed"
        ),
    }
