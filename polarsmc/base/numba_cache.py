"""Where and how numba caches polarsmc's compiled code, set up before any function is compiled.

Scope.  Only polarsmc's own functions use this cache: a locator put first in numba's list
(:class:`Locator`) claims a function whose source file is inside the package and points it
at ``<root>/numba-<key>/<its subpackage's path>``; any other ``@njit(cache=True)`` function
of the process (a user's, a test's) is cached wherever numba would cache it without
polarsmc (``numba.config.CACHE_DIR`` is left alone), so this module never reads, checks or
deletes a file it did not write.  ``$NUMBA_CACHE_LOCATOR_CLASSES``, if set, replaces
numba's list and with it this locator.

Key.  numba invalidates a cached function only when its own source file changes, not when
a function or constant it compiled in from another file changes: a stale loop could run an
old law.  So the directory is named after a hash (:func:`source_hash`) of the sources of
compiled code, subpackages included: every module under the package that imports numba,
and every package module those import, transitively (through any ``import`` statement,
top-level or not; compiled code reaches another module's functions and constants only
through one).  A ``NamedTuple`` module such as ``layout`` is covered because the kernels
import it; output modules such as ``plotting``, ``cli`` or ``files`` are not, so an edit
there compiles nothing again.  The rule is computed from the sources, not listed, so it
cannot go stale; the import statements are found by a textual scan that the tests check
against Python's own parser.

Checks.  Every index and object file written here starts with :data:`MAGIC` and the SHA-256
of the rest (:class:`CheckedFile`, which takes the place of numba's ``IndexDataCacheFile``
and is numba's own for any file outside this cache).  numba reads a file only after its
checksum matches, so nothing is unpickled that this cache did not write whole, and a
damaged file (a truncated index, an object whose code or section table is garbled, which
made LLVM abort the process on every run) is deleted, with one warning, and its function
compiled again.  A directory in the way of a file is removed when the file is written.

Location.  The root is, in order: ``$NUMBA_CACHE_DIR`` if the user set it (a read-only one
is skipped with one warning), the package's own ``__pycache__``, a per-user cache
directory, and as a last resort a temporary directory, removed when the process exits (with
one warning): a read-only install still runs, it only compiles again in each new process.

Warnings are :class:`CacheWarning` (a ``RuntimeWarning``), shown on one line,
``polarsmc: ...``.
"""

from __future__ import annotations

import atexit
import contextlib
import hashlib
import io
import os
import pickle
import re
import shutil
import tempfile
import warnings
from pathlib import Path

from numba.core import caching

PACKAGE = Path(__file__).resolve().parent.parent
#: The cache directory in use (set by :func:`configure`).
TARGET: Path | None = None
#: The first bytes of every file this cache writes; the 32-byte SHA-256 of the rest follows.
MAGIC = b"polarsmc-numba-cache\n"


class CacheWarning(RuntimeWarning):
    """A problem with the compiled-code cache: the run goes on, compiling if need be."""


def _warn(message: str) -> None:
    warnings.warn(f"polarsmc: {message}", CacheWarning, stacklevel=3)


def _one_line_warnings() -> None:
    """Show a :class:`CacheWarning` as its message alone (one line); any other warning as
    before.  Installed once per process."""
    previous = warnings.formatwarning
    if getattr(previous, "polarsmc", False):
        return

    def formatwarning(message, category, filename, lineno, line=None):
        if issubclass(category, CacheWarning):
            return f"{message}\n"
        return previous(message, category, filename, lineno, line)

    formatwarning.polarsmc = True
    warnings.formatwarning = formatwarning


# -- the key -----------------------------------------------------------------------------

_FROM = re.compile(r"^[ \t]*from[ \t]+([.\w]+)[ \t]+import[ \t]*(\([^)]*\)|.*(?:\\\n.*)*)",
                   re.M)
_IMPORT = re.compile(r"^[ \t]*import[ \t]+(.*(?:\\\n.*)*)", re.M)


def _names(text: str) -> list[str]:
    """The imported names of an import list: ``a.b as c, d`` gives ``['a.b', 'd']``."""
    text = re.sub(r"#.*", "", text).replace("\\\n", " ").strip("() \t\n")
    return [part.split()[0] for part in text.split(";")[0].split(",") if part.split()]


