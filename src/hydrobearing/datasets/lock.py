"""One writer per dataset directory: a lock file holding the writer's PID and host.

The writer holds an exclusive ``flock`` on the lock file for as long as it runs; the kernel drops it when the
process dies, SIGKILL included, so deciding that a lock is stale and taking it over happen under that kernel
lock and two writers can never both take over the same stale file. The file's content (PID, host, start time)
is for people and for hosts where flock is not shared: a lock naming a live process on this host, or any
process on another host, is refused even without a kernel lock; one naming a process that no longer runs
here is stale and is taken over with a warning. The message says which process holds it and how to remove it.
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import json
import os
import socket
import time
import warnings
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

from ..errors import DatasetError
from ..runtime.executor import process_exists

LOCK_NAME = ".lock"


@dataclass(frozen=True)
class LockInfo:
    """Who holds a dataset lock."""

    pid: int
    host: str
    started: str  # ISO 8601, UTC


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


# Open lock files of this process, by path: the descriptor carries the flock until release().
_HELD: dict[Path, int] = {}


def _refusal(directory: str | Path, path: Path, holder: LockInfo | None) -> DatasetError:
    who = "another process" if holder is None else f"process {holder.pid} on {holder.host} (since {holder.started})"
    return DatasetError(
        f"dataset {directory} is locked by {who}; wait for it to finish, or delete {path} if that process is gone"
    )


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
    for _ in range(5):
        try:
            # O_NOFOLLOW: a lock that is a symbolic link is refused, never followed (its target would be truncated).
            fd = os.open(path, os.O_CREAT | os.O_RDWR | os.O_NOFOLLOW, 0o644)
        except OSError as exc:
            if exc.errno == errno.ELOOP or path.is_symlink():
                raise DatasetError(
                    f"{path} is a symbolic link; a dataset lock must be a plain file: remove the link and run again"
                ) from None
            raise DatasetError(f"cannot open the lock {path}: {exc.strerror or exc}") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            raise _refusal(directory, path, read_lock(directory)) from None
        # The holder we raced with may have released (unlinked) the file between our open and our flock:
        # then we hold a lock on a file nobody else will open — start again on the current one.
        try:
            same = os.fstat(fd).st_ino == os.stat(path).st_ino
        except FileNotFoundError:
            same = False
        if not same:
            os.close(fd)
            continue
        holder = read_lock(directory)
        if holder is not None and (
            holder.host != socket.gethostname() or (holder.pid != os.getpid() and process_exists(holder.pid))
        ):
            os.close(fd)
            raise _refusal(directory, path, holder)
        if holder is not None or os.fstat(fd).st_size:
            who = "an unreadable lock" if holder is None else f"process {holder.pid}, which is no longer running"
            warnings.warn(f"taking over the stale lock on {directory} left by {who}", stacklevel=2)
        os.ftruncate(fd, 0)
        os.write(fd, _lock_text().encode())
        os.fsync(fd)
        _HELD[path] = fd
        return path
    raise DatasetError(f"could not take the lock on {directory}: another writer keeps taking it")


def check_held(path: Path) -> None:
    """Raise unless this process still holds the lock file at ``path`` (same file, not deleted or replaced).

    Someone deleting ``.lock`` while a writer runs lets a second writer take a new lock file; the first
    writer sees that here before each write and stops, so two writers never both write the directory.
    """
    fd = _HELD.get(Path(path))
    try:
        same = fd is not None and os.fstat(fd).st_ino == os.lstat(path).st_ino
    except FileNotFoundError:
        same = False
    if not same:
        raise DatasetError(
            f"the lock {path} was deleted or replaced while this job ran, so another writer may be using the "
            "dataset; stopping without writing more (the finished chunks are kept: run the command again "
            "once no other writer runs)"
        )


def release(path: Path) -> None:
    """Remove the lock if this process holds it."""
    fd = _HELD.pop(Path(path), None)
    if fd is None:
        return
    with contextlib.suppress(FileNotFoundError):
        # Only our own file: if ours was deleted and another writer made a new one, that one is not ours to remove.
        if os.fstat(fd).st_ino == os.lstat(path).st_ino:
            os.unlink(path)  # unlink while still holding the flock, so no one takes over a file being removed
    os.close(fd)


@contextlib.contextmanager
def locked(directory: str | Path) -> Iterator[Path]:
    """``with locked(DIR):`` holds the dataset lock for the block."""
    path = acquire(directory)
    try:
        yield path
    finally:
        release(path)
