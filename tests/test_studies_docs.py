"""The studies' new modules document every public function's arguments and returns in
numpydoc form, as tests/test_docs.py asks of the rest of the public API."""

import importlib
import inspect

import pytest
from numpydoc.docscrape import NumpyDocString

MODULES = ["ablation", "near_origin", "reaching", "refinement", "scenario5", "tracking",
           "scenario_runs", "sensitivity_runs", "statements"]
# the public functions and classes (a constant such as refinement.PASS_MARK is
# documented by the comment beside it, which test_docs checks)
PUBLIC = [(m, n) for m in MODULES
          for n in importlib.import_module(f"polarsmc.studies.{m}").__all__
          if callable(getattr(importlib.import_module(f"polarsmc.studies.{m}"), n))]


def _documented(section):
    return {name.strip().lstrip("*") for p in section for name in p.name.split(",")}


@pytest.mark.parametrize("module, name", PUBLIC, ids=[f"{m}.{n}" for m, n in PUBLIC])
def test_every_argument_and_the_return_are_documented(module, name):
    obj = getattr(importlib.import_module(f"polarsmc.studies.{module}"), name)
    funcs = ([obj] if not inspect.isclass(obj) else
             [f for k, f in vars(obj).items() if inspect.isfunction(f) and not k.startswith("_")])
    for func in funcs:
        doc = NumpyDocString(inspect.getdoc(func) or "")
        params = [p for p in inspect.signature(func).parameters if p != "self"]
        missing = [p for p in params if p not in _documented(doc["Parameters"])]
        assert not missing, f"{func.__qualname__}: Parameters section lacks {missing}"
        assert doc["Returns"], f"{func.__qualname__}: no Returns section"


def test_the_check_sees_an_undocumented_argument():
    def f(a, b):
        """Summary.

        Parameters
        ----------
        a : int

        Returns
        -------
        int
        """
    doc = NumpyDocString(inspect.getdoc(f))
    assert _documented(doc["Parameters"]) == {"a"}
