"""Output files written whole or not at all.

A file is written under a temporary name in its own directory and renamed into place
(``os.replace`` is atomic on POSIX), so an interruption leaves either the old file or the
complete new one, never a truncated file under the final name.  A directory of outputs is
built the same way: in a temporary sibling, completed by a manifest (seed, options,
package version, the SHA-256 of every file), then renamed into place.
"""

from __future__ import annotations

import contextlib
import errno
import hashlib
import json
import os
import shutil
import stat
from pathlib import Path

__all__ = ["atomic_file", "atomic_directory", "BEFORE_COMMIT", "MANIFEST", "sha256",
           "is_output_directory", "foreign_reason", "temporary_name", "is_read_only"]

#: What :func:`atomic_directory`'s caller records as the command in its manifest.
COMMAND = "polarsmc reproduce"

#: Name of the file that marks a complete output directory, written last.
MANIFEST = "manifest.json"


#: Called, in order, just before an output is renamed into place; one that raises keeps
#: the old output.  The command line puts here the check that no signal asked it to stop:
#: the exception its handler raises can be swallowed by library code on the way (a
#: fresh-clone test run once saw SIGTERM during ``reproduce``'s writing end with status
#: 0), and the check raises it again before the rename.
BEFORE_COMMIT: list = []


def _before_commit() -> None:
    for check in BEFORE_COMMIT:
        check()


def sha256(path: Path) -> str:
    """Hex SHA-256 of a file's bytes."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def _fsync(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def temporary_name(path) -> Path:
    """The temporary sibling :func:`atomic_file` and :func:`atomic_directory` write first.

    Parameters
    ----------
    path : str or Path
        The final name.

    Returns
    -------
    Path
        ``.NAME.PID.tmp`` in the same directory.

    Examples
    --------
    >>> import os
    >>> temporary_name("out/x.csv") == Path(f"out/.x.csv.{os.getpid()}.tmp")
    True
    """
    path = Path(path)
    return path.with_name(f".{path.name}.{os.getpid()}.tmp")


def is_read_only(path) -> bool:
    """Whether ``path`` is an existing file that nobody may write (no write bit set), which
    :func:`atomic_file` refuses to replace (even for root, whom ``os.access`` lets by).

    Parameters
    ----------
    path : str or Path
        Any path.

    Returns
    -------
    bool
        False for a missing file, a directory or a device.

    Examples
    --------
    >>> is_read_only("/nonexistent/file")
    False
    """
    try:
        mode = os.stat(path).st_mode
    except OSError:
        return False
    return stat.S_ISREG(mode) and not mode & 0o222


def _renamed(exc: OSError, tmp: Path, path: Path) -> OSError:
    """``exc`` naming the final ``path`` instead of the temporary ``tmp``."""
    if exc.filename is not None and Path(exc.filename) == tmp:
        return type(exc)(exc.errno, exc.strerror, str(path))
    return exc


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
        replaced, and must not be.  A symbolic link is written through: its target is
        replaced (atomically, in the target's directory) and the link stays.  The new
        file keeps the mode of the one it replaces.

    Raises
    ------
    PermissionError
        ``path`` is a read-only file (:func:`is_read_only`): it is not replaced.  An
        ``OSError`` while writing names ``path``, not the temporary name.
    """
    path = Path(path)
    if path.is_symlink():
        path = Path(os.path.realpath(path))     # write the target, keep the link
    if path.exists() and not path.is_file():
        yield path                  # a device or a pipe (/dev/stdout): nothing to replace
        return
    if is_read_only(path):
        raise PermissionError(errno.EACCES, "read-only file, not replaced", str(path))
    mode = stat.S_IMODE(path.stat().st_mode) if path.exists() else None
    tmp = temporary_name(path)
    try:
        try:
            yield tmp
            _fsync(tmp)
            if mode is not None:
                os.chmod(tmp, mode)
            _before_commit()
            os.replace(tmp, path)
        except OSError as exc:
            raise _renamed(exc, tmp, path) from None
    finally:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()