def _module_file(root: Path, parts) -> Path | None:
    """The file of the package module ``parts`` (a module or a subpackage), if any."""
    base = root.joinpath(*parts)
    for candidate in (base.with_suffix(".py") if parts else None, base / "__init__.py"):
        if candidate is not None and candidate.is_file():
            return candidate
    return None


def _scan(root: Path, path: Path) -> tuple[bool, set[Path]]:
    """Whether the module at ``path`` imports numba, and the package files it imports."""
    text = path.read_text(encoding="utf-8")
    package = list(path.relative_to(root).parent.parts)
    numba, modules = False, []
    for dotted in (n for m in _IMPORT.finditer(text) for n in _names(m.group(1))):
        parts = dotted.split(".")
        numba |= parts[0] == "numba"
        if parts[0] == root.name:
            modules += [parts[1:i] for i in range(1, len(parts) + 1)]
    for m in _FROM.finditer(text):
        dotted, names = m.group(1), _names(m.group(2))
        level = len(dotted) - len(dotted.lstrip("."))
        parts = [p for p in dotted[level:].split(".") if p]
        if level == 0:
            numba |= parts[0] == "numba"
            if parts[0] != root.name:
                continue
            base = parts[1:]
        elif level - 1 <= len(package):
            base = package[:len(package) - (level - 1)] + parts
        else:
            continue
        modules += [base] + [base + [n] for n in names if n != "*"]
    found = {_module_file(root, parts) for parts in modules}
    return numba, found - {None}


def compiled_sources(root: Path = PACKAGE) -> list[Path]:
    """The sources of compiled code: the modules that import numba and the package modules
    they import, transitively (see the module's docstring).

    Parameters
    ----------
    root : Path
        The package directory (its name is the package's); default polarsmc's own.

    Returns
    -------
    list of Path
        The files, sorted.
    """
    files = sorted(p for p in root.rglob("*.py") if "__pycache__" not in p.parts)
    scans = {p: _scan(root, p) for p in files}
    todo = [p for p in files if scans[p][0]]
    covered = set(todo)
    while todo:
        for q in scans[todo.pop()][1] - covered:
            covered.add(q)
            todo.append(q)
    return sorted(covered)


def source_hash(root: Path = PACKAGE) -> str:
    """A short hash of :func:`compiled_sources` under ``root``: their paths and contents.

    Parameters
    ----------
    root : Path
        The package directory; default polarsmc's own.

    Returns
    -------
    str
        16 hexadecimal digits, the name of the cache directory after ``numba-``.

    Examples
    --------
    >>> len(source_hash()), source_hash() == source_hash(PACKAGE)
    (16, True)
    """
    h = hashlib.sha256()
    for path in compiled_sources(root):
        data = path.read_bytes()
        h.update(f"{path.relative_to(root).as_posix()}\0{len(data)}\0".encode())
        h.update(data)
    return h.hexdigest()[:16]


# -- the location ------------------------------------------------------------------------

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
    """Cache polarsmc's compiled code in ``<root>/numba-<source hash>``; returns that
    directory.  Call before any of the package's compiled functions is defined."""
    _one_line_warnings()
    root, persistent = cache_root()
    user = os.environ.get("NUMBA_CACHE_DIR")
    if not persistent:
        atexit.register(shutil.rmtree, root, True)
        _warn(f"no writable cache directory (package, $NUMBA_CACHE_DIR, {_user_cache()}); "
              f"compiled code is cached in {root} for this process only")
    elif user and Path(user) != root:
        _warn(f"$NUMBA_CACHE_DIR ({user}) is not writable; compiled code is cached in {root}")
    global TARGET
    TARGET = root / f"numba-{source_hash()}"
    if root == PACKAGE / "__pycache__":          # ours alone: drop caches of older sources
        for old in root.glob("numba-*"):
            if old != TARGET:
                shutil.rmtree(old, ignore_errors=True)
    impl = getattr(caching, "CacheImpl", None) or caching._CacheImpl
    if Locator not in impl._locator_classes:
        impl._locator_classes.insert(0, Locator)
    if not issubclass(caching.IndexDataCacheFile, CheckedFile):
        caching.IndexDataCacheFile = CheckedFile
    return TARGET


