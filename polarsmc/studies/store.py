"""A results store: each heavy study computed once per build and shared by all who ask.

A function decorated with :func:`stored` (a region map, the ledger, a long batch) looks
its result up before computing it.  The entry's key is a SHA-256 of

* every package file the study's module may run (:func:`dependencies`: the module and
  the package modules it imports, transitively), so a change to a law, a kernel or the
  study itself recomputes everything that depends on it, and a change to a plot or to
  another study recomputes nothing;
* ``environment.lock`` beside the package, so another numba or NumPy does too;
* the study's name and its arguments, defaults filled in, written out canonically
  (:func:`canonical`: floats by ``repr``, which round-trips, dataclasses field by field,
  arrays by dtype, shape and bytes).  Arguments that cannot change the result (an
  executor, a progress callback) are left out by the decorator's ``ignore``.

An entry is one file written whole (a temporary file renamed into place), checked on
reading by the SHA-256 that heads it; a damaged or foreign file is computed again.  Two
processes that ask the same question at once (two notebooks of one build) take a lock
on the entry, so the second waits and reads the first's result.  Each entry keeps a
record of who computed it, in how long, and who read it (:func:`records`), which the
book prints (chapter "Environment") so that a reader sees where a number came from.

Where.  ``$POLARSMC_STORE`` names the directory, or ``off``.  Unset, the store is
``_build/results`` of the source checkout the package runs from (a directory holding
``pyproject.toml`` and ``environment.lock``); an installed package has no store unless
the variable names one.  The command line never uses it (:func:`disabled`): a
``polarsmc sweep`` computes what it is asked.  Nothing in the store is committed: a clean build computes
every number.

Modes.  ``$POLARSMC_STORE_MODE=verify`` checks every entry once in the new process (the
entry's record notes it, so another process asking the same question reads it): the
study is computed again and its pickled bytes compared, or, for a study that says how
(``check``), a seeded sample of it is: a region map re-runs a sample of its cells, a
sensitivity map of its points, an initial-posture study of its runs.  A
difference raises :class:`StoreMismatch`.  This is the reproducibility check of
``make test`` (see the Makefile).
"""

from __future__ import annotations

import contextlib
import dataclasses
import enum
import fcntl
import functools
import hashlib
import inspect
import json
import os
import pickle
import time
from pathlib import Path

import numpy as np

__all__ = ["stored", "canonical", "directory", "package_key", "dependencies", "study_key",
           "records", "label", "prune", "records_markdown", "disabled", "StoreMismatch",
           "recheck_sample"]

PACKAGE = Path(__file__).resolve().parents[1]
ROOT = PACKAGE.parent
#: First bytes of every entry; the 32-byte SHA-256 of the pickled result follows.
MAGIC = b"polarsmc-result\n"
_LABEL = [os.environ.get("POLARSMC_STORE_LABEL", "")]
_VERIFIED: set[str] = set()


class StoreMismatch(RuntimeError):
    """A recomputed study differs from the stored result (``verify`` mode)."""


def label(name: str) -> None:
    """Name the computations of this process (e.g. a chapter) in the store's records.

    Parameters
    ----------
    name : str
        What :func:`records` shows as ``computed_by`` and ``read_by``.

    Examples
    --------
    >>> label("09_region")
    """
    _LABEL[0] = str(name)


def _who() -> str:
    return _LABEL[0] or f"process {os.getpid()}"


_OFF = [0]


@contextlib.contextmanager
def disabled():
    """Within this block the store is off: every study is computed (the CLI's commands).

    Examples
    --------
    >>> with disabled():
    ...     directory() is None
    True
    """
    _OFF[0] += 1
    try:
        yield
    finally:
        _OFF[0] -= 1


def directory() -> Path | None:
    """The store's directory, or None when the store is off.

    Returns
    -------
    Path or None
        ``$POLARSMC_STORE`` unless it is ``off`` or empty; else ``_build/results`` of
        the source checkout, if the package runs from one; else None.
    """
    if _OFF[0]:
        return None
    env = os.environ.get("POLARSMC_STORE")
    if env is not None:
        return None if env.strip().lower() in ("", "off") else Path(env)
    if (ROOT / "pyproject.toml").is_file() and (ROOT / "environment.lock").is_file():
        return ROOT / "_build" / "results"
    return None


def _name(path: Path) -> str:
    path = Path(path).resolve()
    return path.relative_to(PACKAGE).as_posix() if path.is_relative_to(PACKAGE) \
        else str(path)


