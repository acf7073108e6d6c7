"""Project hygiene: the lock pins every dependency; notebooks are committed without outputs."""

import json
import os
import re
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _name(req: str) -> str:
    return re.split(r"[\s<>=!~;\[]", req, maxsplit=1)[0].lower().replace("_", "-")


def test_every_dependency_is_pinned_with_hashes_in_the_lock():
    meta = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    wanted = {_name(r) for r in meta["dependencies"]}
    for group in meta["optional-dependencies"].values():
        wanted |= {_name(r) for r in group}
    lock = (ROOT / "environment.lock").read_text()
    pins = dict(re.findall(r"^([A-Za-z0-9_.\-]+)==(\S+) \\$", lock, flags=re.M))
    pins = {k.lower().replace("_", "-"): v for k, v in pins.items()}
    missing = wanted - set(pins)
    assert not missing, f"not pinned in environment.lock: {sorted(missing)}"
    assert pins["jupyter-book"] == "1.0.4.post1"
    blocks = re.split(r"^(?=[A-Za-z0-9_.\-]+==)", lock, flags=re.M)[1:]
    assert all("--hash=sha256:" in b for b in blocks)


def test_notebooks_are_committed_without_outputs():
    notebooks = sorted((ROOT / "book").glob("*.ipynb"))
    assert notebooks
    for nb in notebooks:
        data = json.loads(nb.read_text())
        for cell in data["cells"]:
            if cell["cell_type"] == "code":
                assert cell["outputs"] == [] and cell["execution_count"] is None, nb.name


def test_every_notebook_is_in_the_toc():
    toc = (ROOT / "_toc.yml").read_text()
    for nb in (ROOT / "book").glob("*.ipynb"):
        assert f"book/{nb.stem}" in toc, nb.name


MAX_CELL_LINES = 25     # a cell longer than this belongs in the package
MAX_LINE = 80           # the rendered column holds about 80 characters at 1300 px


def test_notebook_cells_are_short_and_fit_the_column():
    problems = []
    for nb in sorted((ROOT / "book").glob("*.ipynb")):
        for i, cell in enumerate(json.loads(nb.read_text())["cells"]):
            if cell["cell_type"] != "code":
                continue
            lines = "".join(cell["source"]).splitlines()
            if len(lines) > MAX_CELL_LINES:
                problems.append(f"{nb.name} cell {i}: {len(lines)} lines")
            problems += [f"{nb.name} cell {i}: a line of {len(line)} characters"
                         for line in lines if len(line) > MAX_LINE]
    assert not problems, "\n".join(problems)


# LaTeX commands whose backslash-letter start is also a Python/JSON escape: written into a
# notebook through a non-raw string, "\rho" becomes a carriage return and "ho", "\theta" a
# tab and "heta", "\nabla" a line break and "abla".  MathJax typesets what is left, so a
# line break inside inline math followed by such a tail is as suspect as a control character.
_CONTROL = re.compile(r"[\x00-\x09\x0b-\x1f\x7f]")
_INLINE_MATH = re.compile(r"(?<!\$)\$(?!\$)(.+?)(?<!\$)\$(?!\$)", re.S)
_TAIL = re.compile(r"\n(ho|heta|au|imes|abla|u|eq|ot|ight|angle)(?![a-z])")


def _lost_escapes(text: str) -> list[str]:
    found = [f"control character {hex(ord(m.group()))}" for m in _CONTROL.finditer(text)]
    for m in _INLINE_MATH.finditer(text):
        tail = _TAIL.search(m.group(1))
        if tail:
            found.append(f"a line break then {tail.group(1)!r} in ${m.group(1)[:40]}$")
    return found


def test_markdown_has_no_lost_escapes():
    problems = []
    for nb in sorted((ROOT / "book").glob("*.ipynb")):
        for i, cell in enumerate(json.loads(nb.read_text())["cells"]):
            if cell["cell_type"] == "markdown":
                problems += [f"{nb.name} cell {i}: {p}"
                             for p in _lost_escapes("".join(cell["source"]))]
    assert not problems, "\n".join(problems)


def test_the_lost_escape_check_sees_the_faults_it_is_for():
    assert _lost_escapes("until $\nho_e$ first changes sign")
    assert _lost_escapes("$s_\theta$")
    assert _lost_escapes("$\rho_c$")
    assert not _lost_escapes("until $\\rho_e$ or\n$\\phi_e$ first changes sign, $a$\nho")


# The SPDX identifiers pyproject.toml may name, and the first line of their licence text.
_LICENCE_HEADINGS = {"MIT": "MIT License"}


