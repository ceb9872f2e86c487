"""SHA-256 of files: the one digest every stored artifact (dataset parts, surrogate files) is checked with."""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

_BLOCK = 1 << 20  # read 1 MiB at a time: constant memory for any file size


def sha256(path: str | os.PathLike) -> str:
    """Hex SHA-256 digest of the file at ``path``."""
    digest = hashlib.sha256()
    with open(Path(path), "rb") as fh:
        for block in iter(lambda: fh.read(_BLOCK), b""):
            digest.update(block)
    return digest.hexdigest()
