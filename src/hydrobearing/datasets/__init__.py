"""Datasets: Latin-hypercube (or Sobol', grid) sweeps of a base case, solved in parallel, resumably.

- ``spec``     dataset spec TOML -> :class:`DatasetSpec` (validated before any work)
- ``design``   the inputs of every sample, from the seed alone (``scipy.stats.qmc``)
- ``evaluate`` one sample / one chunk: the picklable work of a worker, failures recorded not raised
- ``lock``     one writer per dataset directory
- ``store``    Parquet parts, metadata JSON, Zarr pressure fields
- ``runner``   :func:`generate`: process pool or Dask cluster, progress, resume
- ``info``, ``plots``, ``cli``   reading a dataset back: counts, ranges, failures; scatter plots

The submodules load pandas and pyarrow; this package imports them only when a function is used, so the
command line starts fast and works without the data extras for the other commands.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # pragma: no cover
    import pandas as pd

__all__ = ["dataset_info", "generate", "load", "load_pressure", "load_spec", "plot_dataset"]


def load(directory: str | Path) -> pd.DataFrame:
    """Read a dataset directory written by ``hydrobearing generate``.

    Parameters
    ----------
    directory : path

    Returns
    -------
    DataFrame
        One row per finished sample, sorted by ``sample_id``: ``sample_id``, the input columns (spec
        order), ``status`` (``ok`` | ``failed``), ``reason`` (None when ok), the output columns (see
        ``hydrobearing.datasets.evaluate.OUTPUT_COLUMNS``; NaN for a sample the solver refused) and
        ``solve_time`` (s). ``df.attrs`` holds ``metadata`` (the metadata dict: spec, hash, versions,
        git commit, grid, model options, runs and timings, units), ``inputs`` and ``outputs`` (column
        names).

    Raises
    ------
    DatasetError
        ``directory`` holds no dataset, or a part is damaged (it fails its SHA-256; every damaged part is
        named, and running the same ``generate`` command again repairs them).
    """
    from . import store
    from .evaluate import OUTPUT_COLUMNS

    metadata = store.read_metadata(directory)
    df = store.read_parts(directory, metadata["inputs"], verify=store.has_checksums(metadata))
    df.attrs["metadata"] = metadata
    df.attrs["inputs"] = list(metadata["inputs"])
    df.attrs["outputs"] = list(OUTPUT_COLUMNS)
    return df


def __getattr__(name: str) -> Any:
    # Lazy re-exports (see the module docstring).
    if name == "generate":
        from .runner import generate

        return generate
    if name == "load_spec":
        from .spec import load_spec

        return load_spec
    if name == "load_pressure":
        from .store import read_pressure

        return read_pressure
    if name == "dataset_info":
        from .info import dataset_info

        return dataset_info
    if name == "plot_dataset":
        from .plots import plot_dataset

        return plot_dataset
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