def test_the_licence_file_is_the_licence_pyproject_names():
    spdx = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["license"]
    assert spdx in _LICENCE_HEADINGS, f"no licence text known for {spdx!r}"
    text = (ROOT / "LICENSE").read_text()
    assert text.splitlines()[0].strip() == _LICENCE_HEADINGS[spdx]
    assert re.search(r"^Copyright \(c\) \d{4} \S.*$", text, flags=re.M)
    if spdx == "MIT":
        assert "Permission is hereby granted, free of charge" in text


def test_the_citation_file_agrees_with_the_package():
    import yaml

    import polarsmc

    meta = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    cff = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    assert cff["cff-version"] == "1.2.0"
    assert cff["type"] == "software"
    assert isinstance(cff["version"], str)          # quoted, so YAML keeps "0.10" as is
    assert cff["version"] == polarsmc.__version__ == meta["version"]
    assert cff["title"].strip() and cff["message"].strip()
    assert cff["license"] == meta["license"]
    assert cff["authors"] and all(a.get("name") or a.get("family-names")
                                  for a in cff["authors"])
    dois = [r.get("doi") for r in cff.get("references", [])]
    assert "10.1109/TCST.2004.824953" in dois, "the reproduced paper is not referenced"


def test_nbval_checks_the_notebooks_the_book_build_executed():
    """nbval re-runs _build/jupyter_execute and compares outputs; that copy must be current.

    A stale copy (a source edited after `make book`) would be compared with itself and
    the source's change would go untested, so every code cell must match the source.
    """
    executed = ROOT / "_build" / "jupyter_execute" / "book"
    if not executed.is_dir():
        if os.environ.get("POLARSMC_REQUIRE_BROWSER") == "1":
            pytest.fail("the book is not built (required in CI): run `make book`")
        pytest.skip("the book is not built: run `make book` first")
    meta = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["pytest"]
    opts = meta["ini_options"]
    assert "_build/jupyter_execute/book" in opts["testpaths"]
    assert "--nbval" in opts["addopts"] and "--nbval-lax" not in opts["addopts"]
    for source in sorted((ROOT / "book").glob("*.ipynb")):
        built = executed / source.name
        assert built.exists(), f"{source.name} was not executed by the book build"

        def code(path):
            cells = json.loads(path.read_text())["cells"]
            return [c for c in cells if c["cell_type"] == "code"]

        mine, theirs = code(source), code(built)
        assert ["".join(c["source"]) for c in mine] == \
            ["".join(c["source"]) for c in theirs], f"{source.name}: stale; run `make book`"
        assert any(c["outputs"] for c in theirs), f"{built.name} has no outputs"


def _nbval_on(tmp_name, stored, code):
    """Run the project's nbval options on a one-cell executed notebook; pytest's exit code."""
    import subprocess
    import sys

    import nbformat

    where = ROOT / "_build" / "nbval_selftest" / tmp_name / "jupyter_execute"
    where.mkdir(parents=True, exist_ok=True)
    cell = nbformat.v4.new_code_cell(code, execution_count=1, outputs=[
        nbformat.v4.new_output("stream", name="stdout", text=stored)])
    nb = nbformat.v4.new_notebook(cells=[cell])
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3",
                                 "language": "python"}
    path = where / "check.ipynb"
    nbformat.write(nb, path)
    opts = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["pytest"]
    addopts = [o for o in opts["ini_options"]["addopts"] if o != "--doctest-modules"]
    done = subprocess.run([sys.executable, "-m", "pytest", "-q", "-o", "addopts=",
                           *addopts, str(path)], cwd=ROOT, capture_output=True, text=True,
                          timeout=300)
    return done.returncode, done.stdout


def test_the_nbval_comparison_fails_on_a_changed_number_and_ignores_an_address():
    changed, out = _nbval_on("changed", "0.25\n", "print(0.5 / 4 + 0.125 + 1e-9)")
    assert changed == 1 and "mismatch 'stdout'" in out, out
    address, out = _nbval_on("address", "<object object at 0x7f00aa>\n",
                             "print('<object object at 0x55bb01>')")
    assert address == 0, out


