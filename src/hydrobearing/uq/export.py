"""Sampled coefficients per speed in the layout of ROSS's ``ST_BearingElement``.

ROSS (``ross.stochastic.ST_BearingElement``) takes, for speed-dependent random coefficients, each of
``kxx`` ... ``cyy`` as a list shaped [n_speeds][n_samples] together with ``frequency`` (the speeds,
rad/s). The export re-evaluates the same input samples at every speed of a grid (speed itself is then
not random), so sample j is one physical bearing across the speed range.

File formats: JSON (``{"speeds": [...], "kxx": [[...], ...], ..., "inputs": {...}}``, N/m and N·s/m)
or NPZ (the same names as arrays). Both are plain data: loading never unpickles.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ..errors import ArtifactError, InvalidParameterError
from .spec import COEFFICIENTS


@dataclass(frozen=True, eq=False)
class RossExport:
    """Coefficients for a stochastic ROSS bearing.

    speeds : ndarray, shape (n_speeds,), rad/s
    coefficients : dict name -> ndarray, shape (n_speeds, n_samples); K in N/m, C in N·s/m
    inputs : DataFrame, shape (n_samples, d), the uncertain inputs of each sample (speed excluded)
    """

    speeds: np.ndarray
    coefficients: Mapping[str, np.ndarray]
    inputs: pd.DataFrame

    @property
    def n_samples(self) -> int:
        return self.coefficients["kxx"].shape[1]

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {"speeds": self.speeds.tolist()}
        for name in COEFFICIENTS:
            d[name] = self.coefficients[name].tolist()
        d["inputs"] = {c: self.inputs[c].tolist() for c in self.inputs.columns}
        return d


def ross_export(evaluate: Callable[[pd.DataFrame], Any], samples: pd.DataFrame, speeds: np.ndarray) -> RossExport:
    """Evaluate ``samples`` at each of ``speeds`` and arrange the coefficients for ROSS.

    Parameters
    ----------
    evaluate : callable
        An evaluator (``SurrogateEvaluator`` or ``SolverEvaluator``) returning an ``Evaluation``.
    samples : DataFrame, shape (n_samples, d)
        Uncertain inputs; a ``speed`` column, if any, is replaced by each grid speed.
    speeds : ndarray, shape (n_speeds,), rad/s

    Raises
    ------
    InvalidParameterError
        When a sample has no result at some speed: ROSS needs every coefficient finite.
    """
    speeds = np.asarray(speeds, dtype=float).ravel()
    base = samples.drop(columns=["speed"], errors="ignore").reset_index(drop=True)
    n = len(base)
    stacked = pd.concat([base.assign(speed=s) for s in speeds], ignore_index=True)
    ev = evaluate(stacked)
    values = ev.outputs[list(COEFFICIENTS)].to_numpy(dtype=float)
    bad = ~np.isfinite(values).all(axis=1)
    if bad.any():
        raise InvalidParameterError(
            f"{int(bad.sum())} of {len(values)} (sample, speed) pairs have no coefficients "
            "(failed solves); ROSS needs every coefficient — narrow the speed grid or the inputs"
        )
    coefs = {}
    for j, name in enumerate(COEFFICIENTS):
        arr = values[:, j].reshape(len(speeds), n)
        arr.setflags(write=False)
        coefs[name] = arr
    speeds.setflags(write=False)
    return RossExport(speeds=speeds, coefficients=coefs, inputs=base)


def save_ross_export(export: RossExport, path: str | Path) -> Path:
    """Write ``export`` as JSON (``.json``) or NPZ (``.npz``), by the file's suffix."""
    path = Path(path)
    if path.suffix == ".json":
        path.write_text(json.dumps(export.to_dict(), indent=1))
    elif path.suffix == ".npz":
        arrays = {"speeds": export.speeds, **{k: np.asarray(v) for k, v in export.coefficients.items()}}
        for c in export.inputs.columns:
            arrays[f"input_{c}"] = export.inputs[c].to_numpy()
        np.savez(path, **arrays)
    else:
        raise InvalidParameterError(f"export file must end in .json or .npz; got {str(path)!r}")
    return path


def load_ross_export(path: str | Path) -> RossExport:
    """Read a file written by :func:`save_ross_export`."""
    path = Path(path)
    try:
        if path.suffix == ".json":
            d = json.loads(path.read_text())
            speeds = np.asarray(d["speeds"], dtype=float)
            coefs = {k: np.asarray(d[k], dtype=float) for k in COEFFICIENTS}
            inputs = pd.DataFrame(d.get("inputs", {}))
        elif path.suffix == ".npz":
            with np.load(path, allow_pickle=False) as z:
                speeds = np.asarray(z["speeds"], dtype=float)
                coefs = {k: np.asarray(z[k], dtype=float) for k in COEFFICIENTS}
                inputs = pd.DataFrame({k[6:]: z[k] for k in z.files if k.startswith("input_")})
        else:
            raise InvalidParameterError(f"export file must end in .json or .npz; got {str(path)!r}")
    except (OSError, KeyError, ValueError) as exc:
        if isinstance(exc, InvalidParameterError):
            raise
        raise ArtifactError(f"cannot read ROSS export {str(path)!r}: {exc}") from None
    for k, v in coefs.items():
        if v.ndim != 2 or v.shape[0] != speeds.size:
            raise ArtifactError(
                f"ROSS export {str(path)!r}: {k} must be shaped (n_speeds={speeds.size}, n_samples); got {v.shape}"
            )
    return RossExport(speeds=speeds, coefficients=coefs, inputs=inputs)


def st_bearing_element(export: RossExport, n: int, **kwargs: Any) -> Any:
    """Build ``ross.stochastic.ST_BearingElement`` at node ``n`` from ``export`` (``ross`` extra)."""
    try:
        import ross.stochastic as srs
    except ImportError as exc:  # pragma: no cover - depends on the optional extra
        raise ImportError("building a ROSS element needs ross-rotordynamics: pip install 'hydrobearing[ross]'") from exc
    lists = {k: [list(row) for row in export.coefficients[k]] for k in COEFFICIENTS}
    return srs.ST_BearingElement(n=n, frequency=export.speeds, is_random=list(COEFFICIENTS), **lists, **kwargs)
