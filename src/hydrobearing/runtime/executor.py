"""The one chunked executor: a local process pool, a Dask cluster, or this process.

Dataset generation (:mod:`hydrobearing.datasets.runner`) and the UQ solver evaluator
(:mod:`hydrobearing.uq.evaluators`) both solve chunks of samples through :func:`open_executor`, so the start
method, the one-BLAS-thread initializer and the shutdown are the same for both.
"""

from __future__ import annotations

import multiprocessing
import os
import select
import threading
import time
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import Executor, Future, ProcessPoolExecutor
from dataclasses import dataclass
from typing import Any

#: Modules the fork server imports once, so every worker forks with the solver loaded.
PRELOAD = ("hydrobearing.datasets.evaluate", "hydrobearing.case")


def single_threaded() -> None:
    """Worker initializer: one BLAS thread per worker process, as Dask's workers have.

    N processes each running a multi-threaded BLAS on N cores oversubscribe them. threadpoolctl (a
    scikit-learn dependency) sets the limit at run time; without it the workers keep the library default.
    """
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # pragma: no cover - optional
        return
    threadpool_limits(1)


def worker_initializer(parent_pid: int) -> None:
    """Initializer of a pool worker: one BLAS thread, and exit when the job's process ``parent_pid`` ends."""
    single_threaded()
    exit_with_parent(parent_pid)


def exit_with_parent(parent_pid: int) -> None:
    """End this process as soon as process ``parent_pid`` ends (it was killed, or crashed).

    A pool worker's parent is the forkserver, not the job, so the kernel's parent-death signal
    (``PR_SET_PDEATHSIG``) would fire on the wrong process; instead a daemon thread waits on the job's
    process itself: a pidfd (Linux ≥ 5.3) becomes readable when it exits; elsewhere the thread polls it
    every :data:`PARENT_POLL_S` seconds. With no worker left, the forkserver and the resource tracker see
    their pipes close and exit too.
    """

    def watch() -> None:
        try:
            fd = os.pidfd_open(parent_pid)
        except (AttributeError, OSError):  # no pidfd here, or the parent is already gone
            fd = None
        if fd is not None:
            select.select([fd], [], [])
        else:
            while process_exists(parent_pid):
                time.sleep(PARENT_POLL_S)
        os._exit(1)

    threading.Thread(target=watch, name="exit-with-parent", daemon=True).start()


#: Poll period of :func:`exit_with_parent` where there is no pidfd, s: an orphan works at most this long.
PARENT_POLL_S = 1.0


def process_exists(pid: int) -> bool:
    """Whether a process with this id exists on this host (owned by anyone)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # exists, owned by someone else
        return True
    return True


class InlineExecutor(Executor):
    """Runs each submitted call at once, in this process (one worker gains nothing from a pool but its
    start-up and the pickling of every chunk)."""

    def submit(self, fn, /, *args, **kwargs):
        future: Future = Future()
        try:
            future.set_result(fn(*args, **kwargs))
        except Exception as exc:
            future.set_exception(exc)
        return future


@dataclass
class Workers:
    """An open executor: ``executor`` (concurrent.futures interface), how many workers it has, its name for
    the records (``"in-process"``, ``"process-pool"``, ``"dask <address>"``) and ``close`` (call once)."""

    executor: Executor
    n_workers: int
    name: str
    close: Callable[[], None]


def open_executor(workers: int | None, scheduler: Any = None) -> Workers:
    """Open the executor the caller asks for.

    workers : local pool size (None: the number of cores; 1: this process)
    scheduler : a Dask scheduler address or ``distributed.Client``; takes precedence over ``workers``
    """
    if scheduler is not None:
        from distributed import Client

        client = scheduler if isinstance(scheduler, Client) else Client(scheduler)
        executor = client.get_executor(pure=False)

        def close() -> None:
            executor.shutdown(wait=False)
            if client is not scheduler:
                client.close()

        n = max(1, sum(client.nthreads().values()))
        return Workers(executor, n, f"dask {client.scheduler.address}", close)
    n = workers or os.cpu_count() or 1
    if n == 1:
        return Workers(InlineExecutor(), 1, "in-process", lambda: None)
    # forkserver: workers start from a clean process, not a fork of one that may run threads (a progress
    # bar's, MLflow's, a Dask client's); fork with threads can deadlock.
    if "forkserver" in multiprocessing.get_all_start_methods():
        context = multiprocessing.get_context("forkserver")
        context.set_forkserver_preload(list(PRELOAD))
    else:  # pragma: no cover - Windows
        context = multiprocessing.get_context("spawn")
    # The initializer also ends each worker when this process dies (killed jobs leave no workers behind).
    pool = ProcessPoolExecutor(
        max_workers=n, mp_context=context, initializer=worker_initializer, initargs=(os.getpid(),)
    )
    return Workers(pool, n, "process-pool", lambda: pool.shutdown(wait=True, cancel_futures=True))


def map_chunks(fn: Callable[..., Any], tasks: Sequence[tuple], workers: int | None, scheduler: Any = None) -> list[Any]:
    """``[fn(*task) for task in tasks]`` on the executor of :func:`open_executor`, results in task order."""
    if scheduler is None and (workers == 1 or len(tasks) < 2):
        return [fn(*t) for t in tasks]
    pool = open_executor(workers, scheduler)
    try:
        futures: Iterable[Future] = [pool.executor.submit(fn, *t) for t in tasks]
        return [f.result() for f in futures]
    finally:
        pool.close()
