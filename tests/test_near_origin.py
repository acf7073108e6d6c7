"""The position law near the origin: |u| grows like 1/rho_c unless rho_eps caps it; the
start angle at the origin matters to Scenario 6."""

from dataclasses import replace

import numpy as np

from polarsmc import Case, Disturbance, scenario, simulate
from polarsmc.studies.near_origin import input_size, start_angle_sweep

REF = (25.0, np.pi / 2, 0.0, 4.0, 0.0)
ROBOT = (0.4, -0.2, 1.5, 0.3)


def test_the_input_grows_like_one_over_rho_without_the_cap_and_is_bounded_with_it():
    rhos = np.logspace(-2, -6, 5)
    free = np.array([input_size(r, ROBOT, REF, rho_eps=1e-12) for r in rhos])
    slope = np.polyfit(np.log10(rhos), np.log10(free), 1)[0]
    assert -1.1 < slope < -0.9
    capped = np.array([input_size(r, ROBOT, REF, rho_eps=0.01) for r in rhos])
    assert capped.max() < 1.5 * capped[0]
    # above the cap the two agree: rho_eps only acts below it
    assert input_size(1.0, ROBOT, REF, rho_eps=0.01) == \
        input_size(1.0, ROBOT, REF, rho_eps=1e-12)


def test_the_start_angle_sweep_runs_scenario_6_from_each_angle():
    phis = [0.0, 1.0]
    t = start_angle_sweep(6, phis)
    assert list(t.index) == ["+0.00", "+1.00"]
    sc = scenario(6)
    one = simulate(Case(sc.reference, replace(sc.robot, phi=1.0), label="x"),
                   disturbance=Disturbance(kind="none"), record_interval=None).summary()
    assert t.loc["+1.00", "peak_u1"] == one["peak_u1"].iloc[0]
    assert t.loc["+0.00", "peak_u1"] != t.loc["+1.00", "peak_u1"]
