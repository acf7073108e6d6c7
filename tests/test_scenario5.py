"""Scenario 5 as printed recedes from the origin; turned toward it, the robot follows the
reference there."""

import numpy as np

from polarsmc import Options, scenario5_toward_origin, scenarios, simulate
from polarsmc.base.enums import Mode
from polarsmc.outputs.plotting import transient_window
from polarsmc.studies.scenario5 import reading_table


def test_the_readings_table_tells_the_printed_scenario_5_from_the_turned_one():
    names, seeds = ["as printed", "toward"], [0, 1]
    runs = simulate([c for c in (scenarios()[4], scenario5_toward_origin()) for _ in seeds],
                    seed=seeds * 2, record_interval=0.01)
    windows = {n: transient_window(runs, 2 * j) for j, n in enumerate(names)}
    rho_eps = Options().rho_eps
    t = reading_table(runs, names, len(seeds), windows=windows, rho_eps=rho_eps)
    assert list(t.index) == names
    printed, toward = t.loc["as printed"], t.loc["toward"]
    assert np.isnan(printed["reference within rho_eps from (s)"])
    assert printed["largest final rho_c (m)"] > 100
    assert toward["reference within rho_eps from (s)"] > 0
    assert toward["largest final rho_c (m)"] < rho_eps
    assert toward["seeds converged (count)"] == 2
    assert toward["controller while tracking"] == Mode.POSITION.label
    assert toward["v_c while tracking"] == "positive"
    assert printed["reference start x, y (m)"] == toward["reference start x, y (m)"]
    assert toward["peak wheel torque (N m)"] == \
        runs.summary()["peak_torque"].iloc[2:].max()
