"""On-disk layout of a dataset directory, and its readers and writers.

::

    DIR/
      metadata.json          spec + sha256, versions, git commit, grid, model options, runs and timings
      design.parquet         sample_id + inputs of every planned sample (written before any solve)
      parts/part-000000.parquet ...   one per finished chunk: sample_id, inputs, status, reason, outputs
      parts/part-000000.parquet.sha256 ...   its SHA-256, written before the part is moved in place
      pressure.zarr/         optional: pressure (n_samples, n_theta, n_z) Pa indexed by sample_id, theta, z
      .lock                  PID and host of the writer while a job runs

Every file is written under a temporary name and moved in place with ``os.replace``, so a kill at any
moment leaves either the whole file or none of it. A part is written only after its pressure fields,
so a present part means its chunk is complete everywhere.

Every part's SHA-256 is recorded beside it when it is written (format 2), and the design's in the
metadata; a reader verifies them, so a damaged file is named and refused instead of read back with
changed values, and a resumed job solves a damaged chunk again (repair).
"""

from __future__ import annotations

import errno
import json
import os
import re
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from ..errors import DatasetError
from ..fileio.checksum import sha256
from .evaluate import COUNT_COLUMNS, OUTPUT_COLUMNS

METADATA_NAME = "metadata.json"
DESIGN_NAME = "design.parquet"
PARTS_DIR = "parts"
PRESSURE_NAME = "pressure.zarr"
#: 2: a SHA-256 per part (``part-NNNNNN.parquet.sha256``) and of the design (``metadata["design_sha256"]``).
FORMAT_VERSION = 2
#: The first format whose parts carry checksums; older datasets are read unverified, with a warning.
CHECKSUM_FORMAT = 2
CHECKSUM_SUFFIX = ".sha256"
_PART_RE = re.compile(r"^part-(\d{6,})\.parquet$")
_TMP_MARK = ".tmp-"


def part_path(root: str | Path, index: int) -> Path:
    """The Parquet part of chunk ``index``."""
    return Path(root) / PARTS_DIR / f"part-{index:06d}.parquet"


def checksum_path(path: Path) -> Path:
    """The file holding the SHA-256 of ``path``."""
    return path.with_name(path.name + CHECKSUM_SUFFIX)


def verify_file(path: Path) -> str | None:
    """Why the file at ``path`` fails its recorded SHA-256 (missing, no checksum, mismatch), or None if intact."""
    if not path.is_file():
        return "missing"
    try:
        expected = checksum_path(path).read_text().strip()
    except FileNotFoundError:
        return "no checksum recorded"
    actual = sha256(path)
    if actual != expected:
        return f"SHA-256 {actual[:12]}… differs from the recorded {expected[:12]}…"
    return None


def damaged_chunks(root: str | Path) -> dict[int, str]:
    """Finished chunks whose part fails its checksum: {chunk index: what is wrong}."""
    return {k: why for k in sorted(finished_chunks(root)) if (why := verify_file(part_path(root, k)))}


def remove_part(root: str | Path, index: int) -> None:
    """Delete the part of chunk ``index`` and its checksum (a damaged part, before it is solved again)."""
    path = part_path(root, index)
    for p in (path, checksum_path(path)):
        p.unlink(missing_ok=True)


def finished_chunks(root: str | Path) -> set[int]:
    """Indices of the chunks whose part file is in place."""
    parts = Path(root) / PARTS_DIR
    if not parts.is_dir():
        return set()
    return {int(m.group(1)) for p in parts.iterdir() if (m := _PART_RE.match(p.name))}


def remove_temporaries(root: str | Path) -> int:
    """Delete half-written files left by a killed writer; returns how many."""
    count = 0
    for folder in (Path(root), Path(root) / PARTS_DIR):
        if folder.is_dir():
            for p in folder.iterdir():
                if _TMP_MARK in p.name and p.is_file():
                    p.unlink()
                    count += 1
    return count


def _tmp_name(path: Path) -> Path:
    return path.with_name(f"{path.name}{_TMP_MARK}{os.getpid()}")


def _replace_durably(tmp: Path, path: Path) -> None:
    # fsync before the rename, so even a power cut cannot leave a renamed but empty file.
    with open(tmp, "rb") as fh:
        os.fsync(fh.fileno())
    os.replace(tmp, path)


