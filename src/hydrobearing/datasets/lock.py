"""One writer per dataset directory: a lock file holding the writer's PID and host.

The lock is created with ``O_CREAT | O_EXCL``, so two processes can never both create it. A lock left by
a process that no longer runs on this host (a crash, a SIGKILL) is stale: the next writer takes it over
with a warning. A lock from another host cannot be checked and is refused; the message says which
process holds it and how to remove it.
"""

from __future__ import annotations

import contextlib
import json
import os
import socket
import time
import warnings
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

from ..errors import DatasetError

LOCK_NAME = ".lock"


@dataclass(frozen=True)
class LockInfo:
    """Who holds a dataset lock."""

    pid: int
    host: str
    started: str  # ISO 8601, UTC


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # exists, owned by someone else
        return True
    return True


def read_lock(directory: str | Path) -> LockInfo | None:
    """The holder of the lock on ``directory``, or None if unlocked (or the lock file is unreadable)."""
    try:
        data = json.loads((Path(directory) / LOCK_NAME).read_text())
        return LockInfo(int(data["pid"]), str(data["host"]), str(data.get("started", "")))
    except (FileNotFoundError, ValueError, KeyError, TypeError):
        return None


def _lock_text() -> str:
    info = {
        "pid": os.getpid(),
        "host": socket.gethostname(),
        "started": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
    }
    return json.dumps(info)


def acquire(directory: str | Path) -> Path:
    """Take the lock on ``directory``.

    Returns
    -------
    Path
        The lock file (pass it to :func:`release`).

    Raises
    ------
    DatasetError
        Another live process (or a process on another host) holds the lock.
    """
    path = Path(directory) / LOCK_NAME
    text = _lock_text()
    for _ in range(3):
        try:
            fd = os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
        except FileExistsError:
            holder = read_lock(directory)
            if holder is None:
                # Being written this instant by another writer, or truncated by a crash mid-write.
                time.sleep(0.05)
                holder = read_lock(directory)
            if holder is not None and (holder.host != socket.gethostname() or _pid_alive(holder.pid)):
                raise DatasetError(
                    f"dataset {directory} is locked by process {holder.pid} on {holder.host} "
                    f"(since {holder.started}); wait for it to finish, or delete {path} if that process "
                    "is gone"
                ) from None
            who = "an unreadable lock" if holder is None else f"process {holder.pid}, which is no longer running"
            warnings.warn(f"taking over the stale lock on {directory} left by {who}", stacklevel=2)
            with contextlib.suppress(FileNotFoundError):
                os.unlink(path)
            continue
        with os.fdopen(fd, "w") as fh:
            fh.write(text)
        return path
    raise DatasetError(f"could not take the lock on {directory}: another writer keeps taking it")


def release(path: Path) -> None:
    """Remove the lock if this process still holds it."""
    holder = read_lock(path.parent)
    if holder is not None and holder.pid == os.getpid() and holder.host == socket.gethostname():
        with contextlib.suppress(FileNotFoundError):
            os.unlink(path)


@contextlib.contextmanager
def locked(directory: str | Path) -> Iterator[Path]:
    """``with locked(DIR):`` holds the dataset lock for the block."""
    path = acquire(directory)
    try:
        yield path
    finally:
        release(path)
