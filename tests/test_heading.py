"""polarsmc.studies.heading: the reduced heading loop and the supervisor's switches."""

import numpy as np
import pandas as pd
import pytest

from polarsmc import Gains, Options, Posture, Switching, scenario, simulate
from polarsmc.studies.heading import (mode_changes, near_saddle_case, reduced_equilibria,
                                      reduced_jacobian, reduced_rates, reduced_surface,
                                      switch_table)

G, W = Gains(), Options().boundary_layer


def test_reduced_surface_vanishes_at_the_equilibria():
    assert reduced_surface(0.0, 0.0, 5.0, 1.0, G.k3) == 0.0
    assert reduced_surface(0.3, 0.0, 5.0, 1.0, G.k3) != 0.0
    th = 0.2
    assert reduced_surface(th, 0.1, -3.0, -1.0, G.k3) == pytest.approx(
        0.1 + G.k3 * th + 3.0 * np.sin(th))


def test_jacobian_matches_the_analytic_linearisation():
    # inside the boundary layer: theta_ddot = -slope thd - (q2 + p2/w) s2
    vr, sigma = 5.0, 1.0
    fast = G.q2 + G.p2 / W
    slope = G.k3 + sigma * vr
    exact = np.array([[0.0, 1.0], [-fast * slope, -slope - fast]])
    assert np.allclose(reduced_jacobian(0.0, vr, sigma, G, W), exact, rtol=1e-6)
    assert reduced_rates(0.0, 0.0, vr, sigma, G, W) == (0.0, 0.0)


def test_equilibria_classify_node_and_saddle():
    eq = reduced_equilibria([(5.0, 1.0, "(17)"), (-12.0, -1.0, "(32)")], G, W)
    assert eq["type"].tolist() == ["stable node", "saddle", "stable node", "saddle"]
    near_pi = eq["theta_e* (rad)"].iloc[1]
    assert abs(reduced_surface(near_pi, 0.0, 5.0, 1.0, G.k3)) < 1e-9
    assert eq["theta_e* (rad)"].iloc[0] == 0.0


def test_near_saddle_case_starts_on_the_reference_point():
    start = Posture(20.0, 0.0, np.pi / 2)
    case = near_saddle_case(-12.0, start, 0.01)
    x, y, th = case.robot.cartesian()
    xr, yr, thr = case.reference.start.cartesian()
    assert (x, y) == pytest.approx((xr, yr))
    assert np.cos(th - thr) == pytest.approx(np.cos(np.pi - 0.01))
    assert case.velocity[0] == pytest.approx(-12.0 * np.cos(np.pi - 0.01))
    assert case.label == "v_r = -12 m/s"


def test_switches_counted_along_a_run_agree_with_the_summary():
    r = simulate([scenario(2)] * 2, seed=[0, 1], switching=Switching(brake=False),
                 record_interval=0.01)
    table = switch_table(r, pd.Index([0, 1], name="seed"))
    for run in (0, 1):
        steps = mode_changes(r, run)
        assert len(steps) == table.loc[run, "switches"]
        if steps:
            assert steps[-1][0] == table.loc[run, "last switch (s)"]
            assert all(a != b for _, a, b, _, _ in steps)
        else:
            assert np.isnan(table.loc[run, "last switch (s)"])
