"""Solve every sample of a dataset spec in parallel, chunk by chunk, resumably.

The parent process plans the whole design up front, sends chunks to a local process pool or a Dask
cluster, and writes each finished chunk itself as one Parquet part; workers only compute. A job that is
killed is resumed by running it again: the parts in place are kept, the rest are solved.
"""

from __future__ import annotations

import math
import os
import platform
import socket
import subprocess
import sys
import time
from concurrent.futures import FIRST_COMPLETED, Executor, Future, wait
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .. import __version__
from ..errors import DatasetError, HydrobearingError
from ..runtime.executor import open_executor, process_exists
from . import store
from .design import design_inputs
from .evaluate import (
    OUTPUT_COLUMNS,
    OUTPUT_UNITS,
    STATUS_OK,
    ChunkResult,
    Evaluator,
    evaluate_chunk,
    solve_sample,
)
from .lock import LOCK_NAME, check_held, locked
from .spec import INPUT_UNITS, DatasetSpec, load_spec

# Chunks in flight per worker: one running and one queued keeps every worker busy without holding the
# whole job's results in memory.
_IN_FLIGHT_PER_WORKER = 2


@dataclass(frozen=True)
class GenerateSummary:
    """What one ``generate`` call did.

    Attributes
    ----------
    out : Path
        Dataset directory.
    n_samples : int
        Samples the spec plans.
    skipped : int
        Samples already in finished parts when the call started (resumed job).
    computed, ok, failed : int
        Samples solved by this call, and how many of them are ``ok`` / ``failed``.
    total_ok, total_failed : int
        Over the whole dataset after this call.
    wall_time : float
        Seconds this call took, pool start included.
    workers : int
        Worker processes (or Dask worker threads).
    executor : str
        ``"process-pool"`` or ``"dask <address>"``.
    worker_peak_rss : int
        Largest peak resident memory of a worker process, bytes (0 if nothing was computed).
    cpu_time : float
        CPU seconds the workers spent on the chunks of this call.
    """

    out: Path
    n_samples: int
    skipped: int
    computed: int
    ok: int
    failed: int
    total_ok: int
    total_failed: int
    wall_time: float
    workers: int
    executor: str
    worker_peak_rss: int
    cpu_time: float = 0.0

    @property
    def samples_per_s(self) -> float:
        """Samples solved per second of wall time by this call."""
        return self.computed / self.wall_time if self.wall_time > 0 else math.nan

    @property
    def complete(self) -> bool:
        return self.total_ok + self.total_failed == self.n_samples

    def format(self) -> str:
        """The closing summary, one paragraph."""
        if self.computed:
            lines = [
                f"solved {self.computed} samples in {self.wall_time:.1f} s "
                f"({self.samples_per_s:.2f} samples/s, {self.workers} workers, {self.executor}): "
                f"{self.ok} ok, {self.failed} failed"
            ]
        else:
            lines = ["nothing to solve"]
        if self.skipped:
            lines.append(f"resumed: {self.skipped} samples were already done")
        state = "complete" if self.complete else "incomplete"
        lines.append(
            f"dataset {self.out}: {self.total_ok + self.total_failed}/{self.n_samples} samples ({state}), "
            f"{self.total_ok} ok, {self.total_failed} failed"
        )
        if self.worker_peak_rss:
            lines.append(f"peak memory per worker: {self.worker_peak_rss / 2**20:.0f} MiB")
        return "\n".join(lines)


