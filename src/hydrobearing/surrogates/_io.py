"""Safe artifact files: JSON with a format tag, and SHA-256 checksums of the array files beside it."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Any

from ..errors import ArtifactError


def sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def write_json(path: Path, data: dict[str, Any]) -> None:
    Path(path).write_text(json.dumps(data, indent=2) + "\n", encoding="utf-8")


def read_json(path: Path, kind: str) -> dict[str, Any]:
    """Read a JSON artifact whose ``"format"`` must equal ``kind``; anything else is an ArtifactError."""
    path = Path(path)
    if not path.is_file():
        raise ArtifactError(f"{kind} artifact {path} is missing")
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ArtifactError(f"{kind} artifact {path} is not valid JSON: {exc}") from None
    if not isinstance(data, dict) or data.get("format") != kind:
        found = data.get("format") if isinstance(data, dict) else type(data).__name__
        raise ArtifactError(f"{path} is not a {kind} artifact (format {found!r})")
    return data


def check_checksum(path: Path, expected: str | None, kind: str) -> None:
    """Refuse a data file that is missing or whose checksum differs from the one recorded at save time."""
    path = Path(path)
    if not path.is_file():
        raise ArtifactError(f"{kind} file {path} is missing")
    if expected is None:
        raise ArtifactError(f"{kind} artifact records no checksum for {path.name}")
    actual = sha256(path)
    if actual != expected:
        raise ArtifactError(
            f"{kind} file {path} is corrupt or was replaced: SHA-256 {actual[:12]}… differs from the "
            f"recorded {expected[:12]}…"
        )
