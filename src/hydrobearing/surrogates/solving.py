"""Solver runs for rows of inputs: what adaptive rounds, re-solved queries and hidden-point checks share.

The rows are solved with the datasets' evaluator (:func:`~hydrobearing.datasets.evaluate.evaluate_sample`), so
a row's outputs and its ``status`` (``ok`` or the failure) are exactly what a dataset would hold for it.
"""

from __future__ import annotations

import contextlib
from collections.abc import Mapping
from typing import Any

import pandas as pd

_CHUNK = 8
# From this many rows on, one process loads the compiled kernels too (about 1 s, repaid by ~30 solves).
_BATCH_ROWS = 32


def solve_rows(design: pd.DataFrame, base: Mapping[str, Any], workers: int = 1) -> pd.DataFrame:
    """Solve each row of ``design`` (input columns by their dataset names) in the base case ``base``.

    Parameters
    ----------
    design : DataFrame
        One row per case; columns are dataset inputs (``speed`` rad/s, ``load`` N, ``clearance`` m, …, or the
        derived groups); a ``sample_id`` column is carried through.
    base : mapping
        The base case (a dataset spec's ``base`` table) the inputs are put into.
    workers : int
        Processes solving side by side (1: in this process).

    Returns
    -------
    DataFrame
        The inputs, the outputs and ``status`` per row, in the order of ``design`` (failures recorded, not
        raised).
    """
    names = [c for c in design.columns if c != "sample_id"]
    jobs = [dict(zip(names, map(float, row), strict=True)) for row in design[names].to_numpy()]
    # Chunks of a few solves each: one solve takes tens of ms, about what a round trip to a worker costs.
    chunks = [jobs[i : i + _CHUNK] for i in range(0, len(jobs), _CHUNK)]
    if workers > 1 and len(chunks) > 1:
        from ..runtime.executor import map_chunks

        results = [r for part in map_chunks(_solve_chunk, [(dict(base), c) for c in chunks], workers) for r in part]
    else:
        results = _solve_chunk(dict(base), jobs, compiled=len(jobs) >= _BATCH_ROWS)
    rows = [
        {**({"sample_id": sid} if "sample_id" in design else {}), **j, **r}
        for sid, j, r in zip(design.get("sample_id", range(len(jobs))), jobs, results, strict=True)
    ]
    return pd.DataFrame(rows, index=design.index)


def _solve_chunk(base: dict, jobs: list[dict], compiled: bool = True) -> list[dict]:
    from ..datasets.evaluate import evaluate_sample, solve_sample
    from ..reynolds import kernels

    # Batch work: the compiled per-iteration loops pay for their loading here (docs/performance.md); a few
    # rows in this process stay on numpy.
    with kernels.batch() if compiled else contextlib.nullcontext():
        return [evaluate_sample(solve_sample, base, j, False)[0] for j in jobs]