def _downloads():
    """book/_ext/downloads.py, the module that keys the book's notebook cache."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "polarsmc_book_downloads", ROOT / "book" / "_ext" / "downloads.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _tiny_repo(root: Path, code="x = 1", prose="# One"):
    """A repository outside git with a one-file package and a two-cell notebook."""
    import nbformat

    (root / "polarsmc").mkdir(exist_ok=True)
    (root / "polarsmc" / "a.py").write_text("A = 1\n")
    for name in ("environment.lock", "pyproject.toml", "_toc.yml"):
        (root / name).write_text(f"{name}\n")
    (root / "book").mkdir(exist_ok=True)
    for stem in ("one", "two"):
        nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_markdown_cell(prose),
                                             nbformat.v4.new_code_cell(f"{code}  # {stem}")])
        nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3",
                                     "language": "python"}
        nbformat.write(nb, root / "book" / f"{stem}.ipynb")
    return ["book/one.ipynb", "book/two.ipynb"]


def test_the_notebook_key_follows_the_package_and_the_code_not_the_prose(tmp_path):
    dl = _downloads()
    notebooks = _tiny_repo(tmp_path)
    first = dl.notebook_keys(notebooks, tmp_path)
    assert set(first) == set(notebooks) and first == dl.notebook_keys(notebooks, tmp_path)
    _tiny_repo(tmp_path, prose="# One, reworded")           # markdown only: same keys
    assert dl.notebook_keys(notebooks, tmp_path) == first
    _tiny_repo(tmp_path, code="x = 2")                       # a code cell: new keys
    assert dl.notebook_keys(notebooks, tmp_path)["book/one.ipynb"] != first["book/one.ipynb"]
    _tiny_repo(tmp_path)
    assert dl.notebook_keys(notebooks, tmp_path) == first
    for changed in ("polarsmc/a.py", "environment.lock"):    # the package or the lock
        before = (tmp_path / changed).read_text()
        (tmp_path / changed).write_text(before + "# changed\n")
        after = dl.notebook_keys(notebooks, tmp_path)
        assert all(after[nb] != first[nb] for nb in notebooks), changed
        (tmp_path / changed).write_text(before)
    assert dl.notebook_keys(notebooks, tmp_path) == first


def test_preparing_the_cache_drops_only_the_notebooks_whose_key_changed(tmp_path):
    import nbformat
    from jupyter_cache import get_cache
    from jupyter_cache.base import CacheBundleIn

    dl = _downloads()
    notebooks = _tiny_repo(tmp_path)
    cache_dir = tmp_path / "cache"
    assert dl.prepare_cache(cache_dir, notebooks, tmp_path) == notebooks   # new cache
    cache = get_cache(cache_dir)

    def store(nb):                 # what an execution leaves: the notebook with outputs
        data = nbformat.read(tmp_path / nb, as_version=4)
        data.cells[1].outputs = [nbformat.v4.new_output("stream", name="stdout", text="1")]
        cache.cache_notebook_bundle(CacheBundleIn(data, str(tmp_path / nb)),
                                    check_validity=False)

    def cached():
        cache = get_cache(cache_dir)         # opened afresh: prepare may wipe the folder
        found = []
        for nb in notebooks:
            try:
                cache.match_cache_notebook(nbformat.read(tmp_path / nb, as_version=4))
                found.append(nb)
            except KeyError:
                pass
        return found

    for nb in notebooks:
        store(nb)
    assert dl.prepare_cache(cache_dir, notebooks, tmp_path) == [] and cached() == notebooks
    _tiny_repo(tmp_path, prose="# prose only")
    assert dl.prepare_cache(cache_dir, notebooks, tmp_path) == [] and cached() == notebooks
    (tmp_path / "polarsmc" / "a.py").write_text("A = 2\n")      # the package changed
    assert dl.prepare_cache(cache_dir, notebooks, tmp_path) == notebooks
    assert cached() == []
    for nb in notebooks:
        store(nb)
    (tmp_path / "book" / "two.ipynb").write_text(
        (tmp_path / "book" / "two.ipynb").read_text().replace("x = 1", "x = 3"))
    assert dl.prepare_cache(cache_dir, notebooks, tmp_path) == ["book/two.ipynb"]
    assert cached() == ["book/one.ipynb"]
    (cache_dir / dl.KEYS_FILE).unlink()          # a cache of unknown provenance: wiped
    assert dl.prepare_cache(cache_dir, notebooks, tmp_path) == notebooks
    assert cached() == []


def _make_dry_run(*what_if):
    import shutil
    import subprocess

    if shutil.which("make") is None:
        pytest.skip("no make")
    args = ["make", "-n", *(f"--what-if={f}" for f in what_if), "test"]
    return subprocess.run(args, cwd=ROOT, capture_output=True, text=True,
                          check=True).stdout


def test_make_test_after_make_book_executes_no_notebook_again():
    if not (ROOT / "_build" / "book.keys").is_file():
        if os.environ.get("POLARSMC_REQUIRE_BROWSER") == "1":
            pytest.fail("the book is not built (required in CI): run `make book`")
        pytest.skip("the book is not built: run `make book` first")
    plan = _make_dry_run()
    if "jcache" in plan:                 # a source is newer than the build: say which
        pytest.skip("a file the book reads changed after `make book`")
    assert "pytest" in plan and "jupyter-book" not in plan, plan
    # foils: a notebook or a package file newer than the build brings the build back
    for newer in ("book/01_introduction.ipynb", "polarsmc/__init__.py", "environment.lock"):
        plan = _make_dry_run(newer)
        assert "downloads.py prepare" in plan and "jcache" in plan and \
            "jupyter-book build" in plan, (newer, plan)


def test_a_project_file_enters_the_key_of_the_notebooks_that_name_it(tmp_path):
    dl = _downloads()
    notebooks = _tiny_repo(tmp_path, code="import json  # data.json")
    (tmp_path / "benchmarks").mkdir()
    (tmp_path / "benchmarks" / "data.json").write_text("{}\n")
    (tmp_path / "benchmarks" / "book.json").write_text("{}\n")
    first = dl.notebook_keys(notebooks, tmp_path)
    (tmp_path / "benchmarks" / "book.json").write_text('{"s": 1}\n')   # named by none
    assert dl.notebook_keys(notebooks, tmp_path) == first
    (tmp_path / "benchmarks" / "data.json").write_text('{"s": 1}\n')
    assert all(dl.notebook_keys(notebooks, tmp_path)[nb] != first[nb] for nb in notebooks)
    _tiny_repo(tmp_path, code="import json")               # the code no longer names it
    plain = dl.notebook_keys(notebooks, tmp_path)
    (tmp_path / "benchmarks" / "data.json").write_text('{"s": 2}\n')
    assert dl.notebook_keys(notebooks, tmp_path) == plain


def test_every_chapter_names_itself_in_the_results_store():
    """A chapter that asks for a stored study must say which chapter it is, so that the
    Environment page can tell the reader where each number was computed."""
    unlabelled = []
    for nb in sorted((ROOT / "book").glob("*.ipynb")):
        cells = json.loads(nb.read_text())["cells"]
        code = [("".join(c["source"]) if isinstance(c["source"], list) else c["source"])
                for c in cells if c["cell_type"] == "code"]
        if code and f'polarsmc.studies.store.label("{nb.stem}")' not in code[0]:
            unlabelled.append(nb.name)
    assert not unlabelled, f"first code cell does not call store.label: {unlabelled}"


#: What a chapter's kernel imports before its first number (chapter 13's first cells).
_KERNEL_IMPORTS = ("import polarsmc.studies.store, polarsmc.studies.regions, numba, "
                   "pandas, matplotlib.pyplot, scipy.integrate, IPython")
_UNCOMPILED = """
import importlib.util, os, sys, sysconfig
{imports}
roots = (sysconfig.get_paths()["purelib"], sys.argv[1])
files = {{getattr(m, "__file__", None) for m in list(sys.modules.values())}}
mine = [f for f in files if f and f.endswith(".py") and f.startswith(roots)]
print(len(mine))
print(*sorted(f for f in mine
              if not os.path.exists(importlib.util.cache_from_source(f))), sep="\\n")