def _write_failed(path: Path, tmp: Path, exc: OSError) -> DatasetError:
    # A full disk (or a permission change) mid-write: remove the half-written temporary, name the file.
    tmp.unlink(missing_ok=True)
    hint = "free some space and run the same command again to resume" if exc.errno == errno.ENOSPC else ""
    return DatasetError(f"cannot write {path}: {exc.strerror or exc}" + (f"; {hint}" if hint else ""))


def write_json(path: Path, data: Any) -> None:
    """Write JSON atomically (temporary file, then ``os.replace``)."""
    tmp = _tmp_name(path)
    try:
        tmp.write_text(json.dumps(data, indent=2, sort_keys=False, allow_nan=False) + "\n")
        _replace_durably(tmp, path)
    except OSError as exc:
        raise _write_failed(path, tmp, exc) from None


def _write_text_atomic(path: Path, text: str) -> None:
    tmp = _tmp_name(path)
    try:
        tmp.write_text(text)
        _replace_durably(tmp, path)
    except OSError as exc:
        raise _write_failed(path, tmp, exc) from None


def read_metadata(root: str | Path) -> dict:
    """The metadata of the dataset in ``root``.

    Raises
    ------
    DatasetError
        ``root`` holds no dataset.
    """
    path = Path(root) / METADATA_NAME
    try:
        return json.loads(path.read_text())
    except FileNotFoundError:
        raise DatasetError(f"no dataset in {root} (no {METADATA_NAME})") from None
    except json.JSONDecodeError as exc:
        raise DatasetError(f"{path} is not valid JSON: {exc}") from None


def has_checksums(metadata: dict) -> bool:
    """Whether the dataset's parts carry checksums (format 2 on); an older one is read with a warning."""
    if int(metadata.get("format", 1)) >= CHECKSUM_FORMAT:
        return True
    import warnings

    warnings.warn(
        f"dataset format {metadata.get('format', 1)} records no checksums: its parts are read unverified",
        stacklevel=3,
    )
    return False


def write_metadata(root: str | Path, metadata: dict) -> None:
    write_json(Path(root) / METADATA_NAME, metadata)


def part_schema(input_names: list[str] | tuple[str, ...]) -> pa.Schema:
    """The Arrow schema of every part: one schema, so the parts always concatenate."""
    fields = [pa.field("sample_id", pa.int64(), nullable=False)]
    fields += [pa.field(name, pa.float64(), nullable=False) for name in input_names]
    fields += [pa.field("status", pa.string(), nullable=False), pa.field("reason", pa.string())]
    fields += [pa.field(name, pa.int64() if name in COUNT_COLUMNS else pa.float64()) for name in OUTPUT_COLUMNS]
    fields.append(pa.field("solve_time", pa.float64()))
    return pa.schema(fields)


