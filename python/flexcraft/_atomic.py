"""Atomic file writes: the new file is written under a temporary name in the
target's directory, flushed to disk, then renamed over the target, so an
interrupted run leaves the old file or the new one, never half of one."""

from __future__ import annotations

import contextlib
import os
import secrets
from collections.abc import Iterator
from typing import Any


def hidden_name(path: str | os.PathLike[str], tag: str) -> str:
    """``dir/.base.<tag>`` beside ``path``: where its temporary files live."""
    directory, base = os.path.split(os.path.abspath(os.fspath(path)))
    return os.path.join(directory, f".{base}.{tag}")


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[str]:
    """A temporary path to write ``path``'s new content to.

    On a normal exit the file there is synced and renamed over ``path`` (and the
    directory synced, so the rename survives a power cut); on an exception it is
    removed and ``path`` is left as it was.
    """
    path = os.fspath(path)
    tmp = hidden_name(path, f"{secrets.token_hex(6)}.tmp")
    try:
        yield tmp
        _fsync(tmp, os.O_RDONLY)
        os.replace(tmp, path)
        _fsync(os.path.dirname(os.path.abspath(path)), os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)


def write_bytes(path: str | os.PathLike[str], data: bytes) -> None:
    """Replace ``path`` with ``data`` atomically."""
    with atomic_path(path) as tmp, open(tmp, "wb") as fh:
        fh.write(data)


def _fsync(path: str, flags: Any) -> None:
    try:
        fd = os.open(path, flags)
    except OSError:  # directories cannot be opened on some platforms: the rename is still atomic
        return
    try:
        os.fsync(fd)
    finally:
        os.close(fd)