"""


def test_the_modules_a_kernel_imports_are_compiled_to_bytecode():
    """`make venv` installs with --compile-bytecode and `make book` compiles polarsmc.
    Where PYTHONDONTWRITEBYTECODE is set (the build machine), no process writes a .pyc,
    so without them every kernel and every CLI a test starts compiled numba, pandas and
    matplotlib from source again (5.3 s instead of 2.4 s for `polarsmc run --scenario
    all`).  A venv that uv made without the flag has a .pyc for 494 of 11,890 modules."""
    import subprocess
    import sys

    if Path(sys.prefix).resolve() != (ROOT / ".venv").resolve():
        pytest.skip("not the project's venv (`make venv` makes it)")
    if not (ROOT / "_build" / "book.keys").is_file():
        pytest.skip("the book is not built: `make book` compiles polarsmc")
    code = _UNCOMPILED.format(imports=_KERNEL_IMPORTS)
    r = subprocess.run([sys.executable, "-c", code, str(ROOT / "polarsmc")],
                       env=dict(os.environ, PYTHONDONTWRITEBYTECODE="1"),
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    count, *missing = [line for line in r.stdout.splitlines() if line]
    assert int(count) > 500, count                   # the imports did reach the venv
    assert not missing, f"{len(missing)} of {count} imported modules have no .pyc: " \
        f"{missing[:5]}"