def generate(
    spec: DatasetSpec | str | Path,
    out: str | Path,
    *,
    workers: int | None = None,
    scheduler: Any = None,
    progress: bool = True,
    evaluator: Evaluator = solve_sample,
) -> GenerateSummary:
    """Solve every sample of ``spec`` into the dataset directory ``out`` (created, or resumed).

    Parameters
    ----------
    spec : DatasetSpec or path
        The dataset spec (a TOML path is read with :func:`~.spec.load_spec`).
    out : path
        Dataset directory. New or empty: created. Holding a dataset of the same spec: resumed (finished
        parts are kept). Holding a different spec, or other files: refused.
    workers : int, optional
        Local worker processes; default ``os.cpu_count()``. Ignored with ``scheduler``.
    scheduler : str or distributed.Client, optional
        Address of a Dask scheduler (``tcp://host:8786``), or a connected client: solve on that cluster.
    progress : bool
        Show a progress bar (samples, rate, ETA) on stderr.
    evaluator : callable
        Module-level function ``(case, keep_pressure) -> (result, field)``; default
        :func:`~.evaluate.solve_sample` (equilibrium, K and C).

    Returns
    -------
    GenerateSummary

    Raises
    ------
    DatasetError
        ``out`` is locked by another writer, holds another spec or other files, or a worker process died
        (the finished chunks are kept: run again to resume).
    """
    if not isinstance(spec, DatasetSpec):
        spec = load_spec(spec)
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise DatasetError(f"workers must be an integer >= 1; got {workers!r}")
    out = Path(out)
    _check_directory(out)
    out.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    started = _utc_now()
    with locked(out) as lock_path:
        metadata = store.read_metadata(out) if (out / store.METADATA_NAME).exists() else {}
        _refuse_live_writer(out, metadata)
        store.remove_temporaries(out)
        metadata = _open_or_create(out, spec)
        verify = store.has_checksums(metadata)
        design = _design(out, spec, verify)
        done = store.finished_chunks(out)
        if verify:
            done -= _drop_damaged(out)
        todo = [k for k in range(spec.n_chunks) if k not in done]
        skipped = sum(_chunk_len(spec, k) for k in done if k < spec.n_chunks)
        before_ok, before_failed = _count_status(out, done)
        run = _Run(spec, out, design, evaluator)
        runs = metadata.setdefault("runs", [])
        for record in runs:
            if record.get("status") == "running":  # we hold the lock: that writer is gone
                record["status"] = "killed"
        writer = {"pid": os.getpid(), "host": socket.gethostname()}
        runs.append({"started": started, "status": "running", "skipped": skipped, **writer})
        store.write_metadata(out, metadata)
        status = "finished"
        run.lock_path = lock_path
        try:
            if todo:
                run.execute(todo, skipped, workers=workers, scheduler=scheduler, progress=progress)
        except BaseException:
            status = "interrupted"
            raise
        finally:
            if not run.lock_lost():
                _close_run(
                    out, metadata, run, spec, (start, started), skipped, status, (before_ok, before_failed), writer
                )
    wall = time.perf_counter() - start
    total_ok, total_failed = before_ok + run.ok, before_failed + run.failed
    return GenerateSummary(
        out=out,
        n_samples=spec.n_samples,
        skipped=skipped,
        computed=run.ok + run.failed,
        ok=run.ok,
        failed=run.failed,
        total_ok=total_ok,
        total_failed=total_failed,
        wall_time=wall,
        workers=run.n_workers,
        executor=run.executor_name,
        worker_peak_rss=run.peak_rss(),
        cpu_time=run.cpu_time,
    )


def _refuse_live_writer(out: Path, metadata: dict) -> None:
    """Refuse when the metadata names a running writer that is still alive here (its lock was deleted)."""
    for record in metadata.get("runs", []):
        pid, host = record.get("pid"), record.get("host")
        if (
            record.get("status") == "running"
            and isinstance(pid, int)
            and pid != os.getpid()
            and host == socket.gethostname()
            and process_exists(pid)
        ):
            raise DatasetError(
                f"dataset {out} is being written by process {pid} on {host} (started {record.get('started')}), "
                f"although its {LOCK_NAME} is gone; wait for that process to finish or stop it"
            )


