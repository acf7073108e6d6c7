"""Where numba keeps polarsmc's compiled code, chosen before any function is compiled.

numba invalidates a cached function only when its own source file changes, not when a
function it calls (and compiled into itself) changes in another file: a stale loop could
run an old law.  So the cache lives in a directory named after a hash of all of polarsmc's
source files, and any change to any of them starts a fresh cache.  The directory is, in
order: ``$NUMBA_CACHE_DIR`` if the user set it, the package's own ``__pycache__``, a
per-user cache directory, and as a last resort a temporary directory (with one warning):
a read-only install still runs, it only compiles again in each new process.
"""

from __future__ import annotations

import atexit
import hashlib
import os
import shutil
import tempfile
import warnings
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent
#: The cache directory in use (set by :func:`configure`).
TARGET: Path | None = None
_RETRIED: set = set()


def source_hash() -> str:
    """A short hash of every ``.py`` file of the package (names and contents)."""
    h = hashlib.sha256()
    for path in sorted(PACKAGE.glob("*.py")):
        h.update(path.name.encode())
        h.update(path.read_bytes())
    return h.hexdigest()[:16]


def _writable(directory: Path) -> bool:
    try:
        directory.mkdir(parents=True, exist_ok=True)
    except OSError:
        return False
    return os.access(directory, os.W_OK | os.X_OK)


def _user_cache() -> Path:
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "polarsmc"


def cache_root() -> tuple[Path, bool]:
    """The directory to cache in, and whether it persists across processes."""
    user = os.environ.get("NUMBA_CACHE_DIR")
    candidates = [Path(user)] if user else []
    candidates += [PACKAGE / "__pycache__", _user_cache()]
    for c in candidates:
        if _writable(c):
            return c, True
    return Path(tempfile.mkdtemp(prefix="polarsmc-numba-")), False


def configure() -> Path:
    """Point numba's cache at ``<root>/numba-<source hash>``; returns that directory."""
    import numba

    root, persistent = cache_root()
    if not persistent:
        warnings.warn("polarsmc: no writable cache directory (package, $NUMBA_CACHE_DIR, "
                      f"{_user_cache()}); compiled code is cached in {root} for this "
                      "process only", RuntimeWarning, stacklevel=3)
    global TARGET
    target = root / f"numba-{source_hash()}"
    numba.config.CACHE_DIR = str(target)
    TARGET = target
    if root == PACKAGE / "__pycache__":          # ours alone: drop caches of older sources
        for old in root.glob("numba-*"):
            if old != target:
                shutil.rmtree(old, ignore_errors=True)
    if persistent:
        verify(target)
        atexit.register(record, target)
    return target


MANIFEST = "polarsmc-manifest.json"


def _entries(target: Path):
    return sorted(p for p in target.rglob("*") if p.suffix in (".nbi", ".nbc"))


def _digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _group(path: Path) -> list[Path]:
    """A cached function's index and its object files: ``name-LINE.pyXY[.N].nb?``."""
    stem = path.name.split(".py")[0]
    return [p for p in path.parent.iterdir() if p.name.split(".py")[0] == stem]


def verify(target: Path) -> int:
    """Delete the cached functions whose files differ from the manifest written when they
    were last known good (a truncated index or a garbled object file would otherwise make
    numba fail, or LLVM abort the process).  Returns how many files were discarded."""
    import json

    manifest = target / MANIFEST
    try:
        known = json.loads(manifest.read_text())
    except (OSError, ValueError):
        return 0
    bad = set()
    for rel, digest in known.items():
        path = target / rel
        try:
            ok = _digest(path) == digest
        except OSError:
            continue                      # gone: numba compiles it again
        if not ok:
            bad.update(_group(path))
    for path in bad:
        try:
            path.unlink()
        except OSError:
            pass
    if bad:
        warnings.warn(f"polarsmc: discarded {len(bad)} corrupted compiled-code cache file(s) "
                      f"in {target}; they are compiled again", RuntimeWarning, stacklevel=3)
    return len(bad)


def record(target: Path) -> None:
    """Write the manifest of the cache as it is now (written whole or not at all)."""
    import json

    if not target.is_dir():
        return
    try:
        data = {str(p.relative_to(target)): _digest(p) for p in _entries(target)}
        tmp = target / (MANIFEST + f".{os.getpid()}.tmp")
        tmp.write_text(json.dumps(data, indent=0, sort_keys=True))
        os.replace(tmp, target / MANIFEST)
    except OSError:
        pass


def purge(target: Path) -> None:
    """Delete every cached file (after numba failed to load one)."""
    for p in _entries(target):
        try:
            p.unlink()
        except OSError:
            pass


def call_recovering(func, *args):
    """Call a compiled function; if loading its cached code fails (a corrupted file the
    manifest did not know), discard the cache, warn, and compile afresh."""
    import pickle

    try:
        return func(*args)
    except (pickle.UnpicklingError, EOFError, UnicodeDecodeError) as exc:
        if TARGET is None or not _entries(TARGET) or id(func) in _RETRIED:
            raise
        purge(TARGET)
        _RETRIED.add(id(func))
        warnings.warn(f"polarsmc: the compiled-code cache in {TARGET} could not be read "
                      f"({type(exc).__name__}); it was discarded and the code compiled "
                      "again", RuntimeWarning, stacklevel=3)
        return func(*args)