def _files(paths) -> str:
    h = hashlib.sha256()
    for path in sorted(paths):
        h.update(_name(path).encode() + b"\0")
        h.update(hashlib.sha256(path.read_bytes()).digest())
    lock = ROOT / "environment.lock"
    if lock.is_file():
        h.update(b"lock\0" + hashlib.sha256(lock.read_bytes()).digest())
    return h.hexdigest()


@functools.lru_cache(maxsize=1)
def package_key() -> str:
    """SHA-256 of the package's Python files and of the lock beside it.

    Returns
    -------
    str
        64 hex digits; it changes when any file of the package or the lock does.
    """
    return _files(p for p in PACKAGE.rglob("*.py") if "__pycache__" not in p.parts)


def dependencies(path) -> list[Path]:
    """The package files a study's module may run: the module, every package module it
    imports, transitively (any ``import`` statement, top-level or inside a function:
    :mod:`polarsmc.base.numba_cache`'s scan), and every ``__init__.py``.

    Parameters
    ----------
    path : str or Path
        A module file of the package.

    Returns
    -------
    list of Path
        Sorted.  A law, a kernel or a parameter record that a study runs is in it; an
        output module (plotting, the CLI) or another study it does not import is not.
        For a module outside the package: it and every package file.

    Examples
    --------
    >>> names = {p.name for p in dependencies(PACKAGE / "studies" / "regions.py")}
    >>> {"regions.py", "sampled.py", "sliding.py"} <= names, "plotting.py" in names
    (True, False)
    """
    from ..base.numba_cache import _scan

    start = Path(path).resolve()
    everything = {p for p in PACKAGE.rglob("*.py") if "__pycache__" not in p.parts}
    if not start.is_file():                   # defined interactively: no file to read
        return sorted(everything)
    if not start.is_relative_to(PACKAGE):     # a study of a user's (or a test's) own
        return sorted(everything | {start})
    covered, todo = {start}, [start]
    while todo:
        for q in _scan(PACKAGE, todo.pop())[1] - covered:
            covered.add(q)
            todo.append(q)
    return sorted(covered | {p for p in everything if p.name == "__init__.py"})


@functools.lru_cache(maxsize=None)
def study_key(path) -> str:
    """SHA-256 of :func:`dependencies` of a study's module and of the lock.

    Parameters
    ----------
    path : str or Path
        The study's module file.

    Returns
    -------
    str
        64 hex digits; it changes when a file the study may run changes, or the lock.
    """
    return _files(dependencies(path))


def canonical(value):
    """A JSON-able form of ``value`` that two equal arguments share and unequal ones don't.

    Parameters
    ----------
    value : object
        None, bool, int, float, str, enum, tuple, list, dict, set, NumPy scalar or
        array, or a dataclass of those.

    Returns
    -------
    object
        Lists, strings and numbers only.

    Raises
    ------
    TypeError
        For anything else (a function, an open file): such an argument has no key.

    Examples
    --------
    >>> canonical((1, 0.1, "a"))
    ['tuple', 1, '0.1', 'a']
    >>> canonical(0.1) == canonical(0.1 + 1e-18), canonical(0.1) == canonical(0.2)
    (True, False)
    """
    if value is None or isinstance(value, (bool, str)):
        return value
    if isinstance(value, enum.Enum):
        return ["enum", type(value).__qualname__, value.name]
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return repr(float(value))
    if isinstance(value, np.ndarray):
        data = np.ascontiguousarray(value)
        if data.dtype == object:
            return ["object-array", list(data.shape), [canonical(v) for v in data.ravel()]]
        return ["array", data.dtype.str, list(data.shape),
                hashlib.sha256(data.tobytes()).hexdigest()]
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return ["dataclass", f"{type(value).__module__}.{type(value).__qualname__}",
                [[f.name, canonical(getattr(value, f.name))]
                 for f in dataclasses.fields(value)]]
    if isinstance(value, tuple) and hasattr(value, "_fields"):
        return ["namedtuple", type(value).__qualname__,
                [[k, canonical(v)] for k, v in zip(value._fields, value)]]
    if isinstance(value, (tuple, list)):
        return [type(value).__name__, *(canonical(v) for v in value)]
    if isinstance(value, (set, frozenset)):
        return ["set", sorted(json.dumps(canonical(v)) for v in value)]
    if isinstance(value, dict):          # in order: a study's output follows it
        return ["dict", [[canonical(k), canonical(v)] for k, v in value.items()]]
    raise TypeError(f"a stored study's argument must be data, got {type(value).__name__}")