def _close_run(
    out: Path,
    metadata: dict,
    run: _Run,
    spec: DatasetSpec,
    timing: tuple[float, str],
    skipped: int,
    status: str,
    before: tuple[int, int],
    writer: dict,
) -> None:
    """Record this call's run (counts, timings, status) in the metadata."""
    start, started = timing
    wall = time.perf_counter() - start
    total_ok, total_failed = before[0] + run.ok, before[1] + run.failed
    metadata["runs"][-1] = {
        "started": started,
        "finished": _utc_now(),
        "status": status,
        **writer,
        "wall_time": wall,
        "skipped": skipped,
        "computed": run.ok + run.failed,
        "ok": run.ok,
        "failed": run.failed,
        "samples_per_s": (run.ok + run.failed) / wall if wall > 0 else None,
        "solve_time_sum": run.solve_time,
        "cpu_time_sum": run.cpu_time,
        "workers": run.n_workers,
        "executor": run.executor_name,
        "worker_peak_rss": run.peak_rss(),
    }
    metadata["counts"] = {"ok": total_ok, "failed": total_failed, "done": total_ok + total_failed}
    metadata["complete"] = total_ok + total_failed == spec.n_samples
    store.write_metadata(out, metadata)


class _Run:
    """The mutable bookkeeping of one ``generate`` call (lives for that call only)."""

    def __init__(self, spec: DatasetSpec, out: Path, design: Any, evaluator: Evaluator) -> None:
        self.spec, self.out, self.evaluator = spec, out, evaluator
        self.base = spec.base
        self.ids = design["sample_id"].to_numpy()
        self.columns = {name: design[name].to_numpy() for name in spec.input_names}
        self.ok = self.failed = 0
        self.solve_time = 0.0
        self.cpu_time = 0.0
        self.n_workers = 0
        self.executor_name = "none"
        self._rss: dict[str, int] = {}
        self.lock_path: Path | None = None

    def lock_lost(self) -> bool:
        """Whether the lock file was deleted or replaced under this run (then another writer may own the directory)."""
        if self.lock_path is None:
            return False
        try:
            check_held(self.lock_path)
        except DatasetError:
            return True
        return False

    def peak_rss(self) -> int:
        return max(self._rss.values(), default=0)

    def execute(self, todo: list[int], skipped: int, *, workers: int | None, scheduler: Any, progress: bool) -> None:
        executor, close = self._executor(workers, scheduler)
        bar = _progress_bar(self.spec.n_samples, skipped, progress)
        pending: dict[Future, int] = {}
        queue = iter(todo)
        try:
            for _ in range(self.n_workers * _IN_FLIGHT_PER_WORKER):
                if not self._submit(executor, queue, pending):
                    break
            while pending:
                finished, _ = wait(pending, return_when=FIRST_COMPLETED)
                for future in finished:
                    index = pending.pop(future)
                    try:
                        result = future.result()
                    except Exception as exc:
                        raise DatasetError(
                            f"a worker failed while solving chunk {index} ({type(exc).__name__}: {exc}); "
                            "the finished chunks are saved: run the same command again to resume"
                        ) from exc
                    self._store(result)
                    bar.update(len(result.rows))
                    bar.set_postfix(failed=self.failed, refresh=False)
                    self._submit(executor, queue, pending)
        finally:
            bar.close()
            for future in pending:
                future.cancel()
            close()

    def _executor(self, workers: int | None, scheduler: Any) -> tuple[Executor, Any]:
        pool = open_executor(workers, scheduler)
        self.n_workers, self.executor_name = pool.n_workers, pool.name
        return pool.executor, pool.close

    def _submit(self, executor: Executor, queue: Any, pending: dict) -> bool:
        index = next(queue, None)
        if index is None:
            return False
        lo, hi = _chunk_bounds(self.spec, index)
        inputs = {name: values[lo:hi].tolist() for name, values in self.columns.items()}
        future = executor.submit(
            evaluate_chunk,
            self.evaluator,
            self.base,
            index,
            self.ids[lo:hi].tolist(),
            inputs,
            self.spec.keep_pressure,
        )
        pending[future] = index
        return True

    def _store(self, result: ChunkResult) -> None:
        if self.lock_path is not None:
            check_held(self.lock_path)  # never write beside a second writer
        lo, _ = _chunk_bounds(self.spec, result.index)
        # Pressure first: a part in place then always means its fields are stored too.
        if result.pressure is not None:
            store.write_pressure(
                self.out,
                lo,
                result.pressure,
                result.theta,
                result.z,
                n_samples=self.spec.n_samples,
                chunk_size=self.spec.chunk_size,
            )
        store.write_part(self.out, result.index, result.rows, self.spec.input_names)
        n_ok = sum(row["status"] == STATUS_OK for row in result.rows)
        self.ok += n_ok
        self.failed += len(result.rows) - n_ok
        self.solve_time += sum(row["solve_time"] for row in result.rows)
        self.cpu_time += result.cpu_time
        self._rss[result.worker] = max(self._rss.get(result.worker, 0), result.peak_rss)


