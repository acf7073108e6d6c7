"""The compiled-code cache: a read-only install and corrupted cache files never stop a run,
and a damaged file is discarded once, not met again by every run."""

import os
import shutil
import struct
import subprocess
import sys
import warnings
from pathlib import Path

import pytest

import polarsmc
from polarsmc.base import numba_cache as _numba_cache

ROOT = Path(__file__).resolve().parents[1]
RUN = "import polarsmc as P; print(P.simulate(P.scenario(1), duration=0.1).status)"
#: One small compiled function: damaging its cache costs a second to compile again.
SMALL = "from polarsmc.model.kinematics import wrap_angle; print(wrap_angle(7.0))"
SMALL_OUT = "0.7168146928204138"


def _python(code, env, cwd):
    full = dict(os.environ, **env)
    full.pop("NUMBA_CACHE_DIR", None) if "NUMBA_CACHE_DIR" not in env else None
    return subprocess.run([sys.executable, "-W", "default", "-c", code], env=full,
                          cwd=cwd, capture_output=True, text=True, timeout=600)


def test_intact_cache_files_pass_the_check():
    polarsmc.simulate(polarsmc.scenario(1), duration=0.01)   # compiled, hence cached
    files = list(polarsmc.CACHE_DIR.rglob("*.nb?"))
    assert files and all(_numba_cache.intact(p) for p in files)


def test_cache_directory_is_named_after_the_sources():
    assert polarsmc.CACHE_DIR.name == f"numba-{_numba_cache.source_hash()}"


def test_a_cache_warning_is_one_line_and_a_real_warning():
    msg = _numba_cache.CacheWarning("polarsmc: a message")
    assert warnings.formatwarning(msg, type(msg), __file__, 1) == "polarsmc: a message\n"
    other = warnings.formatwarning(UserWarning("x"), UserWarning, __file__, 1)
    assert "UserWarning: x" in other                          # others are shown as before
    with pytest.warns(RuntimeWarning, match="^polarsmc: a message$"):
        warnings.warn(msg)


def _site(tmp_path):
    """A copy of the package whose own __pycache__ cannot be made (a file is in the way)."""
    site = tmp_path / "site"
    shutil.copytree(ROOT / "polarsmc", site / "polarsmc",
                    ignore=shutil.ignore_patterns("__pycache__"))
    return site


def test_read_only_install_runs_with_one_line_and_leaves_no_temporary(tmp_path):
    """No writable place at all: the package's __pycache__ cannot be made, $HOME and
    $XDG_CACHE_HOME lead nowhere.  It warns in one line, compiles into a temporary
    directory, and removes that directory when it exits."""
    site = _site(tmp_path)
    (site / "polarsmc" / "__pycache__").write_text("not a directory")
    blocker, tmp = tmp_path / "blocker", tmp_path / "tmp"
    blocker.write_text("")
    tmp.mkdir()
    env = {"PYTHONPATH": str(site), "HOME": str(blocker), "XDG_CACHE_HOME": str(blocker / "x"),
           "PYTHONDONTWRITEBYTECODE": "1", "TMPDIR": str(tmp)}
    r = _python("import polarsmc.outputs.cli as c; print(c._parser().prog)", env, tmp_path)
    assert r.returncode == 0 and r.stdout.strip() == "polarsmc", r.stderr
    r = _python(SMALL + "; import polarsmc; print(polarsmc.CACHE_DIR.parent.parent, "
                "len(list(polarsmc.CACHE_DIR.rglob('*.nb?'))))", env, tmp_path)
    assert r.returncode == 0, r.stderr
    value, where, n_files = r.stdout.split()
    assert value == SMALL_OUT and Path(where) == tmp and int(n_files) >= 2   # it did cache
    assert r.stderr.startswith("polarsmc: no writable cache directory"), r.stderr
    assert r.stderr.count("\n") == 1, r.stderr
    assert list(tmp.iterdir()) == []                        # removed at exit


def test_an_unwritable_numba_cache_dir_is_said_once(tmp_path):
    site = _site(tmp_path)
    (tmp_path / "file").write_text("")
    unwritable = tmp_path / "file" / "cache"                # cannot be made
    env = {"PYTHONPATH": str(site), "NUMBA_CACHE_DIR": str(unwritable)}
    r = _python(SMALL + "; import polarsmc; print(polarsmc.CACHE_DIR.parent)", env, tmp_path)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == [SMALL_OUT, str(site / "polarsmc" / "__pycache__")]
    assert r.stderr.startswith(f"polarsmc: $NUMBA_CACHE_DIR ({unwritable}) is not writable")
    assert r.stderr.count("\n") == 1, r.stderr


@pytest.fixture(scope="module")
def warm_cache(tmp_path_factory):
    """A cache of our own holding the loop and SMALL, seeded from the package's."""
    root = tmp_path_factory.mktemp("cache")
    if polarsmc.CACHE_DIR.is_dir():
        shutil.copytree(polarsmc.CACHE_DIR, root / polarsmc.CACHE_DIR.name)
    r = _python(RUN + "\n" + SMALL, {"NUMBA_CACHE_DIR": str(root)}, ROOT)
    assert r.returncode == 0, r.stderr
    return root / polarsmc.CACHE_DIR.name


def _copy(warm_cache, tmp_path):
    target = tmp_path / warm_cache.name
    shutil.copytree(warm_cache, target)
    return target