def write_table_atomic(table: pa.Table, path: Path) -> str:
    """Write ``table`` to ``path`` atomically, its SHA-256 beside it first; returns the digest."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = _tmp_name(path)
    try:
        pq.write_table(table, tmp)
        digest = sha256(tmp)
        # The checksum goes in place before the file: a part in place always has its checksum.
        _write_text_atomic(checksum_path(path), digest + "\n")
        _replace_durably(tmp, path)
    except OSError as exc:
        raise _write_failed(path, tmp, exc) from None
    return digest


def read_table(path: Path, schema: pa.Schema | None = None, *, verify: bool = True) -> pa.Table:
    """Read a Parquet file of the dataset, after checking its SHA-256 when ``verify``.

    Raises
    ------
    DatasetError
        The file is damaged: it fails its checksum, or it is not a readable Parquet file.
    """
    if verify and (why := verify_file(path)):
        raise DatasetError(f"{path} is damaged ({why})")
    try:
        return pq.read_table(path, schema=schema)
    except (pa.ArrowException, OSError) as exc:
        raise DatasetError(f"{path} is damaged (not a readable Parquet file: {' '.join(str(exc).split())})") from None


def write_part(root: str | Path, index: int, rows: list[dict], input_names: list[str] | tuple[str, ...]) -> Path:
    """Write the rows of chunk ``index`` as its Parquet part (atomically)."""
    table = pa.Table.from_pylist(rows, schema=part_schema(input_names))
    path = part_path(root, index)
    write_table_atomic(table, path)
    return path


def write_design(root: str | Path, design: pd.DataFrame) -> str:
    """Write the design; returns its SHA-256 (also kept beside it)."""
    return write_table_atomic(pa.Table.from_pandas(design, preserve_index=False), Path(root) / DESIGN_NAME)


def read_design(root: str | Path, *, verify: bool = True) -> pd.DataFrame:
    path = Path(root) / DESIGN_NAME
    if not path.is_file():
        raise DatasetError(f"dataset {root} has no {DESIGN_NAME}; it was not created by hydrobearing generate")
    return read_table(path, verify=verify).to_pandas()


def read_parts(root: str | Path, input_names: list[str] | tuple[str, ...], *, verify: bool = True) -> pd.DataFrame:
    """All finished parts as one DataFrame, sorted by ``sample_id`` (empty with the columns if none).

    Raises
    ------
    DatasetError
        A part fails its checksum or is not readable (with ``verify``, every damaged part is named).
    """
    schema = part_schema(input_names)
    chunks = sorted(finished_chunks(root))
    if verify and (damaged := damaged_chunks(root)):
        names = ", ".join(f"{part_path(root, k).name} ({why})" for k, why in list(damaged.items())[:5])
        more = f" and {len(damaged) - 5} more" if len(damaged) > 5 else ""
        raise DatasetError(
            f"dataset {root}: {len(damaged)} damaged part(s): {names}{more}; run the same hydrobearing generate "
            "command again to solve those chunks again (repair)"
        )
    paths = [part_path(root, k) for k in chunks]
    if not paths:
        table = schema.empty_table()
    else:
        table = pa.concat_tables([read_table(p, schema, verify=False) for p in paths])
    df = table.to_pandas(types_mapper={pa.int64(): pd.Int64Dtype()}.get)
    df["sample_id"] = df["sample_id"].astype(np.int64)
    return df.sort_values("sample_id", kind="stable").reset_index(drop=True)


# ---------------------------------------------------------------------------------------------------
# Pressure fields: one float64 array (n_samples, n_theta, n_z) whose first index is the sample id, in
# chunks aligned with the dataset's chunks, so each finished chunk writes whole Zarr chunks and never
# reads back. Samples not solved (or failed) read as NaN.


def write_pressure(
    root: str | Path,
    start: int,
    pressure: np.ndarray,
    theta: np.ndarray,
    z: np.ndarray,
    *,
    n_samples: int,
    chunk_size: int,
) -> None:
    """Store the fields of samples ``start …`` (creating the store on first use)."""
    import zarr

    group = zarr.open_group(str(Path(root) / PRESSURE_NAME), mode="a")
    shape = (n_samples, *pressure.shape[1:])
    if "pressure" not in group:
        _create(group, "pressure", shape, (chunk_size, *pressure.shape[1:]), np.nan)
        group["pressure"].attrs.update(units="Pa", dims=["sample_id", "theta", "z"])
        _create(group, "theta", theta.shape, theta.shape, 0.0)[:] = theta
        _create(group, "z", z.shape, z.shape, 0.0)[:] = z
        group["theta"].attrs.update(units="rad")
        group["z"].attrs.update(units="m")
    array = group["pressure"]
    if tuple(array.shape) != shape:
        raise DatasetError(f"pressure store holds shape {tuple(array.shape)}; this chunk gives {shape}")
    array[start : start + pressure.shape[0]] = pressure


def _create(group: Any, name: str, shape: tuple, chunks: tuple, fill: float) -> Any:
    try:
        return group.create_array(name, shape=shape, chunks=chunks, dtype="float64", fill_value=fill)
    except AttributeError:  # pragma: no cover - zarr 2
        return group.create_dataset(name, shape=shape, chunks=chunks, dtype="float64", fill_value=fill)


def read_pressure(root: str | Path, sample_id: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The pressure field of one sample.

    Returns
    -------
    pressure : ndarray, shape (n_theta, n_z), Pa (NaN if the sample failed)
    theta : ndarray, shape (n_theta,), rad
    z : ndarray, shape (n_z,), m

    Raises
    ------
    DatasetError
        The dataset kept no pressure fields, or ``sample_id`` is out of range.
    """
    import zarr

    path = Path(root) / PRESSURE_NAME
    if not path.exists():
        raise DatasetError(f"dataset {root} kept no pressure fields (set outputs.pressure = true)")
    try:
        group = zarr.open_group(str(path), mode="r")
        array = group["pressure"]
    except Exception as exc:  # zarr's errors differ between versions; any of them means the same here
        raise DatasetError(f"{path} is not a pressure store: {exc}") from None
    if not 0 <= sample_id < array.shape[0]:
        raise DatasetError(f"sample_id must be in [0, {array.shape[0] - 1}]; got {sample_id}")
    return np.asarray(array[sample_id]), np.asarray(group["theta"][:]), np.asarray(group["z"][:])
