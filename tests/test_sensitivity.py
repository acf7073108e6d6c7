"""The sensitivity maps: parameters by name, the chattering index, one cell per batch."""

import numpy as np
import pytest

from polarsmc import Disturbance, Gains, Options, scenarios, simulate
from polarsmc.studies.sensitivity import (PARAMETERS, chattering_index, sensitivity_map,
                                  with_parameters)


def test_with_parameters_sets_both_diagonal_entries_and_the_layer():
    g, o = with_parameters({"q": 3.0, "p": 2.0, "k0": 1.5, "boundary_layer": 0.1})
    assert (g.q1, g.q2, g.p1, g.p2, g.k0, o.boundary_layer) == (3.0, 3.0, 2.0, 2.0, 1.5, 0.1)
    assert g.k3 == Gains().k3 and o.dt == Options().dt


@pytest.mark.parametrize("values, word", [({"Q": 1.0}, "parameter must be one of"),
                                          ({"k0": 0.5}, "k0 must be > 1"),
                                          ({"p": 0.1}, "fm1 must be < p1")])
def test_bad_parameters_are_refused_by_name(values, word):
    with pytest.raises(ValueError, match=word):
        with_parameters(values)


def test_the_chattering_index_is_the_late_variation_per_second():
    case = scenarios()[0]
    res = simulate(case, disturbance=Disturbance(kind="none"), record_interval=1e-3)
    late = res.time >= 20.0
    v, w = res["v"][0, late], res["omega"][0, late]
    by_hand = (np.abs(np.diff(v)).sum() + np.abs(np.diff(w)).sum()) / 10.0
    assert chattering_index(res, after=20.0)[0] == pytest.approx(by_hand, rel=1e-12)
    noisy = simulate(case, seed=0, record_interval=1e-3)        # the Gaussian moves v
    assert chattering_index(noisy, after=20.0)[0] > 100 * by_hand


def test_the_chattering_index_refuses_coarse_records():
    res = simulate(scenarios()[0], record_interval=0.01)
    with pytest.raises(ValueError, match="control period"):
        chattering_index(res, after=20.0)


def test_a_map_cell_is_the_batch_with_those_parameters():
    cases = scenarios()[:2]
    m = sensitivity_map(("q", [10.0, 30.0]), ("p", [1.0]), cases=cases)
    assert list(m.index.names) == ["q", "p"] and len(m) == 2
    g, o = with_parameters({"q": 30.0, "p": 1.0})
    res = simulate(cases, gains=g, options=o, disturbance=Disturbance(kind="none"),
                   record_interval=o.dt)
    assert m.loc[(30.0, 1.0), "chattering"] == chattering_index(res, after=20.0).max()
    assert m.loc[(30.0, 1.0), "settling_time"] == res.summary()["settling_time"].max()
    assert m.loc[(30.0, 1.0), "converged"] == 2


def test_a_switching_layer_chatters_in_the_map():
    # T (q + p / w) = 1e-3 (10 + 100 / 0.01) = 10: far beyond 2
    m = sensitivity_map(("boundary_layer", [0.01, 0.2]), ("p", [100.0]),
                        cases=scenarios()[:1])
    assert m.loc[(0.01, 100.0), "chattering"] > 100
    assert m.loc[(0.2, 100.0), "chattering"] < 1e-6


def test_a_map_needs_two_different_parameters():
    with pytest.raises(ValueError, match="different"):
        sensitivity_map(("q", [1.0]), ("q", [2.0]))
    assert "boundary_layer" in PARAMETERS and "k3_heading" in PARAMETERS


def test_a_map_on_a_process_pool_equals_the_map_here():
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    grid = dict(x=("q", [10.0, 30.0]), y=("p", [1.0, 100.0]), cases=scenarios()[:1])
    here = sensitivity_map(**grid)
    with ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("spawn")) as pool:
        there = sensitivity_map(**grid, executor=pool)
    assert here.equals(there)
