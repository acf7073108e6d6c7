import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from polarsmc import Disturbance, scenario, simulate
from polarsmc.model.dynamics import (F_vector, H_matrix, Robot, computed_torque, torque_plant,
                               wheel_torques)

num = st.floats(-10, 10, allow_nan=False)


@settings(max_examples=200)
@given(num, num, num, num, num, num, num, num)
def test_computed_torque_reduces_18_to_22(v, w, zr1, zr2, u1, u2, f1, f2):
    """(19) in (18) gives z_dot = z_r_dot + u - f, which is (21)/(22)."""
    robot = Robot()
    z = (v, w)
    tau = computed_torque(z, (zr1, zr2), (u1, u2), robot)
    z_dot = torque_plant(z, tau, (f1, f2), robot)
    np.testing.assert_allclose(z_dot, [zr1 + u1 - f1, zr2 + u2 - f2], atol=1e-9)


def test_H_and_F_match_newton_euler():
    """m v_dot - m d w^2 = (tau_l + tau_r)/r and I0 w_dot + m d v w = b (tau_r - tau_l)/r."""
    robot = Robot(m=12.0, I_c=0.7, r=0.06, b=0.3, d=0.08)
    v, w, vd, wd = 1.3, -0.4, 0.2, 0.9
    tau = H_matrix(robot) @ [vd, wd] + F_vector((v, w), robot)
    tl, tr = tau
    assert np.isclose(robot.m * vd - robot.m * robot.d * w**2, (tl + tr) / robot.r)
    assert np.isclose(robot.I0 * wd + robot.m * robot.d * v * w, robot.b * (tr - tl) / robot.r)


def test_wheel_torques_along_a_run():
    r = simulate(scenario(1, duration=2.0), disturbance=Disturbance(kind="none"))
    tau = wheel_torques(r)
    assert tau.shape == (r.time.size, 2) and np.all(np.isfinite(tau))
    robot = Robot()
    k = 50
    expected = computed_torque((r["v"][0][k], r["omega"][0][k]), (0, 0),
                               (r["u1"][0][k], r["u2"][0][k]), robot)
    np.testing.assert_allclose(tau[k], expected)


def test_summary_peak_torque_is_that_of_the_computed_torque():
    """peak_torque is max |tau| of (19) over the control samples: the recorded torques of
    dynamics.wheel_torques at every sample reach it."""
    import numpy as np

    from polarsmc import Disturbance, scenario, simulate
    from polarsmc.model.dynamics import Robot, wheel_torques

    for robot in (Robot(), Robot(m=3.0, I_c=0.1, r=0.1, b=0.2, d=0.02)):
        r = simulate(scenario(4, duration=3.0), record_interval=1e-3, robot=robot,
                     disturbance=Disturbance(kind="none"))
        tau = wheel_torques(r, 0, robot)
        peak = r.summary_records()[0]["peak_torque"]
        assert peak == np.abs(tau).max() or abs(peak / np.abs(tau).max() - 1) < 1e-12
        assert peak > 100.0