def _ours(path) -> bool:
    """Whether ``path`` is inside the cache directory in use."""
    return TARGET is not None and Path(path).resolve().is_relative_to(TARGET.resolve())


class Locator(caching._SourceFileBackedLocatorMixin, caching._CacheLocator):
    """numba's cache locator for a function defined in the package: the function is cached
    in :data:`TARGET`, in the subdirectory of its module's subpackage.  Other functions are
    left to numba's own locators."""

    def __init__(self, py_func, py_file):
        self._py_file = py_file
        self._lineno = py_func.__code__.co_firstlineno
        subpackage = Path(py_file).resolve().parent.relative_to(PACKAGE)
        self._cache_path = str(TARGET / subpackage)

    @classmethod
    def from_function(cls, py_func, py_file):
        """This locator for a function of the package; ``None`` for any other."""
        if TARGET is None or not Path(py_file).resolve().is_relative_to(PACKAGE):
            return None
        return cls(py_func, py_file)

    def get_cache_path(self):
        return self._cache_path

    def ensure_cache_path(self):
        """Make the directory; if it cannot be made, saving fails later, with a warning."""
        with contextlib.suppress(OSError):
            os.makedirs(self._cache_path, exist_ok=True)


# -- the checks --------------------------------------------------------------------------

def _payload(blob: bytes) -> bytes | None:
    """The content of a file this cache wrote, or ``None`` if its checksum does not match."""
    head, payload = blob[:len(MAGIC) + 32], blob[len(MAGIC) + 32:]
    if head != MAGIC + hashlib.sha256(payload).digest():
        return None
    return payload


def intact(path: Path) -> bool:
    """Whether a cache file is whole: its content matches the checksum it was written with
    (nothing of it is unpickled or otherwise run)."""
    return _payload(Path(path).read_bytes()) is not None


def _read(path: str) -> bytes | None:
    """The checked content of a cache file; ``None`` if it is absent, or damaged (it is then
    deleted, with a warning, unless another process has meanwhile replaced it)."""
    try:
        with open(path, "rb") as f:
            blob, read = f.read(), os.fstat(f.fileno())
    except OSError:                     # absent, a directory, unreadable: not in the cache
        return None
    payload = _payload(blob)
    if payload is None:
        with contextlib.suppress(OSError):
            now = os.stat(path)
            if (now.st_dev, now.st_ino) == (read.st_dev, read.st_ino):
                os.unlink(path)
        _warn(f"discarded a damaged compiled-code cache file ({path}); its function is "
              "compiled again")
    return payload


class CheckedFile(caching.IndexDataCacheFile):
    """numba's index and data files of a cached function; in :data:`TARGET` each is written
    with :data:`MAGIC` and its checksum, and read only if the checksum matches (elsewhere
    it is numba's own, unchanged)."""

    def __init__(self, cache_path, filename_base, source_stamp):
        super().__init__(cache_path, filename_base, source_stamp)
        self._checked = _ours(cache_path)

    def _load_index(self):
        if not self._checked:
            return super()._load_index()
        payload = _read(self._index_path)
        if payload is None:
            return {}
        stream = io.BytesIO(payload)
        if pickle.load(stream) != self._version:     # another numba: do not read on
            return {}
        stamp, overloads = pickle.loads(stream.read())
        return overloads if stamp == self._source_stamp else {}

    def _load_data(self, name):
        if not self._checked:
            return super()._load_data(name)
        payload = _read(self._data_path(name))
        if payload is None:                          # numba's load() compiles on OSError
            raise FileNotFoundError(self._data_path(name))
        return pickle.loads(payload)

    def save(self, key, data):
        if not self._checked:
            return super().save(key, data)
        try:
            super().save(key, data)
        except OSError as exc:
            _warn(f"could not write compiled code to {self._cache_path} ({exc}); it is "
                  "compiled again in the next process")

    @contextlib.contextmanager
    def _open_for_write(self, filepath):
        if not self._checked:
            with super()._open_for_write(filepath) as f:
                yield f
            return
        buffer = io.BytesIO()
        yield buffer
        payload = buffer.getvalue()
        if os.path.isdir(filepath) and not os.path.islink(filepath):
            shutil.rmtree(filepath, ignore_errors=True)
        with super()._open_for_write(filepath) as f:
            f.write(MAGIC + hashlib.sha256(payload).digest() + payload)
