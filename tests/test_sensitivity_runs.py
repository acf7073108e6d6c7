"""Readings of the sensitivity maps: failed scenarios, maps across systems, and the
sampling load T (q + p / w) that predicts the chattering of the sampled law."""

import numpy as np
import pandas as pd
import pytest

from polarsmc import Gains, Options
from polarsmc.studies.sensitivity_runs import (failed_scenarios, map_by_system,
                                               predicted_chattering, rerun_cells,
                                               sampling_load)

W = 0.01                     # with q = 1, p = 30: load 3 at T = 1 ms, 1.5 at T / 2
SYSTEMS = {"1 ms": Options(boundary_layer=W), "0.5 ms": Options(dt=5e-4, boundary_layer=W)}


@pytest.fixture(scope="module")
def chatter():
    return map_by_system(("q", [1.0]), ("p", [30.0]), SYSTEMS, column="chattering")


def test_failed_scenarios_reads_the_statuses():
    assert failed_scenarios("ok,ok,ok,ok,ok,ok") == set()
    assert failed_scenarios("diverged,ok,ok,ok,ok,stalled") == {1, 6}


def test_the_load_uses_the_maps_axes_and_the_defaults_elsewhere():
    idx = pd.MultiIndex.from_tuples([(2.0, 10.0), (4.0, 20.0)], names=["q", "p"])
    f = pd.DataFrame({"chattering": [0.0, 1.0], "converged": [6, 5]}, index=idx)
    out = sampling_load(f, w=0.5, dt=0.1)
    assert list(out.columns) == ["q", "p", "w", "load", "chattering", "converged"]
    assert np.allclose(out["load"], [0.1 * (2 + 20), 0.1 * (4 + 40)])
    idx = pd.MultiIndex.from_tuples([(0.1, 10.0)], names=["boundary_layer", "p"])
    out = sampling_load(pd.DataFrame({"chattering": [0.0], "converged": [6]}, index=idx))
    assert out["q"].iloc[0] == Gains().q1 and out["w"].iloc[0] == 0.1
    assert out["load"].iloc[0] == pytest.approx(Options().dt * (Gains().q1 + 100.0))


def test_a_load_above_two_chatters_as_predicted_and_half_the_period_stops_it(chatter):
    got = chatter.loc[(1.0, 30.0)]
    assert got["1 ms"] == pytest.approx(predicted_chattering(30.0, 1.0, 1e-3), rel=0.02)
    assert got["0.5 ms"] < 1.0                # the foil: load 1.5, no cycle
    assert predicted_chattering(30.0, 1.0, 5e-4) > 50


def test_rerun_cells_runs_each_cell_at_its_own_width(chatter):
    rows = pd.DataFrame({"q": [1.0], "p": [30.0], "w": [W]})
    again = rerun_cells(rows, options=Options(dt=5e-4))
    assert again["chattering"].iloc[0] == chatter.loc[(1.0, 30.0), "0.5 ms"]
    assert again["load"].iloc[0] == pytest.approx(5e-4 * (1.0 + 30.0 / W))
    wide = rerun_cells(rows.assign(w=1.0), options=Options(dt=5e-4))
    assert wide["chattering"].iloc[0] != again["chattering"].iloc[0]   # w was used