def _files(target, function):
    """A cached function's index and object files: ``module.name-LINE.pyXY[.N].nb?``."""
    index = next(target.rglob(f"{function}-*.nbi"))
    return index, sorted(index.parent.glob(index.name[:-len("nbi")] + "*.nbc"))


def _sections(blob, elf):
    """The ELF object at ``elf`` in ``blob``: {name: (offset, size)}, and where its section
    table starts."""
    shoff, = struct.unpack_from("<Q", blob, elf + 0x28)
    shnum, shstrndx = struct.unpack_from("<HH", blob, elf + 0x3C)
    headers = [struct.unpack_from("<IIQQQQ", blob, elf + shoff + 64 * i) for i in range(shnum)]
    names = elf + headers[shstrndx][4]
    sections = {bytes(blob[names + h[0]:blob.index(b"\0", names + h[0])]).decode():
                (elf + h[4], h[5]) for h in headers}
    return sections, elf + shoff


def _damage(path, how):
    """Damage a cache file in place as a disk or a crash might, leaving numba's framing
    (the index, the pickle, the ELF header) intact where the damage is deeper."""
    blob = bytearray(path.read_bytes())
    if how == "truncated index":
        del blob[40:]
    elif how == "cut object":
        del blob[len(blob) // 2:]
    else:
        sections, table = _sections(blob, blob.find(b"\x7fELF"))
        if how == "garbled code":               # an int3 in every byte: SIGTRAP if run
            offset, size = max((sections[s] for s in (".text", ".ltext")), key=lambda s: s[1])
            blob[offset:offset + size] = b"\xcc" * size
        else:                                   # LLVM ERROR: invalid sh_type (abort)
            blob[table + 64:table + 4 * 64] = b"\x5a" * (3 * 64)
    path.write_bytes(bytes(blob))


def _recovers(code, out, target, damaged):
    """A run on a damaged cache: it ends well, says so in one line, compiles again
    (the damaged file is whole again), and the next run says nothing."""
    before = damaged.read_bytes()
    env = {"NUMBA_CACHE_DIR": str(target.parent)}
    r = _python(code, env, ROOT)
    assert r.returncode == 0, (r.returncode, r.stderr[-2000:])
    assert r.stdout.strip() == out
    assert r.stderr.startswith("polarsmc: discarded a damaged compiled-code cache file")
    assert r.stderr.count("\n") == 1 and str(damaged) in r.stderr, r.stderr
    assert damaged.read_bytes() != before and _numba_cache.intact(damaged)
    again = _python(code, env, ROOT)
    assert again.returncode == 0 and again.stderr == "", again.stderr


@pytest.mark.parametrize("damage", ["truncated index", "cut object", "garbled code",
                                    "garbled section table"])
def test_a_damaged_cache_file_is_discarded_and_compiled_again(damage, warm_cache, tmp_path):
    """Before the checksums, garbled code crashed every run (SIGTRAP, 133) and a garbled
    section table aborted it (LLVM ERROR, 134), and the file was never discarded."""
    target = _copy(warm_cache, tmp_path)
    index, objects = _files(target, "kinematics.wrap_angle")
    damaged = index if damage == "truncated index" else objects[0]
    _damage(damaged, damage)
    _recovers(SMALL, SMALL_OUT, target, damaged)


def test_the_loop_with_garbled_code_is_compiled_again(warm_cache, tmp_path):
    target = _copy(warm_cache, tmp_path)
    index, objects = _files(target, "sampled.run_block")
    _damage(objects[0], "garbled code")
    _recovers(RUN, "['ok']", target, objects[0])


def test_a_directory_in_the_cache_is_no_damage(warm_cache, tmp_path):
    """A directory named like a cache file, in the way of one or not, is never read as a
    file: no warning, ever; the one in the way is replaced when the file is written."""
    target = _copy(warm_cache, tmp_path)
    index, objects = _files(target, "kinematics.wrap_angle")
    objects[0].unlink()
    (objects[0] / "inside").mkdir(parents=True)
    (target / "stray.f-1.py311.1.nbc").mkdir()
    for _ in range(2):
        r = _python(SMALL, {"NUMBA_CACHE_DIR": str(tmp_path)}, ROOT)
        assert r.returncode == 0 and r.stdout.strip() == SMALL_OUT, r.stderr
        assert r.stderr == ""
    assert objects[0].is_file() and _numba_cache.intact(objects[0])


def test_a_damaged_file_replaced_while_it_is_read_is_not_deleted(warm_cache, tmp_path,
                                                                 monkeypatch):
    """A damaged file is deleted only if it is still the file that was read: one that
    another process renamed into place meanwhile is left alone."""
    target = _copy(warm_cache, tmp_path)
    _, objects = _files(target, "kinematics.wrap_angle")
    path, good = objects[0], objects[0].read_bytes()
    fresh = tmp_path / "fresh"
    fresh.write_bytes(good)

    def writer_lands(blob):                       # the read saw a damaged file
        os.replace(fresh, path)
        return None

    monkeypatch.setattr(_numba_cache, "_payload", writer_lands)
    with pytest.warns(RuntimeWarning, match="discarded"):
        assert _numba_cache._read(str(path)) is None
    assert path.read_bytes() == good
    monkeypatch.setattr(_numba_cache, "_payload", lambda blob: None)
    with pytest.warns(RuntimeWarning, match="discarded"):
        assert _numba_cache._read(str(path)) is None
    assert not path.exists()                      # the same file: deleted
