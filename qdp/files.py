"""Files written whole or not at all, and where the project's own folders are."""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
"""The project root (the checkout holding qdp/, envs/, experts/)."""


def atomic_write(path: Path, write: Callable[[Path], None]) -> None:
    """Call `write(tmp)` on a temporary file beside `path` (named `.<name>.<random>.tmp`), then rename it onto
    `path`: readers see the old file or the new one, never half of one. A failing writer leaves `path` as it
    was and no temporary file behind. (A writer that picks the format by suffix must be told it.)"""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, name = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.close(fd)
    tmp = Path(name)
    try:
        try:
            write(tmp)
            with open(tmp, "rb+") as f:
                os.fsync(f.fileno())
        except OSError as err:
            if err.filename in (None, name, str(tmp)):
                err.filename = str(path)  # name the file meant, not the temporary one
            raise
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def write_bytes(path: Path, data: bytes) -> None:
    """Atomic `Path.write_bytes`."""
    atomic_write(path, lambda tmp: tmp.write_bytes(data))


def write_text(path: Path, text: str) -> None:
    """Atomic `Path.write_text`."""
    atomic_write(path, lambda tmp: tmp.write_text(text))


def write_json(path: Path, data: dict) -> None:
    """Atomic JSON (indented, sorted keys, newline at the end)."""
    write_text(path, json.dumps(data, indent=2, sort_keys=True) + "\n")


def file_sha256(path: Path) -> str:
    """Hex SHA-256 of a file."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()
