"""polarsmc.studies.notebook: the glue helper of the book."""

import numpy as np

from polarsmc.studies import notebook


def test_plain_keeps_integers_whole_and_makes_the_rest_float():
    assert type(notebook.plain(np.int32(4))) is int
    assert type(notebook.plain(7)) is int
    assert type(notebook.plain(np.float64(2.5))) is float
    assert type(notebook.plain(2)) is not float
    assert notebook.plain(np.float32(0.25)) == 0.25


def test_keep_glues_every_value_without_display(monkeypatch):
    import myst_nb

    calls = []
    monkeypatch.setattr(myst_nb, "glue", lambda *a, **k: calls.append((a, k)))
    out = notebook.keep(n=np.int64(3), x=np.float64(1.5))
    assert out == {"n": 3, "x": 1.5} and type(out["n"]) is int
    assert calls == [(("n", 3), {"display": False}), (("x", 1.5), {"display": False})]
