"""Content hashes for caches that must never serve a stale result: of the code that computes
a result (the sources of whole packages) and of the files it reads (a folder's content)."""

from __future__ import annotations

import functools
import hashlib
import importlib
from pathlib import Path

__all__ = ["source_hash", "folder_hash"]


def _hash_files(h, root: Path, files) -> None:
    for f in sorted(files):
        h.update(str(f.relative_to(root)).encode() + b"\0")
        h.update(hashlib.sha256(f.read_bytes()).digest())


@functools.lru_cache(maxsize=None)
def source_hash(*packages: str) -> str:
    """SHA-256 over every ``.py`` file of the named packages (their folders, recursively):
    any edit of their code changes it."""
    h = hashlib.sha256()
    for name in packages:
        for folder in importlib.import_module(name).__path__:
            root = Path(folder)
            h.update(name.encode() + b"\0")
            _hash_files(h, root, (f for f in root.rglob("*.py") if f.is_file()))
    return h.hexdigest()


def folder_hash(folder: str | Path, max_files: int = 1000) -> str:
    """SHA-256 over the names and contents of every file in ``folder`` (recursively)."""
    root = Path(folder)
    files = [f for f in root.rglob("*") if f.is_file()]
    if len(files) > max_files:
        raise ValueError(f"{root} holds more than {max_files} files; not an agent folder")
    h = hashlib.sha256()
    _hash_files(h, root, files)
    return h.hexdigest()
