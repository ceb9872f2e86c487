"""Module-level evaluators for the hostile-input tests (importable by worker processes by name)."""

from __future__ import annotations

import os
import time
from pathlib import Path

#: Directory where :func:`slow_evaluator` leaves one file per started sample (set by the test).
MARK_DIR_ENV = "HYDROBEARING_TEST_MARK_DIR"


def slow_evaluator(case: dict, keep_pressure: bool) -> tuple[dict, None]:
    """An evaluator that outlives any test: marks that a worker runs it, then sleeps until stopped."""
    mark = os.environ.get(MARK_DIR_ENV)
    if mark:
        Path(mark, f"worker-{os.getpid()}").touch()
    time.sleep(300)
    raise RuntimeError("a slow evaluator is meant to be stopped, never to finish")
