"""Sample designs: the inputs of every sample, computed up front from the spec and its seed alone.

Because the whole design is drawn before any sample is solved, in one process, the inputs are bitwise the
same whatever the number of workers or the executor, and a resumed job solves exactly the samples the
first run planned.
"""

from __future__ import annotations

import warnings

import numpy as np
import pandas as pd
from scipy.stats import qmc

from .spec import DatasetSpec, Design


def unit_design(design: Design, dim: int) -> np.ndarray:
    """Points of ``design`` in the unit hypercube.

    Parameters
    ----------
    design : Design
    dim : int
        Number of varied inputs.

    Returns
    -------
    ndarray, shape (design.samples, dim)
        ``lhs``: Latin hypercube (``random-cd`` optimization improves its space filling); ``sobol``:
        scrambled Sobol' points; ``grid``: the full factorial with ``levels`` nodes per axis, ends
        included, the last input varying fastest.
    """
    n = design.samples
    if dim == 0:
        return np.empty((n, 0))
    if design.method == "grid":
        axes = [np.linspace(0.0, 1.0, lv) for lv in design.levels]
        mesh = np.meshgrid(*axes, indexing="ij")
        return np.stack([m.ravel() for m in mesh], axis=1)
    if design.method == "lhs":
        # random-cd permutes coordinates between points, which needs two dimensions.
        optimization = "random-cd" if design.optimization == "random-cd" and dim >= 2 else None
        engine = _engine(qmc.LatinHypercube, dim, design.seed, optimization=optimization)
        return engine.random(n)
    engine = _engine(qmc.Sobol, dim, design.seed, scramble=True)
    with warnings.catch_warnings():
        # Sobol' balance holds for powers of two; other sizes are still valid low-discrepancy points, and
        # users ask for round numbers of samples.
        warnings.filterwarnings("ignore", message=".*balance properties of Sobol.*", category=UserWarning)
        return engine.random(n)


def _engine(cls, dim: int, seed: int, **kwargs):
    # scipy >= 1.15 takes ``rng``; older versions only ``seed``. Both turn an int into default_rng(seed).
    try:
        return cls(dim, rng=seed, **kwargs)
    except TypeError:  # pragma: no cover - scipy < 1.15
        return cls(dim, seed=seed, **kwargs)


def design_inputs(spec: DatasetSpec) -> pd.DataFrame:
    """The input table of every sample.

    Parameters
    ----------
    spec : DatasetSpec

    Returns
    -------
    DataFrame
        ``sample_id`` (int64, 0 … n − 1) then one float64 column per input, in the spec's order and
        units; varied inputs scaled linearly from the unit design onto ``[low, high]`` (geometrically for
        ``design.log_inputs``), fixed inputs constant.
    """
    varied = spec.varied
    unit = unit_design(spec.design, len(varied))
    columns: dict[str, np.ndarray] = {"sample_id": np.arange(spec.n_samples, dtype=np.int64)}
    col_of = {inp.name: k for k, inp in enumerate(varied)}
    for inp in spec.inputs:
        if inp.fixed:
            columns[inp.name] = np.full(spec.n_samples, inp.low)
        else:
            u = unit[:, col_of[inp.name]]
            if inp.name in spec.design.log_inputs:
                # Geometric: uniform in log(x) over [log low, log high].
                columns[inp.name] = inp.low * (inp.high / inp.low) ** u
                columns[inp.name][u == 0.0] = inp.low
            else:
                # low + u (high - low) keeps both ends exact for the grid (u = 0 and u = 1).
                columns[inp.name] = inp.low + u * (inp.high - inp.low)
            if spec.design.method == "grid":
                columns[inp.name][u == 1.0] = inp.high
    return pd.DataFrame(columns)