def foreign_reason(path) -> str | None:
    """Why directory ``path`` is not one that :func:`atomic_directory` completed and that
    nobody changed since (``None``: it is one, and may be replaced).

    It is one if its ``manifest.json`` is this program's (a JSON object whose
    ``"command"`` is ``"polarsmc reproduce"``, with a ``"files"`` table of checksums) and
    the directory holds exactly those regular files, with those checksums, and the
    manifest.

    Parameters
    ----------
    path : str or Path
        An existing directory.

    Returns
    -------
    str or None
        The first difference found, in words.
    """
    path = Path(path)
    try:
        manifest = json.loads((path / MANIFEST).read_text())
    except FileNotFoundError:
        return f"it has no {MANIFEST}"
    except (OSError, ValueError):
        return f"its {MANIFEST} is not a JSON manifest"
    if not isinstance(manifest, dict) or manifest.get("command") != COMMAND:
        return f"its {MANIFEST} was not written by {COMMAND}"
    files = manifest.get("files")
    if not isinstance(files, dict) or not all(isinstance(h, str) for h in files.values()):
        return f"its {MANIFEST} has no list of files"
    entries = {p.name: p for p in path.iterdir()}
    extra = sorted(set(entries) - set(files) - {MANIFEST})
    if extra:
        return f"it holds {extra[0]!r}, which {MANIFEST} does not list"
    for name, digest in files.items():
        p = entries.get(name)
        if p is None or p.is_symlink() or not p.is_file():
            return f"{name!r}, listed in {MANIFEST}, is missing or not a regular file"
        if sha256(p) != digest:
            return f"{name!r} was changed after {COMMAND} wrote it"
    return None


def is_output_directory(path) -> bool:
    """Whether ``path`` is a directory that :func:`atomic_directory` completed, unchanged
    since: its manifest is this program's and lists exactly the files there, with their
    checksums (see :func:`foreign_reason`).

    Parameters
    ----------
    path : str or Path
        A directory.

    Returns
    -------
    bool
        Whether :func:`atomic_directory` may replace it.

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as d:
    ...     with atomic_directory(Path(d) / "out", {"command": "polarsmc reproduce"}) as t:
    ...         _ = (t / "a.csv").write_text("1")
    ...     before = is_output_directory(Path(d) / "out")
    ...     _ = (Path(d) / "out" / "notes.txt").write_text("mine")
    ...     before, is_output_directory(Path(d) / "out")
    (True, False)
    """
    return Path(path).is_dir() and foreign_reason(path) is None


@contextlib.contextmanager
def atomic_directory(path, record: dict):
    """Yield a temporary directory beside ``path``; on success it becomes ``path``.

    On success a manifest (``record`` plus the SHA-256 of every file) is written last and
    the directory is renamed into place, replacing an earlier output directory (one with
    a manifest).  An existing non-empty directory that is not one (see
    :func:`is_output_directory`) is never touched: it is refused.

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

    Raises
    ------
    FileExistsError
        ``path`` is a non-empty directory that is not an unchanged output directory.
    """
    path = Path(path)
    if path.is_dir() and any(path.iterdir()) and not is_output_directory(path):
        raise FileExistsError(errno.EEXIST, f"not an unchanged output directory "
                              f"({foreign_reason(path)}), not replaced", str(path))
    tmp = temporary_name(path)
    old = path.with_name(f".{path.name}.{os.getpid()}.old")
    shutil.rmtree(tmp, ignore_errors=True)
    try:
        tmp.mkdir(parents=True)
    except OSError as exc:
        raise _renamed(exc, tmp, path) from None
    try:
        yield tmp
        files = {p.name: sha256(p) for p in sorted(tmp.iterdir()) if p.is_file()}
        manifest = dict(record, files=files)
        (tmp / MANIFEST).write_text(json.dumps(manifest, indent=2, sort_keys=True) + "\n")
        for p in tmp.iterdir():
            _fsync(p)
        _before_commit()
        if path.exists():
            os.replace(path, old)
        os.replace(tmp, path)
    finally:
        if old.exists() and not path.exists():      # interrupted between the renames
            os.replace(old, path)
        shutil.rmtree(tmp, ignore_errors=True)
        shutil.rmtree(old, ignore_errors=True)
