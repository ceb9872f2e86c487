"""Safe artifact files: JSON with a format tag, and SHA-256 checksums of the array files beside it."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from ..errors import ArtifactError
from ..fileio.checksum import sha256

__all__ = ["check_checksum", "read_json", "sha256", "verify_manifest", "write_json", "write_manifest"]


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


MANIFEST = "checksums.json"
MANIFEST_FORMAT = "hydrobearing.checksums/1"


def write_manifest(directory: Path) -> Path:
    """Record the SHA-256 of every file of an artifact directory in its manifest (written last)."""
    directory = Path(directory)
    files = {
        p.relative_to(directory).as_posix(): sha256(p)
        for p in sorted(directory.rglob("*"))
        if p.is_file() and p.name != MANIFEST
    }
    path = directory / MANIFEST
    write_json(path, {"format": MANIFEST_FORMAT, "algorithm": "sha256", "files": files})
    return path


def verify_manifest(directory: Path, required: tuple[str, ...]) -> None:
    """Refuse an artifact directory unless every file its manifest lists (and every ``required`` one) is intact.

    Raises
    ------
    ArtifactError
        No manifest, a required file not covered by it, or a file missing or changed since it was saved.
    """
    directory = Path(directory)
    path = directory / MANIFEST
    if not path.is_file():
        raise ArtifactError(
            f"{directory} has no {MANIFEST}: it was saved by an older hydrobearing or altered; train it again"
        )
    manifest = read_json(path, MANIFEST_FORMAT)
    files = manifest.get("files")
    if not isinstance(files, dict) or not all(isinstance(v, str) for v in files.values()):
        raise ArtifactError(f"{path} is malformed: 'files' must map file names to SHA-256 digests")
    uncovered = [name for name in required if name not in files]
    if uncovered:
        raise ArtifactError(f"{path} does not cover {', '.join(uncovered)}: the artifact was altered")
    for name, expected in files.items():
        file = directory / name
        if ".." in Path(name).parts or not file.is_file():
            raise ArtifactError(f"artifact file {file} listed in {MANIFEST} is missing")
        actual = sha256(file)
        if actual != expected:
            raise ArtifactError(
                f"artifact file {file} is corrupt or was changed after saving: SHA-256 {actual[:12]}… differs "
                f"from the recorded {expected[:12]}…"
            )