def _progress_bar(total: int, initial: int, enabled: bool) -> Any:
    from tqdm.auto import tqdm

    return tqdm(
        total=total,
        initial=initial,
        unit="sample",
        desc="generate",
        disable=not enabled,
        dynamic_ncols=True,
        smoothing=0.1,
        file=sys.stderr,
    )


def _chunk_bounds(spec: DatasetSpec, index: int) -> tuple[int, int]:
    lo = index * spec.chunk_size
    return lo, min(lo + spec.chunk_size, spec.n_samples)


def _chunk_len(spec: DatasetSpec, index: int) -> int:
    lo, hi = _chunk_bounds(spec, index)
    return hi - lo


def _check_directory(out: Path) -> None:
    if out.exists() and not out.is_dir():
        raise DatasetError(f"--out {out} is a file, not a directory")
    if out.is_dir() and not (out / store.METADATA_NAME).exists():
        others = [p.name for p in out.iterdir() if p.name != LOCK_NAME]
        if others:
            raise DatasetError(
                f"{out} is not empty and holds no dataset (found {', '.join(sorted(others)[:5])}); "
                "give a new or empty directory"
            )


def _open_or_create(out: Path, spec: DatasetSpec) -> dict:
    path = out / store.METADATA_NAME
    if path.exists():
        metadata = store.read_metadata(out)
        if metadata.get("spec_hash") != spec.hash:
            raise DatasetError(_mismatch_message(out, metadata, spec))
        return metadata
    metadata = _new_metadata(spec)
    # Metadata before design: a directory with metadata is ours, and a missing design is rebuilt from it.
    store.write_metadata(out, metadata)
    return metadata


def _design(out: Path, spec: DatasetSpec, verify: bool = True) -> Any:
    path = out / store.DESIGN_NAME
    if path.exists():
        why = store.verify_file(path) if verify else None
        if why is None:
            # The stored design is the plan the finished parts follow; a newer scipy drawing other points from
            # the same seed must not mix two plans in one dataset.
            return store.read_design(out, verify=False)
        # Damaged: the seed redraws it; it is kept only if it is the plan the intact parts followed.
        design = design_inputs(spec)
        if not _design_matches_parts(out, spec, design):
            raise DatasetError(
                f"{path} is damaged ({why}) and the spec's seed no longer draws the plan its parts follow "
                "(another scipy?); delete the directory to start over"
            )
        print(f"warning: {path} was damaged ({why}); redrawn from the spec's seed", file=sys.stderr)
        store.write_design(out, design)
        return design
    design = design_inputs(spec)
    store.write_design(out, design)
    return design


def _design_matches_parts(out: Path, spec: DatasetSpec, design: Any) -> bool:
    names = ["sample_id", *spec.input_names]
    for index in sorted(store.finished_chunks(out)):
        if store.verify_file(store.part_path(out, index)):
            continue
        part = store.read_table(store.part_path(out, index), verify=False).select(names).to_pandas()
        planned = design.set_index("sample_id").loc[part["sample_id"], list(spec.input_names)].to_numpy()
        if not np.array_equal(planned, part[list(spec.input_names)].to_numpy()):
            return False
    return True


def _drop_damaged(out: Path) -> set[int]:
    """Remove the parts that fail their checksum, so this run solves those chunks again (repair)."""
    damaged = store.damaged_chunks(out)
    for index, why in damaged.items():
        print(
            f"warning: {store.part_path(out, index)} is damaged ({why}); solving chunk {index} again",
            file=sys.stderr,
        )
        store.remove_part(out, index)
    return set(damaged)


