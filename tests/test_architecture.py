"""The package's layers import downward only: what every layer uses sits at the ground.

base < model < laws < sim < {oracles, studies} < outputs; a module may import from its own
layer or any layer below, never from one above (the package's ``__init__`` and
``__main__`` sit outside the layers: they only re-export and start the command line).
"""

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parent.parent / "polarsmc"
RANK = {"base": 0, "model": 1, "laws": 2, "sim": 3, "oracles": 4, "studies": 4, "outputs": 5}


def _layer(parts):
    return parts[0] if parts and parts[0] in RANK else None


def _imports(path, package):
    """The subpackages of polarsmc that ``path`` imports, with line numbers."""
    here = path.relative_to(package).parts[:-1]
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            if node.level:                          # relative: resolve against the file
                base = list(here[:len(here) - node.level + 1])
                target = base + (node.module.split(".") if node.module else [])
                if not target:                      # 'from .. import X': X is the module
                    target = [node.names[0].name]
            elif node.module and node.module.split(".")[0] == "polarsmc":
                target = node.module.split(".")[1:] or [node.names[0].name]
            else:
                continue
            yield node.lineno, target
        elif isinstance(node, ast.Import):
            for alias in node.names:
                parts = alias.name.split(".")
                if parts[0] == "polarsmc":
                    yield node.lineno, parts[1:]


MODULES = sorted(p for p in PACKAGE.rglob("*.py") if _layer(p.relative_to(PACKAGE).parts))


def _upward(path, package=PACKAGE):
    """``path``'s imports from a layer above its own, or from another of the same rank."""
    own = _layer(path.relative_to(package).parts)
    return [f"line {line}: {'.'.join(target)}" for line, target in _imports(path, package)
            if _layer(target) and _layer(target) != own
            and RANK[_layer(target)] >= RANK[own]]


@pytest.mark.parametrize("path", MODULES, ids=lambda p: p.relative_to(PACKAGE).as_posix())
def test_imports_never_run_upward(path):
    upward = _upward(path)
    assert not upward, f"{path.name} imports from above or beside its layer: {upward}"


def test_every_module_sits_in_a_layer():
    loose = [p.name for p in PACKAGE.glob("*.py") if p.name not in ("__init__.py", "__main__.py")]
    assert not loose, f"modules outside the layers: {loose}"


def test_the_check_sees_an_upward_import(tmp_path):
    # the foil: a model module that imports the simulator, relatively and absolutely
    probe = tmp_path / "polarsmc" / "model" / "kinematics.py"
    probe.parent.mkdir(parents=True)
    probe.write_text((PACKAGE / "model" / "kinematics.py").read_text()
                     + "\nfrom ..sim.params import Options\nimport polarsmc.outputs.cli\n")
    found = _upward(probe, tmp_path / "polarsmc")
    assert [f.split(": ")[1] for f in found] == ["sim.params", "outputs.cli"]
    assert not _upward(PACKAGE / "model" / "kinematics.py")
