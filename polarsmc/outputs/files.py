"""Output files written whole or not at all.

A file is written under a temporary name in its own directory and renamed into place
(``os.replace`` is atomic on POSIX), so an interruption leaves either the old file or the
complete new one, never a truncated file under the final name.  A directory of outputs is
built the same way: in a temporary sibling, completed by a manifest (seed, options,
package version, the SHA-256 of every file), then renamed into place.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import shutil
from pathlib import Path

__all__ = ["atomic_file", "atomic_directory", "MANIFEST", "sha256"]

#: Name of the file that marks a complete output directory, written last.
MANIFEST = "manifest.json"


def sha256(path: Path) -> str:
    """Hex SHA-256 of a file's bytes."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def _fsync(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


@contextlib.contextmanager
def atomic_file(path):
    """Yield a temporary path beside ``path``; on success it replaces ``path``.

    Parameters
    ----------
    path : str or Path
        The final name.

    Yields
    ------
    Path
        Where to write.  On any exception (KeyboardInterrupt included) it is deleted and
        ``path`` is left as it was.  A ``path`` that exists and is not a regular file (a
        device such as ``/dev/full``, a named pipe) is yielded itself: it cannot be
        replaced, and must not be.
    """
    path = Path(path)
    if path.exists() and not path.is_file():
        yield path                  # a device or a pipe (/dev/stdout): nothing to replace
        return
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        yield tmp
        _fsync(tmp)
        os.replace(tmp, path)
    finally:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()


def is_output_directory(path: Path) -> bool:
    """Whether ``path`` is a directory that :func:`atomic_directory` completed."""
    return (Path(path) / MANIFEST).is_file()


@contextlib.contextmanager
def atomic_directory(path, record: dict):
    """Yield a temporary directory beside ``path``; on success it becomes ``path``.

    On success a manifest (``record`` plus the SHA-256 of every file) is written last and
    the directory is renamed into place, replacing an earlier output directory (one with
    a manifest).  An existing directory that is not one is never touched: the caller
    should refuse it first (:func:`is_output_directory`).

    Parameters
    ----------
    path : str or Path
        The final directory.
    record : dict
        What the manifest records beside the checksums (seed, options, version).

    Yields
    ------
    Path
        The temporary directory to fill.
    """
    path = Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    old = path.with_name(f".{path.name}.{os.getpid()}.old")
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir(parents=True)
    try:
        yield tmp
        files = {p.name: sha256(p) for p in sorted(tmp.iterdir()) if p.is_file()}
        manifest = dict(record, files=files)
        (tmp / MANIFEST).write_text(json.dumps(manifest, indent=2, sort_keys=True) + "\n")
        for p in tmp.iterdir():
            _fsync(p)
        if path.exists():
            os.replace(path, old)
        os.replace(tmp, path)
    finally:
        if old.exists() and not path.exists():      # interrupted between the renames
            os.replace(old, path)
        shutil.rmtree(tmp, ignore_errors=True)
        shutil.rmtree(old, ignore_errors=True)
