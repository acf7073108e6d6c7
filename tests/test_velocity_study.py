"""The velocity chapter's computations (:mod:`polarsmc.studies.velocity`)."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from polarsmc import Disturbance, Options, scenario, simulate
from polarsmc.sim.params import Gains, Velocity
from polarsmc.studies.velocity import (cost_table, envelope, envelope_excess,
                                       kinematic_lyapunov, laws, layer_bound,
                                       reaching_time, reference_class)


@pytest.mark.parametrize("s0", [3.0, 0.04, -0.5])
def test_the_envelope_solves_the_comparison_equation(s0):
    q, p, fm, w = 10.0, 1.0, 0.5, 0.05
    sol = solve_ivp(lambda t, r: -q * r - p * np.minimum(r / w, 1.0) + fm, (0.0, 2.0),
                    [abs(s0)], rtol=1e-10, atol=1e-12, dense_output=True,
                    max_step=1e-3)
    t = np.linspace(0.0, 2.0, 401)
    assert np.allclose(envelope(t, s0, q, p, fm, w), sol.sol(t)[0], atol=1e-7)


def test_the_reaching_time_is_where_the_envelope_meets_the_layer_and_the_bound_its_limit():
    q, p, fm, w = 10.0, 1.0, 0.5, 0.05
    t1 = reaching_time(3.0, q, p, fm, w)
    assert envelope([t1], 3.0, q, p, fm, w)[0] == pytest.approx(w)
    assert envelope([t1 * 0.99], 3.0, q, p, fm, w)[0] > w
    b = layer_bound(Gains(q1=q, p1=p, fm1=fm), w)[0]
    assert envelope([50.0], 3.0, q, p, fm, w)[0] == pytest.approx(b) and b < w
    assert reaching_time(3.0, q, p, fm) > t1 and reaching_time(0.01, q, p, fm, w) == 0.0


def test_the_envelope_holds_under_the_worst_disturbance_and_fails_without_its_bound():
    o = Options(controller="velocity", system="continuous")
    r = simulate(scenario(1), options=o, disturbance=Disturbance(kind="worst"),
                 duration=3.0, record_interval=1e-3)
    assert envelope_excess(r, Gains(), o.boundary_layer) <= 1e-5     # rtol |s(0)|
    # foil: the envelope of a disturbance-free loop (fm = 0) is beaten by the worst case
    assert envelope_excess(r, Gains(fm1=0.0, fm2=0.0), o.boundary_layer) > 1e-3
    # across Table I's switch to the heading row (Scenario 2) s jumps, and the
    # envelope starts again there
    r = simulate(scenario(2), options=o, disturbance=Disturbance(kind="worst"),
                 duration=6.0, record_interval=1e-3)
    assert len(np.unique(r["mode"][0])) == 2
    assert envelope_excess(r, Gains(), o.boundary_layer) <= 1e-5


def test_the_kinematic_lyapunov_function_switches_with_the_reference():
    from polarsmc.laws.kanayama import robot_frame_errors

    o = Options(controller="velocity", system="continuous")
    r = simulate(scenario(1), options=o, disturbance=Disturbance(kind="none"),
                 duration=1.0, record_interval=0.5)
    V, still = kinematic_lyapunov(r)
    e_x, e_y, e_th = robot_frame_errors(*(r[n][0][1] for n in
                                          ("x", "y", "theta", "x_r", "y_r", "theta_r")))
    assert not still.any()
    assert V[1] == pytest.approx((e_x ** 2 + e_y ** 2) / 2 + 1 - np.cos(e_th))
    r = simulate(scenario(2), options=o, disturbance=Disturbance(kind="none"),
                 duration=1.0, record_interval=0.5)
    V, still = kinematic_lyapunov(r, Velocity(h=2.0))
    assert still.all() and V[0] > V[-1] > 0.0


def test_the_reference_classes_of_three_scenarios():
    o = Options(controller="velocity")
    got = [reference_class(simulate(scenario(i), options=o, duration=5.0,
                                    disturbance=Disturbance(kind="none")))
           for i in (1, 2, 4)]
    assert [g["class"] for g in got] == ["tracking", "posture", "tracking"]
    assert got[2]["v_r_min"] == got[2]["v_r_max"] == 12.0
    assert np.isnan(got[1]["v_r_min"]) and got[1]["still_from"] == 0.0


def test_the_cost_table_has_one_row_per_law_and_scenario():
    assert list(laws("sampled")) == ["paper", "repaired", "velocity"]
    t = cost_table("sampled", comparison=False)
    assert t.index.names == ["law", "scenario"] and len(t) == 18
    assert t.loc["velocity", "converged"].all()
    assert (t["peak_torque"] > 0).all()


def test_with_the_signum_s_reaches_zero_by_the_proved_time_up_to_the_sampling():
    g = Gains()
    o = Options(controller="velocity", signum="sign")
    r = simulate(scenario(3), options=o, disturbance=Disturbance(kind="worst"),
                 duration=3.0, record_interval=1e-3)
    s = np.stack([r["s1"][0], r["s2"][0]])
    T = max(reaching_time(s[i, 0], q, p, fm) for i, (q, p, fm) in
            enumerate(((g.q1, g.p1, g.fm1), (g.q2, g.p2, g.fm2))))
    after = r.time > T + o.dt
    # the sampled signum chatters by one control period's worth of |s_dot|
    chatter = o.dt * (max(g.p1, g.p2) + max(g.fm1, g.fm2))
    assert np.abs(s[:, after]).max() <= 2 * chatter
    # foil: before the proved time s is far from zero
    assert np.abs(s[:, r.time < 0.5 * T]).max() > 100 * chatter
