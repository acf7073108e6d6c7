"""Where numba keeps polarsmc's compiled code, chosen before any function is compiled.

numba invalidates a cached function only when its own source file changes, not when a
function or constant it compiled in from another file changes: a stale loop could run an
old law.  So the cache lives in a directory named after a hash (:func:`source_hash`) of
the sources of compiled code, subpackages included: every module under the package that
imports numba, and every package module those import, transitively (through any
``import`` statement, top-level or not; compiled code reaches another module's functions
and constants only through one).  A ``NamedTuple`` module such as ``layout`` is covered
because the kernels import it; output modules such as ``plotting``, ``cli`` or ``files``
are not, so an edit there compiles nothing again.  The rule is computed from the sources,
not listed, so it cannot go stale; the import statements are found by a textual scan that
the tests check against Python's own parser.  The directory is, in
order: ``$NUMBA_CACHE_DIR`` if the user set it, the package's own ``__pycache__``, a
per-user cache directory, and as a last resort a temporary directory (with one warning):
a read-only install still runs, it only compiles again in each new process.
"""

from __future__ import annotations

import hashlib
import os
import re
import shutil
import tempfile
import warnings
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent
#: The cache directory in use (set by :func:`configure`).
TARGET: Path | None = None
_RETRIED: set = set()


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
    if persistent and target.is_dir():
        verify(target)
    return target


def _entries(target: Path):
    return sorted(p for p in target.rglob("*") if p.suffix in (".nbi", ".nbc"))


def _group(path: Path) -> list[Path]:
    """A cached function's index and its object files: ``name-LINE.pyXY[.N].nb?``."""
    stem = path.name.split(".py")[0]
    return [p for p in path.parent.iterdir() if p.name.split(".py")[0] == stem]


def _elf_ok(blob: bytes) -> bool:
    """The ELF header of an object file is consistent with its length (a garbled or cut
    object makes LLVM abort the whole process, so it must be caught before)."""
    import struct

    if len(blob) < 64 or blob[:4] != b"\x7fELF" or blob[4] != 2 or blob[5] != 1:
        return False
    e_shoff, = struct.unpack_from("<Q", blob, 0x28)
    e_shentsize, e_shnum, e_shstrndx = struct.unpack_from("<HHH", blob, 0x3A)
    return (e_shentsize == 64 and 0 < e_shnum and e_shstrndx < e_shnum
            and e_shoff + e_shnum * e_shentsize <= len(blob))


def _blobs(obj):
    if isinstance(obj, bytes):
        yield obj
    elif isinstance(obj, (tuple, list)):
        for x in obj:
            yield from _blobs(x)


def intact(path: Path) -> bool:
    """Whether numba can read a cache file: an index unpickles, an object file unpickles
    and its ELF object is whole.  numba writes both by rename, so a file that fails this
    was damaged afterwards."""
    import pickle

    try:
        with open(path, "rb") as f:
            if path.suffix == ".nbi":
                pickle.load(f)
                pickle.loads(f.read())
                return True
            data = pickle.loads(f.read())
    except Exception:  # noqa: BLE001 - whatever a damaged pickle raises
        return False
    elves = [b for b in _blobs(data) if b[:4] == b"\x7fELF"]
    return bool(elves) and all(_elf_ok(b) for b in elves)


#: Sizes and modification times of the cache files last found intact: a file that has not
#: changed since is not unpickled again.
STAMP = "polarsmc-intact.json"


def _signature(path: Path) -> list:
    st = path.stat()
    return [st.st_size, st.st_mtime_ns]


def _unchanged(path: Path, sig: list) -> bool:
    try:
        return _signature(path) == sig
    except FileNotFoundError:
        return False


def verify(target: Path) -> int:
    """Delete the cached functions any of whose files is damaged (a truncated index, a
    garbled object file), so that numba compiles them again instead of failing, or LLVM
    aborting.  Files unchanged since they were last found intact are not read again.
    Returns how many files were discarded."""
    import json

    try:
        known = json.loads((target / STAMP).read_text())
    except (OSError, ValueError):
        known = {}
    bad, seen = set(), {}
    for path in _entries(target):
        if path in bad:
            continue
        rel = str(path.relative_to(target))
        try:
            sig = _signature(path)
        except FileNotFoundError:           # removed by another process meanwhile
            continue
        if known.get(rel) == sig or intact(path):
            seen[rel] = sig
        elif _unchanged(path, sig):         # still the very file that failed: damaged
            bad.update(_group(path))
        # else: another process replaced it (numba writes by rename) while it was read
    for path in bad:
        try:
            path.unlink()
        except OSError:
            pass
    if seen != known:
        try:
            tmp = target / f"{STAMP}.{os.getpid()}.tmp"
            tmp.write_text(json.dumps({k: v for k, v in seen.items()
                                       if not (target / k) in bad}))
            os.replace(tmp, target / STAMP)
        except OSError:
            pass
    if bad:
        warnings.warn(f"polarsmc: discarded {len(bad)} damaged compiled-code cache file(s) "
                      f"in {target}; they are compiled again", RuntimeWarning, stacklevel=3)
    return len(bad)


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