def _mismatch_message(out: Path, metadata: dict, spec: DatasetSpec) -> str:
    old = metadata.get("spec", {})
    differ = sorted(_diff_keys(old, spec.to_dict()))
    where = f" (differs in {', '.join(differ[:8])})" if differ else ""
    return (
        f"dataset {out} was generated from a different spec{where}: stored sha256 "
        f"{str(metadata.get('spec_hash'))[:12]}…, given {spec.hash[:12]}…; use a new --out directory, "
        "or delete this one to start over"
    )


def _diff_keys(a: Any, b: Any, prefix: str = "") -> list[str]:
    if isinstance(a, dict) and isinstance(b, dict):
        keys = []
        for key in sorted(set(a) | set(b)):
            keys += _diff_keys(a.get(key), b.get(key), f"{prefix}{key}.")
        return keys
    return [] if a == b else [prefix.rstrip(".")]


def _new_metadata(spec: DatasetSpec) -> dict:
    import scipy

    base = spec.base
    commit, dirty = _git_commit()
    return {
        "format": store.FORMAT_VERSION,
        "name": spec.name,
        "description": spec.description,
        "spec": spec.to_dict(),
        "spec_hash": spec.hash,
        "hydrobearing_version": __version__,
        "git_commit": commit,
        "git_dirty": dirty,
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "created": _utc_now(),
        "n_samples": spec.n_samples,
        "chunk_size": spec.chunk_size,
        "n_chunks": spec.n_chunks,
        "inputs": list(spec.input_names),
        "varied": [i.name for i in spec.varied],
        "outputs": list(OUTPUT_COLUMNS),
        "units": {**{n: INPUT_UNITS[n] for n in spec.input_names}, **OUTPUT_UNITS},
        "geometry": base.get("bearing", {}).get("geometry"),
        **_resolved_options(spec),
        "keep_pressure": spec.keep_pressure,
        "runs": [],
        "counts": {"ok": 0, "failed": 0, "done": 0},
        "complete": False,
    }


def _resolved_options(spec: DatasetSpec) -> dict:
    """Grid and model options as the solver applies them (its defaults filled in)."""
    import dataclasses

    from ..case import load_case
    from .evaluate import case_for_sample

    base = spec.base
    try:
        case = load_case(case_for_sample(base, {i.name: i.low for i in spec.inputs}))
    except HydrobearingError:  # a spec read without its corner checks: keep what it gives
        return {"grid": base.get("grid", {}), "model": base.get("model", {})}
    return {
        "grid": {"n_theta": case.grid.n_theta, "n_z": case.grid.n_z},
        "model": dataclasses.asdict(case.options),
    }


def _git_commit() -> tuple[str | None, bool | None]:
    """Commit of the package's source checkout, and whether it has local changes; (None, None) if none."""
    package = Path(__file__).resolve().parent.parent
    try:
        top = subprocess.run(
            ["git", "-C", str(package), "rev-parse", "--show-toplevel", "HEAD"],
            capture_output=True,
            text=True,
            timeout=10,
            check=True,
        ).stdout.split()
        # Installed into some other repository's tree (a site-packages under version control): not ours.
        if len(top) != 2 or Path(top[0]).resolve() / "src" / "hydrobearing" != package:
            return None, None
        commit = top[1]
        status = subprocess.run(
            ["git", "-C", str(package), "status", "--porcelain", "--untracked-files=no"],
            capture_output=True,
            text=True,
            timeout=10,
            check=True,
        ).stdout
    except (OSError, subprocess.SubprocessError):
        return None, None
    return (commit or None), bool(status.strip())


def _count_status(out: Path, chunks: set[int]) -> tuple[int, int]:

    ok = failed = 0
    for index in chunks:
        status = store.read_table(store.part_path(out, index), verify=False).column("status").to_pylist()
        n_ok = sum(s == STATUS_OK for s in status)
        ok += n_ok
        failed += len(status) - n_ok
    return ok, failed


def _utc_now() -> str:
    return time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())
