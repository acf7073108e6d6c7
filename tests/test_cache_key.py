"""The compiled-code cache's key covers exactly the sources of compiled code: an edit to a
law compiles again, an edit to a figure does not, and subpackages are covered."""

import ast
import shutil
from pathlib import Path

import pytest

from polarsmc.base import numba_cache as _numba_cache
from polarsmc.base.numba_cache import compiled_sources, source_hash

PACKAGE = _numba_cache.PACKAGE


@pytest.fixture
def tree(tmp_path):
    """A copy of the package's sources, to edit."""
    root = tmp_path / "polarsmc"
    shutil.copytree(PACKAGE, root, ignore=shutil.ignore_patterns("__pycache__"))
    return root


def _append(path, text):
    path.write_text(path.read_text() + text)


def test_a_law_or_a_layout_edit_changes_the_key(tree):
    key = source_hash(tree)
    _append(tree / "laws" / "surfaces.py", "\n# a comment is enough: numba compiled the old file\n")
    assert source_hash(tree) != key
    key = source_hash(tree)
    assert not _numba_cache._scan(tree, tree / "sim" / "layout.py")[0]   # it does not import numba,
    _append(tree / "sim" / "layout.py", "\nWIDTH = 3\n")                 # but the kernels import it
    assert source_hash(tree) != key


def test_a_plotting_or_cli_edit_keeps_the_key(tree):
    key = source_hash(tree)
    for name in ("outputs/plotting.py", "outputs/cli.py", "outputs/files.py",
                 "outputs/animation.py", "sim/simulate.py"):
        text = (tree / name).read_text()
        (tree / name).write_text(text.replace('"""', '"""An edited docstring. ', 1))
    assert source_hash(tree) == key


def test_subpackages_are_covered(tree):
    """A new subpackage: a kernel in ``extra/`` that imports a plain NamedTuple module of
    ``extra/`` and one of another subpackage."""
    (tree / "extra").mkdir()
    (tree / "extra" / "__init__.py").write_text("")
    (tree / "extra" / "shapes.py").write_text("from typing import NamedTuple\n\n\n"
                                            "class Shape(NamedTuple):\n    n: int\n")
    key = source_hash(tree)
    (tree / "extra" / "kernel.py").write_text(
        "from numba import njit\n\nfrom ..sim.layout import LawGains\nfrom .shapes import (\n"
        "    Shape,  # the record\n)\n\n\n@njit(cache=True)\ndef f(s):\n    return s.n\n")
    assert source_hash(tree) != key
    covered = {p.relative_to(tree).as_posix() for p in compiled_sources(tree)}
    assert {"extra/kernel.py", "extra/shapes.py", "sim/layout.py"} <= covered
    key = source_hash(tree)
    _append(tree / "extra" / "shapes.py", "    m: int = 0\n")
    assert source_hash(tree) != key
    key = source_hash(tree)
    (tree / "extra" / "notes.py").write_text('"""Pure Python, imported by no kernel."""\n')
    assert source_hash(tree) == key


def _parsed(root, path):
    """What Python's parser finds in a module: whether it imports numba, and the package
    files it imports (the reference the textual scan is checked against)."""
    package = list(path.relative_to(root).parent.parts)
    numba, modules = False, []
    for node in ast.walk(ast.parse(path.read_bytes())):
        if isinstance(node, ast.Import):
            for alias in node.names:
                parts = alias.name.split(".")
                numba |= parts[0] == "numba"
                if parts[0] == root.name:
                    modules += [parts[1:i] for i in range(1, len(parts) + 1)]
        elif isinstance(node, ast.ImportFrom):
            parts = (node.module or "").split(".") if node.module else []
            if node.level == 0:
                numba |= parts[0] == "numba"
                if parts[0] != root.name:
                    continue
                base = parts[1:]
            else:
                base = package[:len(package) - (node.level - 1)] + parts
            modules += [base] + [base + [a.name] for a in node.names]
    found = {_numba_cache._module_file(root, m) for m in modules}
    return numba, found - {None}


def test_the_textual_scan_finds_what_the_parser_finds():
    """On every module of the package: the same modules importing numba, at least the
    same imports (more would only compile more often), and the same covered files."""
    files = sorted(p for p in PACKAGE.rglob("*.py") if "__pycache__" not in p.parts)
    for path in files:
        numba, imports = _parsed(PACKAGE, path)
        scanned_numba, scanned = _numba_cache._scan(PACKAGE, path)
        assert scanned_numba == numba and imports <= scanned, path
    seeds = [p for p in files if _parsed(PACKAGE, p)[0]]
    covered, todo = set(seeds), list(seeds)
    while todo:
        for q in _parsed(PACKAGE, todo.pop())[1] - covered:
            covered.add(q)
            todo.append(q)
    assert compiled_sources() == sorted(covered)
    names = {p.relative_to(PACKAGE).as_posix() for p in covered}
    assert {"sim/sampled.py", "sim/continuous.py", "sim/registry.py", "sim/layout.py",
            "base/enums.py", "base/numba_cache.py", "laws/sliding.py"} <= names
    assert not names & {"outputs/plotting.py", "outputs/cli.py", "outputs/files.py",
                        "outputs/animation.py", "__init__.py", "sim/simulate.py",
                        "studies/experiments.py"}
