"""Pytest hooks for the whole tree; the tests' fixtures are in tests/conftest.py."""

import json
import os
from pathlib import Path

import pytest

# nbval compares a re-execution of each notebook the book build executed
# (_build/jupyter_execute) with the outputs the build stored.  myst-nb keeps what a
# glue() call displays out of the stored notebook, so those mimetypes are not compared;
# the numbers they carry are printed by the cells that assert them.  Source notebooks
# (committed without outputs) are only run, as with --nbval-lax.
GLUE_MIMETYPES = tuple(f"application/papermill.record/{kind}" for kind in (
    "text/plain", "text/markdown", "text/html", "text/latex", "image/png", "image/jpeg",
    "image/svg+xml", "application/json"))

# The comparison is a second execution in a fresh kernel: it checks that every printed
# number comes out bit-identical from a new process.  It depends only on the notebook's
# key (its code and the package, book/_ext/downloads.py: notebook_keys), so a notebook
# the comparison passed is not run again until its key changes: _build/book.keys holds
# the keys the build executed, _build/reproduced.json those nbval has since reproduced.
# POLARSMC_REPRODUCE=all compares every notebook regardless.
ROOT = Path(__file__).resolve().parent
EXECUTED = ROOT / "_build" / "jupyter_execute" / "book"
BUILT = ROOT / "_build" / "book.keys"
REPRODUCED = ROOT / "_build" / "reproduced.json"


def _read(path):
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return {}


def _key_of(executed: Path, keys: dict):
    return keys.get(f"book/{executed.name}")


@pytest.fixture(autouse=True)
def _own_results_store(request, tmp_path_factory, monkeypatch):
    """Tests and doctests get a results store of their own (one per worker): a test may
    monkeypatch a study's internals, which the store's key cannot see.  Notebooks read
    the build's store (in verify mode under make test: polarsmc/studies/store.py)."""
    if type(request.node).__name__ == "IPyNbCell":
        return
    if os.environ.get("POLARSMC_STORE", "").lower() != "off":
        monkeypatch.setenv("POLARSMC_STORE", str(tmp_path_factory.getbasetemp() / "results"))
    monkeypatch.delenv("POLARSMC_STORE_MODE", raising=False)


_OUTCOMES = {}      # executed notebook -> every one of its cells passed (this session)


def pytest_configure(config):
    config._polarsmc_reused = []


def pytest_ignore_collect(collection_path, config):
    path = Path(collection_path)
    if path.suffix != ".ipynb" or path.parent != EXECUTED:
        return None
    if os.environ.get("POLARSMC_REPRODUCE") == "all":
        return None
    key = _key_of(path, _read(BUILT))
    if key is not None and _read(REPRODUCED).get(f"book/{path.name}") == key:
        if not hasattr(config, "workerinput"):
            config._polarsmc_reused.append(path.name)
        return True
    return None


def pytest_collectstart(collector):
    if type(collector).__name__ != "IPyNbFile":
        return
    collector.skip_compare = tuple(collector.skip_compare) + GLUE_MIMETYPES
    if "jupyter_execute" not in collector.path.parts:
        collector.compare_outputs = False


def pytest_runtest_logreport(report):
    path = Path(report.nodeid.split("::", 1)[0])
    if path.suffix != ".ipynb" or (ROOT / path).parent != EXECUTED:
        return
    _OUTCOMES[path.name] = _OUTCOMES.get(path.name, True) and not report.failed


def pytest_sessionfinish(session, exitstatus):
    config = session.config
    if hasattr(config, "workerinput"):
        return
    outcomes = _OUTCOMES
    built = _read(BUILT)
    if not outcomes or not built:
        return
    done = _read(REPRODUCED)
    for name, passed in outcomes.items():
        key = _key_of(EXECUTED / name, built)
        if passed and key is not None:
            done[f"book/{name}"] = key
        else:
            done.pop(f"book/{name}", None)
    REPRODUCED.write_text(json.dumps(done, indent=1, sort_keys=True) + "\n")


def pytest_terminal_summary(terminalreporter, config):
    reused = getattr(config, "_polarsmc_reused", [])
    if reused:
        terminalreporter.write_line(
            f"nbval: {len(reused)} executed notebooks not compared again, already "
            f"reproduced for their current key (_build/reproduced.json; "
            f"POLARSMC_REPRODUCE=all compares them): {', '.join(sorted(reused))}")
