"""The compiled-code cache is polarsmc's alone: other code's cached functions are neither
moved into it, nor read, run or deleted by it.

Before, ``import polarsmc`` pointed numba's cache directory for the whole process at the
package's cache; a test's or a user's ``@njit(cache=True)`` function compiled after it was
cached there, and the next import's check unpickled that file, which imported its module
(running its top-level code) or failed, and then deleted it with a warning (the warning
nbval saw in a notebook when the suite ran on two workers)."""

import os
import subprocess
import sys
from pathlib import Path

import numba
from numba import njit

import polarsmc
from polarsmc.model.kinematics import wrap_angle

ROOT = Path(__file__).resolve().parents[1]

FOREIGN = """\
import os
from numba import njit

with open(os.environ["MARKER"], "a") as f:     # top-level code: who imported me?
    f.write(f"{os.getpid()}\\n")


@njit(cache=True)
def plus_one(x):
    return x + 1.0
"""


@njit(cache=True)
def _foreign(x):
    return x


def test_other_functions_cache_where_numba_puts_them():
    assert numba.config.CACHE_DIR == os.environ.get("NUMBA_CACHE_DIR", "")
    assert not Path(_foreign._cache.cache_path).is_relative_to(polarsmc.CACHE_DIR)
    if not os.environ.get("NUMBA_CACHE_DIR"):                 # numba's own choice
        assert Path(_foreign._cache.cache_path) == Path(__file__).parent / "__pycache__"
    # ours, in the subfolder of its subpackage
    assert Path(wrap_angle._cache.cache_path) == polarsmc.CACHE_DIR / "model"


def _python(code, tmp_path, *path):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"),
               MARKER=str(tmp_path / "marker"),
               PYTHONPATH=os.pathsep.join([str(ROOT), *map(str, path)]))
    return subprocess.run([sys.executable, "-W", "default", "-c", code], env=env,
                          cwd=tmp_path, capture_output=True, text=True, timeout=600)


def test_a_foreign_function_compiled_after_import_is_left_alone(tmp_path):
    """A process imports polarsmc, then compiles a foreign cached function; fresh processes
    then import polarsmc, with and without the foreign module importable: nothing is said,
    the foreign module is not run, its files are kept, and it still loads from them."""
    foreign = tmp_path / "foreign"
    foreign.mkdir()
    (foreign / "foreign_mod.py").write_text(FOREIGN)
    r = _python("import polarsmc, foreign_mod; print(foreign_mod.plus_one(1.0), "
                "polarsmc.CACHE_DIR)", tmp_path, foreign)
    assert r.returncode == 0 and r.stdout.split()[0] == "2.0", r.stderr
    ours = Path(r.stdout.split()[1])
    files = {p: p.read_bytes() for p in tmp_path.rglob("foreign_mod.plus_one-*")}
    assert files
    r = _python("import polarsmc", tmp_path, foreign)       # the module can be imported
    assert r.returncode == 0 and r.stderr == "", r.stderr
    assert (tmp_path / "marker").read_text().count("\n") == 1      # it was not run again
    r = _python("import polarsmc", tmp_path)                # the module cannot be imported
    assert r.returncode == 0 and r.stderr == "", r.stderr
    assert {p: p.read_bytes() for p in tmp_path.rglob("foreign_mod.plus_one-*")} == files
    r = _python("import foreign_mod; print(foreign_mod.plus_one(2.0))", tmp_path, foreign)
    assert r.returncode == 0 and r.stdout.strip() == "3.0", r.stderr
    assert {p: p.read_bytes() for p in tmp_path.rglob("foreign_mod.plus_one-*")} == files
    assert not any(p.is_relative_to(ours) for p in files)      # never in ours
