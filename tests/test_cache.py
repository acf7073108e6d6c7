"""The compiled-code cache: a read-only install and corrupted cache files never stop a run."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import polarsmc
from polarsmc.base import numba_cache as _numba_cache

ROOT = Path(__file__).resolve().parents[1]
RUN = "import polarsmc as P; print(P.simulate(P.scenario(1), duration=0.1).status)"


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
    import numba

    assert numba.config.CACHE_DIR == str(polarsmc.CACHE_DIR)


def test_read_only_install_runs_with_one_warning(tmp_path):
    """No writable place at all: the package's __pycache__ cannot be made (a file is in
    the way), $HOME and $XDG_CACHE_HOME lead nowhere.  It warns once and still runs."""
    site = tmp_path / "site"
    shutil.copytree(ROOT / "polarsmc", site / "polarsmc",
                    ignore=shutil.ignore_patterns("__pycache__"))
    (site / "polarsmc" / "__pycache__").write_text("not a directory")
    blocker = tmp_path / "blocker"
    blocker.write_text("")
    env = {"PYTHONPATH": str(site), "HOME": str(blocker), "XDG_CACHE_HOME": str(blocker / "x"),
           "PYTHONDONTWRITEBYTECODE": "1"}
    r = _python("import polarsmc.outputs.cli as c; print(c._parser().prog)", env, tmp_path)
    assert r.returncode == 0 and r.stdout.strip() == "polarsmc", r.stderr
    r = _python(RUN, env, tmp_path)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "['ok']"
    assert r.stderr.count("no writable cache directory") == 1, r.stderr


@pytest.fixture(scope="module")
def warm_cache(tmp_path_factory):
    """A cache of our own, seeded from the package's if there is one."""
    root = tmp_path_factory.mktemp("cache")
    if polarsmc.CACHE_DIR.is_dir():
        shutil.copytree(polarsmc.CACHE_DIR, root / polarsmc.CACHE_DIR.name)
    r = _python(RUN, {"NUMBA_CACHE_DIR": str(root)}, ROOT)
    assert r.returncode == 0, r.stderr
    return root / polarsmc.CACHE_DIR.name


def _loop_files(target):
    idx = next(target.rglob("sampled.run_block-*.nbi"))
    return idx, sorted(idx.parent.glob(idx.name.split(".py")[0] + ".py*.nbc"))


def test_a_file_replaced_while_it_is_checked_is_not_discarded(warm_cache, tmp_path,
                                                              monkeypatch, recwarn):
    """Another process renames a new version of a cache file into place while verify()
    reads the old one: the read fails, but nothing is damaged, so nothing is deleted
    and nothing is said; a file that fails and is still the same file is discarded."""
    target = tmp_path / warm_cache.name
    shutil.copytree(warm_cache, target)
    index, objects = _loop_files(target)
    (target / _numba_cache.STAMP).unlink(missing_ok=True)
    real = _numba_cache.intact

    def racing(path):
        if path == index:                    # the writer's rename lands mid-read
            data = path.read_bytes()
            tmp = path.with_suffix(".tmp")
            tmp.write_bytes(data + b"")
            os.utime(tmp, ns=(1, 1))
            os.replace(tmp, path)
            return False
        return real(path)

    monkeypatch.setattr(_numba_cache, "intact", racing)
    assert _numba_cache.verify(target) == 0
    assert index.exists() and all(p.exists() for p in objects)
    assert not [w for w in recwarn if "polarsmc:" in str(w.message)]
    # the check can fail: the same failure on an unchanged file discards its group
    monkeypatch.setattr(_numba_cache, "intact", lambda p: p != index and real(p))
    (target / _numba_cache.STAMP).unlink(missing_ok=True)
    with pytest.warns(RuntimeWarning, match="discarded"):
        assert _numba_cache.verify(target) >= 2
    assert not index.exists()


@pytest.mark.parametrize("damage", ["truncated index", "garbled object", "cut object"])
def test_a_corrupted_cache_is_discarded_and_recompiled(damage, warm_cache, tmp_path):
    target = tmp_path / warm_cache.name
    shutil.copytree(warm_cache, target)
    index, objects = _loop_files(target)
    if damage == "truncated index":
        index.write_bytes(index.read_bytes()[:20])
    elif damage == "garbled object":
        data = bytearray(objects[0].read_bytes())
        data[100:200] = b"x" * 100
        objects[0].write_bytes(bytes(data))
    else:
        data = objects[0].read_bytes()
        objects[0].write_bytes(data[: len(data) // 2])
    r = _python(RUN, {"NUMBA_CACHE_DIR": str(tmp_path)}, ROOT)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "['ok']"
    assert "RuntimeWarning: polarsmc:" in r.stderr and "Traceback" not in r.stderr
    again = _python(RUN, {"NUMBA_CACHE_DIR": str(tmp_path)}, ROOT)
    assert again.returncode == 0 and "polarsmc:" not in again.stderr, again.stderr
