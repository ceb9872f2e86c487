"""Scatter plots of a dataset's outputs against its varied inputs, saved as PNG files.

Values are shown in engineering units (µm, MN/m, kN·s/m, MPa; :mod:`hydrobearing.plots.units`), so no
axis carries a matplotlib offset such as ``1e7``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from ..errors import DatasetError
from ..plots.units import display, label, to_display
from . import load
from .evaluate import OUTPUT_COLUMNS, STATUS_OK

#: Outputs plotted when none are named.
DEFAULT_PLOT_OUTPUTS = (
    "eccentricity_ratio",
    "attitude_angle_deg",
    "sommerfeld",
    "kxx",
    "kxy",
    "kyx",
    "kyy",
    "cxx",
    "cxy",
    "cyx",
    "cyy",
    "min_film",
    "max_pressure",
    "power_loss",
)
_PANEL_SIZE = (3.2, 2.6)  # inches per subplot
_MARKER_SIZE = 6.0  # points², small enough for 10⁴ samples per panel


def plot_dataset(
    directory: str | Path,
    out: str | Path | None = None,
    outputs: Sequence[str] | None = None,
    *,
    dpi: int = 110,
    progress: Callable[[int, int, Path], None] | None = None,
) -> list[Path]:
    """Save one figure per output: the output (ok samples) against each varied input.

    Also saves ``status.png``: the samples over the first two varied inputs, failed ones marked, to
    show where in the input box the solver refuses.

    Parameters
    ----------
    directory : path
        Dataset directory.
    out : path, optional
        Folder for the PNG files; default ``DIR/plots``.
    outputs : sequence of str, optional
        Output columns to plot; default :data:`DEFAULT_PLOT_OUTPUTS`.
    dpi : int
    progress : callable, optional
        Called as ``progress(done, total, path)`` after each figure (for a progress display).

    Returns
    -------
    list of Path
        The files written.

    Raises
    ------
    DatasetError
        No dataset in ``directory``, an unknown output name, or nothing varied to plot against.
    """
    from matplotlib.figure import Figure

    df = load(directory)
    meta = df.attrs["metadata"]
    outputs = list(DEFAULT_PLOT_OUTPUTS if outputs is None else outputs)
    unknown = [name for name in outputs if name not in OUTPUT_COLUMNS]
    if unknown:
        raise DatasetError(f"unknown output(s) {', '.join(unknown)}; choose from {', '.join(OUTPUT_COLUMNS)}")
    varied = list(meta.get("varied", []))
    if not varied:
        raise DatasetError(f"dataset {directory} varies no input: nothing to plot against")
    folder = Path(directory) / "plots" if out is None else Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    ok = df[df["status"] == STATUS_OK]
    total = len(outputs) + 1

    written = []
    for name in outputs:
        fig = Figure(figsize=(_PANEL_SIZE[0] * len(varied), _PANEL_SIZE[1] + 0.3), layout="constrained")
        axes = fig.subplots(1, len(varied), squeeze=False)[0]
        y = to_display(name, ok[name].to_numpy(dtype=float, na_value=np.nan))
        for ax, inp in zip(axes, varied, strict=True):
            ax.scatter(to_display(inp, ok[inp].to_numpy(dtype=float)), y, s=_MARKER_SIZE, alpha=0.6, linewidths=0)
            ax.set_xlabel(label(inp))
            ax.ticklabel_format(axis="both", useOffset=False)
            ax.grid(alpha=0.3)
        axes[0].set_ylabel(label(name))
        fig.suptitle(
            f"{meta.get('name')}: {display(name).title} against each varied input ({len(ok)} ok samples)",
            fontsize="medium",
        )
        path = folder / f"{name}.png"
        fig.savefig(path, dpi=dpi)
        written.append(path)
        if progress is not None:
            progress(len(written), total, path)

    fig = Figure(figsize=(4.8, 4.0), layout="constrained")
    ax = fig.subplots()
    xname = varied[0]
    yname = varied[1] if len(varied) > 1 else None
    for status, marker, color in ((STATUS_OK, "o", "tab:blue"), ("failed", "x", "tab:red")):
        sel = df[df["status"] == status]
        yy = to_display(yname, sel[yname].to_numpy(dtype=float)) if yname else np.zeros(len(sel))
        ax.scatter(
            to_display(xname, sel[xname].to_numpy(dtype=float)),
            yy,
            s=_MARKER_SIZE * 2,
            marker=marker,
            c=color,
            label=f"{status} ({len(sel)})",
        )
    ax.set_xlabel(label(xname))
    ax.set_ylabel(label(yname) if yname else "")
    # Outside the axes: the samples fill the whole input box.
    ax.legend(loc="lower left", bbox_to_anchor=(0.0, 1.0), ncol=2, fontsize="small", frameon=False)
    fig.suptitle(f"{meta.get('name')}: sample status over the first two inputs", fontsize="medium")
    path = folder / "status.png"
    fig.savefig(path, dpi=dpi)
    written.append(path)
    if progress is not None:
        progress(len(written), total, path)
    return written
