"""Progress of a training run on the terminal: which surrogate, epoch, losses, best epoch and an ETA.

A :class:`TrainingProgress` is passed to :func:`hydrobearing.surrogates.train.train` (and from there to
the network's ``fit``) by the command line; the library itself prints nothing unless given one. On a
terminal it rewrites one line; into a file or a pipe it writes a line at most every
``interval`` seconds, so a log stays short.
"""

from __future__ import annotations

import sys
import time
from typing import TextIO

__all__ = ["TrainingProgress", "format_duration"]


def format_duration(seconds: float) -> str:
    """``75`` → ``'1m15s'``; ``3700`` → ``'1h01m'``; under a minute ``'12s'``."""
    seconds = max(0.0, float(seconds))
    if seconds < 60:
        return f"{seconds:.0f}s"
    if seconds < 3600:
        return f"{int(seconds // 60)}m{int(seconds % 60):02d}s"
    return f"{int(seconds // 3600)}h{int(seconds % 3600 // 60):02d}m"


class TrainingProgress:
    """Prints the progress of each surrogate's fit.

    Parameters
    ----------
    stream : text stream, default ``sys.stderr`` (stdout keeps the result table).
    interval : float, s
        Least time between two lines when ``stream`` is not a terminal (a terminal line is rewritten at
        most every 0.2 s).
    """

    def __init__(self, stream: TextIO | None = None, interval: float = 5.0):
        self.stream = sys.stderr if stream is None else stream
        self.interval = interval
        self._tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self._started = 0.0
        self._last = -float("inf")
        self._open_line = False
        self._first_epoch_end = 0.0

    def start(self, kind: str, rows: int) -> None:
        """A surrogate starts fitting on ``rows`` training rows."""
        self._started = time.perf_counter()
        self._last = -float("inf")
        self._write(f"fitting {kind} on {rows} rows …", final=True)

    def epoch(
        self,
        kind: str,
        epoch: int,
        max_epochs: int,
        train_loss: float,
        validation_loss: float,
        best_epoch: int,
        stale: int,
        patience: int,
    ) -> None:
        """One epoch done: losses of the standardized targets, the best epoch so far, and the early-stopping
        count (``stale`` epochs without a better validation loss, out of ``patience``)."""
        now = time.perf_counter()
        if epoch == 1:
            # The first epoch carries the start-up (threads, deterministic kernels): time the rest from here.
            self._first_epoch_end = now
        if now - self._last < (0.2 if self._tty else self.interval) and epoch < max_epochs:
            return
        self._last = now
        text = (
            f"  {kind} epoch {epoch}/{max_epochs}  train loss {train_loss:.3e}  validation loss {validation_loss:.3e}"
            f"  best @ {best_epoch}"
        )
        if epoch > 1:
            per_epoch = (now - self._first_epoch_end) / (epoch - 1)
            # Early stopping ends the fit after `patience - stale` more epochs at the soonest, at max_epochs at
            # the latest.
            soonest = per_epoch * max(0, min(patience - stale, max_epochs - epoch))
            latest = per_epoch * (max_epochs - epoch)
            eta = (
                format_duration(soonest)
                if soonest == latest
                else f"{format_duration(soonest)}–{format_duration(latest)}"
            )
            text += f"  {per_epoch * 1e3:.0f} ms/epoch  ETA {eta}"
        self._write(text)

    def done(self, kind: str, seconds: float, detail: str = "") -> None:
        """A surrogate finished fitting in ``seconds``."""
        extra = f", {detail}" if detail else ""
        self._write(f"{kind} fitted in {format_duration(seconds)}{extra}", final=True)

    def _write(self, text: str, final: bool = False) -> None:
        if self._tty:
            end = "\n" if final else ""
            prefix = "\r\033[K" if self._open_line or not final else ""
            self.stream.write(f"{prefix}{text}{end}")
            self._open_line = not final
        else:
            self.stream.write(text + "\n")
        self.stream.flush()
