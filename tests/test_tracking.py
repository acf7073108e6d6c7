"""Measures after the transient: the line is straight, the circle has the reference's
radius, Scenario 4 drives backwards, and the transient itself would read otherwise."""

import pytest

from polarsmc import Options, scenarios, simulate
from polarsmc.model.scenarios import TABLE_II
from polarsmc.studies.tracking import after_transient


@pytest.fixture(scope="module")
def runs():
    return simulate(scenarios([1, 3, 4]), seed=0, record_interval=0.01)


def test_after_the_transient_the_runs_track_their_references(runs):
    line, circle, back = (after_transient(runs, i, 20.0) for i in range(3))
    w = Options().boundary_layer
    assert line["omega_max"] < 0.05 and line["sat_max"] < 0.5 * w
    assert line["ripple"] < 0.05
    v_r, omega_r = TABLE_II[3][:2]
    assert circle["radius"] == pytest.approx(abs(v_r / omega_r), rel=0.01)
    assert back["v_max"] < 0 and back["v_min"] == pytest.approx(TABLE_II[4][0], abs=0.1)


def test_the_transient_itself_fails_the_same_measures(runs):
    # the foil: from t = 0 the law switches and the robot turns
    line = after_transient(runs, 0, 0.0)
    assert line["sat_max"] > Options().boundary_layer and line["omega_max"] > 0.05