def _key(name: str, arguments: dict, source: str) -> str:
    text = json.dumps([study_key(source), name, canonical(arguments)],
                      separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


def _read(path: Path):
    try:
        blob = path.read_bytes()
    except OSError:
        return None
    head = len(MAGIC)
    payload = blob[head + 32:]
    if blob[:head] != MAGIC or hashlib.sha256(payload).digest() != blob[head:head + 32]:
        return None
    return payload


def _write(path: Path, payload: bytes) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        with open(tmp, "wb") as f:
            f.write(MAGIC + hashlib.sha256(payload).digest() + payload)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def _note(meta: Path, update: dict) -> None:
    try:
        record = json.loads(meta.read_text())
    except (OSError, ValueError):
        record = {}
    readers = record.get("read_by", [])
    for who in update.pop("read_by", []):
        if who not in readers:
            readers.append(who)
    record.update(update, read_by=readers)
    tmp = meta.with_name(f".{meta.name}.{os.getpid()}.tmp")
    tmp.write_text(json.dumps(record, indent=1, sort_keys=True) + "\n")
    os.replace(tmp, meta)


def _lookup(name: str, arguments: dict, compute, check=None, source=None):
    where = directory()
    if where is None:
        return compute()
    key = _key(name, arguments, source)
    where.mkdir(parents=True, exist_ok=True)
    path = where / f"{name}-{key[:20]}.pkl"
    meta = path.with_suffix(".json")
    verify = os.environ.get("POLARSMC_STORE_MODE", "").strip().lower() == "verify"
    with open(path.with_suffix(".lock"), "a") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        try:
            payload = _read(path)
            if payload is not None and verify and key not in _VERIFIED:
                try:
                    if json.loads(meta.read_text()).get("verified") == key:
                        _VERIFIED.add(key)
                except (OSError, ValueError):
                    pass
            if payload is not None and not (verify and key not in _VERIFIED):
                _note(meta, {"read_by": [_who()]})
                return pickle.loads(payload)
            start = time.perf_counter()
            if payload is not None and check is not None:   # verify mode, by sample
                result = pickle.loads(payload)
                same, how = check(arguments, result)
                _VERIFIED.add(key)
                if not same:
                    raise StoreMismatch(f"{name}: {how} in a new process differs from "
                                        f"the stored result ({path})")
                _note(meta, {"verified": key, "verified_by": _who(), "verified_how": how,
                             "verify_seconds": round(time.perf_counter() - start, 2)})
                return result
            result = compute()
            seconds = time.perf_counter() - start
            fresh = pickle.dumps(result, protocol=5)
            if payload is not None:            # verify mode: compare, keep the first
                _VERIFIED.add(key)
                if fresh != payload:
                    raise StoreMismatch(
                        f"{name}: recomputed in a new process, the result differs from "
                        f"the stored one ({path})")
                _note(meta, {"verified": key, "verified_by": _who(),
                             "verify_seconds": round(seconds, 2)})
                return result
            _write(path, fresh)
            _note(meta, {"study": name, "key": key, "depends": study_key(source),
                         "source": _name(source),
                         "computed_by": _who(),
                         "seconds": round(seconds, 2),
                         "arguments": json.dumps(canonical(arguments))[:2000]})
            return result
        finally:
            fcntl.flock(lock, fcntl.LOCK_UN)


def recheck_sample(population, share: float, least: int) -> np.ndarray:
    """Verify mode's seeded sample for a study's ``check``: ``share`` of ``population``
    (an int n for ``range(n)``, or an array), at least ``least`` of it, sorted; the same
    draw in every process.

    Examples
    --------
    >>> recheck_sample(10, 0.1, 3).tolist()
    [2, 4, 8]
    """
    n = population if isinstance(population, (int, np.integer)) else len(population)
    size = min(n, max(least, int(np.ceil(share * n))))
    return np.sort(np.random.default_rng(20041).choice(population, size=size,
                                                       replace=False))


def stored(name: str | None = None, *, ignore: tuple[str, ...] = (), check=None):
    """Decorate a study so that each question is computed once per package and lock.

    Parameters
    ----------
    name : str, optional
        The study's name in the store (default: module and function name).
    ignore : tuple of str
        Arguments that cannot change the result (an executor, a progress callback).
    check : callable, optional
        How verify mode checks a stored entry instead of computing it whole:
        ``check(arguments, stored) -> (same, how)``, which recomputes a part (a seeded
        sample of a map's runs) and says what it compared.  Default: the whole study
        is computed again and its pickled bytes compared.

    Returns
    -------
    callable
        The decorator.  The decorated function takes the same arguments; its
        ``uncached`` attribute is the original.

    Examples
    --------
    >>> @stored("doc-square")
    ... def square(x):
    ...     return x * x
    >>> square(3), square.uncached(3)
    (9, 9)
    """
    def decorate(fn):
        signature = inspect.signature(fn)
        source = inspect.getsourcefile(fn) or "<interactive>"
        study = name or f"{fn.__module__.rsplit('.', 1)[-1]}.{fn.__qualname__}"

        @functools.wraps(fn)
        def wrapper(*args, **kwargs):
            bound = signature.bind(*args, **kwargs)
            bound.apply_defaults()
            arguments = {k: v for k, v in bound.arguments.items() if k not in ignore}
            return _lookup(study, arguments, lambda: fn(*args, **kwargs), check, source)

        wrapper.uncached = fn
        wrapper.study = study
        return wrapper

    return decorate


def records(where: Path | None = None):
    """What the store holds: one row per entry, who computed it, how long it took, who read it.

    Parameters
    ----------
    where : Path, optional
        The store's directory (default :func:`directory`).

    Returns
    -------
    DataFrame
        Columns ``study, computed_by, seconds, read_by`` (sorted by study), empty when
        the store is off or empty.
    """
    import pandas as pd

    where = directory() if where is None else Path(where)
    rows = []
    if where is not None and where.is_dir():
        for meta in sorted(where.glob("*.json")):
            try:
                r = json.loads(meta.read_text())
            except (OSError, ValueError):
                continue
            if "study" in r and (meta.with_suffix(".pkl")).is_file():
                rows.append({"study": r["study"], "computed_by": r.get("computed_by", ""),
                             "seconds": r.get("seconds", float("nan")),
                             "read_by": ", ".join(r.get("read_by", []))})
    columns = ["study", "computed_by", "seconds", "read_by"]
    return pd.DataFrame(rows, columns=columns).sort_values(
        ["study", "computed_by"], kind="stable").reset_index(drop=True)


def prune(where: Path | None = None) -> int:
    """Delete the entries computed from other versions of their study's files or the lock.

    Parameters
    ----------
    where : Path, optional
        The store's directory (default :func:`directory`).

    Returns
    -------
    int
        How many entries were deleted (their result, record and lock files).
    """
    where = directory() if where is None else Path(where)
    if where is None or not where.is_dir():
        return 0
    gone = 0
    for meta in where.glob("*.json"):
        try:
            record = json.loads(meta.read_text())
            source = PACKAGE / record["source"]       # absolute for one outside
            current = source.is_file() and record.get("depends") == study_key(source)
        except (OSError, ValueError, KeyError, TypeError):
            current = False
        if not current:
            for suffix in (".pkl", ".json", ".lock"):
                meta.with_suffix(suffix).unlink(missing_ok=True)
            gone += 1
    return gone


def records_markdown(where: Path | None = None) -> str:
    """:func:`records` as a Markdown table, one row per study and chapter that computed it.

    Parameters
    ----------
    where : Path, optional
        The store's directory (default :func:`directory`).

    Returns
    -------
    str
        Columns: the study, the chapter that computed it, how many entries (questions),
        their seconds in all, and the other chapters that read them; or a sentence
        when the store is empty.
    """
    table = records(where)
    if table.empty:
        return "The results store holds nothing: no chapter asked for a stored study.\n"
    lines = ["| study | computed in | entries | seconds | read by |",
             "|---|---|---:|---:|---|"]
    for (study, who), rows in table.groupby(["study", "computed_by"], sort=True):
        readers = sorted({r.strip() for text in rows.read_by for r in text.split(",")
                          if r.strip() and r.strip() != who})
        cells = [study, who, str(len(rows)), f"{rows.seconds.sum():.1f}",
                 ", ".join(readers) or "(none other)"]
        lines.append("| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    """``python -m polarsmc.studies.store prune`` or ``... records FILE``."""
    import sys

    args = sys.argv[1:] if argv is None else list(argv)
    if args == ["prune"]:
        print(f"results store: {prune()} outdated entries deleted ({directory()})")
        return 0
    if len(args) == 2 and args[0] == "records":
        out = Path(args[1])
        out.parent.mkdir(parents=True, exist_ok=True)
        tmp = out.with_name(f".{out.name}.tmp")
        tmp.write_text(records_markdown())
        os.replace(tmp, out)
        return 0
    print("usage: python -m polarsmc.studies.store prune | records FILE", file=sys.stderr)
    return 2


if __name__ == "__main__":
    raise SystemExit(main())
