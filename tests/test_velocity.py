"""The velocity-surface controller (:mod:`polarsmc.laws.velocity`): its z_d_dot against two
independent forms, its reaching identity along a run (with a foil that breaks it), its
Lyapunov proof pieces, its validation, both systems and the CLI."""

import json

import numpy as np
import pytest

from polarsmc import Disturbance, Options, ParameterError, scenario, simulate
from polarsmc.base.enums import Controller, Mode
from polarsmc.laws.surfaces import switch
from polarsmc.laws.velocity import (aicardi_rates, desired_rates, desired_velocities,
                                    sinc_rate, still, worst_disturbance)
from polarsmc.laws.aicardi import sinc
from polarsmc.oracles.velocity_proof import (aicardi_decrease, difference_rates,
                                             kanayama_decrease, kanayama_lyapunov,
                                             reaching_decrease, symbolic_rates)
from polarsmc.outputs.cli import main
from polarsmc.sim.packing import kernel_options
from polarsmc.sim.params import Gains, Kanayama, Velocity
from polarsmc.sim.registry import own_laws, spec

LAW = kernel_options(Options(controller="velocity")).law
NONE = Disturbance(kind="none")


def _states(n, seed, moving):
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        x, y, th, v, w, x_r, y_r, th_r = rng.uniform(-3.0, 3.0, 8)
        v_r, w_r = (rng.uniform(-6.0, 6.0), rng.uniform(-1.0, 1.0)) if moving else (0.0, 0.0)
        out.append((x, y, th, v, w, x_r, y_r, th_r, v_r, w_r))
    return out


def _rate_error(rates, moving, seed=3, turning=0.0):
    """Largest relative gap between ``rates(state)`` and sympy's z_d_dot."""
    kan, aic = symbolic_rates()
    worst = 0.0
    for st in _states(40, seed, moving):
        x, y, th, v, w, x_r, y_r, th_r, v_r, w_r = st
        k_turn = turning if turning > 0 else LAW[2] * abs(v_r)
        ref = (kan(*st, LAW[0], LAW[1], k_turn) if moving or turning
               else aic(x, y, th, v, w, x_r, y_r, th_r, *LAW[3:]))
        got = rates(st)
        worst = max(worst, float(np.max(np.abs(np.subtract(got, ref))
                                        / (1.0 + np.abs(ref)))))
    return worst


@pytest.mark.parametrize("moving", [True, False])
def test_the_laws_z_d_dot_is_sympys_derivative_and_a_wrong_one_is_not(moving):
    law = lambda st: desired_rates(*st, LAW, 1e-9, 1e-6)  # noqa: E731
    assert _rate_error(law, moving) < 1e-10
    # foils: the proportional loop's z_d_dot = 0, and z_d_dot with the robot standing still
    assert _rate_error(lambda st: (0.0, 0.0), moving) > 1e-2
    standing = lambda st: desired_rates(*st[:3], 0.0, 0.0, *st[5:], LAW, 1e-9, 1e-6)  # noqa: E731
    assert _rate_error(standing, moving) > 1e-2


def test_the_heading_rows_z_d_dot_is_sympys_derivative():
    turn = lambda st: desired_rates(*st, LAW, 1e-9, 1e-6, 2.0)  # noqa: E731
    assert _rate_error(turn, False, turning=2.0) < 1e-10
    # foil: the posture law's rates are not the heading row's
    posture = lambda st: desired_rates(*st, LAW, 1e-9, 1e-6)  # noqa: E731
    assert _rate_error(posture, False, turning=2.0) > 1e-2
    for st in _states(10, 5, False):
        assert np.allclose(desired_rates(*st, LAW, 1e-9, 1e-6, 2.0),
                           difference_rates(*st, LAW, turning=2.0), rtol=1e-6, atol=1e-6)


@pytest.mark.parametrize("moving", [True, False])
def test_the_laws_z_d_dot_is_the_difference_of_z_d_along_the_flow(moving):
    for st in _states(30, 8, moving):
        exact = np.array(desired_rates(*st, LAW, 1e-9, 1e-6))
        fd = difference_rates(*st, LAW)
        assert np.allclose(exact, fd, rtol=1e-6, atol=1e-6), st


def test_sinc_rate_is_the_derivative_of_sinc_on_both_sides_of_its_switch():
    for a in (-2.0, -0.011, -0.009, 1e-5, 0.0099, 0.0101, 1.0, 3.0):
        h = 1e-6
        assert sinc_rate(a) == pytest.approx((sinc(a + h) - sinc(a - h)) / (2 * h),
                                             abs=1e-8)


def test_aicardis_rates_divide_by_the_floor_near_the_goal():
    assert aicardi_rates(1e-9, 0.5, 1.0, 0.0, 0.01)[2] == pytest.approx(np.sin(0.5) / 0.01)


def test_the_kinematic_law_follows_table_ones_column():
    assert still(0.0, 1e-9) and not still(1e-3, 1e-9)
    moving = desired_velocities(0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 5.0, 0.0, LAW, 1e-9)
    stopped = desired_velocities(0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, LAW, 1e-9)
    turning = desired_velocities(0.0, 0.0, 0.0, 1.0, 0.0, 0.5, 0.0, 0.0, LAW, 1e-9, 3.0)
    assert moving == (5.0 + LAW[0], 0.0)                   # Kanayama: v_r + kx e_x
    assert stopped == pytest.approx((LAW[3], 0.0))         # Aicardi: gamma e
    assert turning == pytest.approx((LAW[0], 3.0 * np.sin(0.5)))   # the heading row


def test_the_lyapunov_identities_hold_in_sympy_and_the_signed_form_loses_the_sign():
    import sympy as sp

    assert kanayama_decrease("abs")[1] == 0 and kanayama_decrease("turn")[1] == 0
    assert aicardi_decrease()[1] == 0
    # Kanayama's own form: at s = 0, e_x = 0 its V_dot is -(kth/ky) v_r sin^2 > 0 for v_r < 0
    n, _, v_dot = kanayama_lyapunov("signed")
    at = {n["s1"]: 0, n["s2"]: 0, n["e_x"]: 0, n["e_y"]: 0.3, n["e_theta"]: 0.5,
          n["v_r"]: -2, n["omega_r"]: 0.1, n["kx"]: 1, n["ky"]: 1, n["kth"]: 2}
    assert float(v_dot.subs(at)) > 0.0
    n, _, v_dot = kanayama_lyapunov("abs")
    assert float(v_dot.subs({n[k.name]: val for k, val in at.items()})) < 0.0
    rate, slack = reaching_decrease()
    s1, s2, f1, f2, fm1, fm2 = sp.symbols("s1 s2 f1 f2 fm1 fm2", real=True)
    assert str(slack) == "f1*s1 + f2*s2 + fm1*Abs(s1) + fm2*Abs(s2)"


def _reaching_residual(r, q, p, width):
    """Largest |ds/dt - (-Q s - P sat(s / w) - f)| over a recorded run, ds/dt by central
    differences of s = z - z_d computed from the recorded states (not the law's s)."""
    t = r.time
    z_d = np.array([desired_velocities(*a, LAW, 1e-9) for a in zip(
        r["x"][0], r["y"][0], r["theta"][0], r["x_r"][0], r["y_r"][0], r["theta_r"][0],
        r["v_r"][0], r["omega_r"][0])])
    s = np.stack([r["v"][0], r["omega"][0]], axis=1) - z_d
    f = np.stack([r["f1"][0], r["f2"][0]], axis=1)
    ds = (s[2:] - s[:-2]) / (t[2:] - t[:-2])[:, None]
    sat = np.vectorize(lambda x: switch(x, 0, width))(s[1:-1])
    rhs = -np.array(q) * s[1:-1] - np.array(p) * sat - f[1:-1]
    return s, float(np.max(np.abs(ds - rhs)))


def test_the_reaching_identity_holds_along_a_run_and_fails_for_the_proportional_loop():
    g = Gains()
    d = Disturbance(kind="sine", bound=0.5, period=2.0)
    o = Options(controller="velocity", system="continuous")
    r = simulate(scenario(3), options=o, disturbance=d, duration=1.5, record_interval=1e-3)
    s, residual = _reaching_residual(r, (g.q1, g.q2), (g.p1, g.p2), o.boundary_layer)
    assert np.allclose(s, np.stack([r["s1"][0], r["s2"][0]], axis=1), atol=1e-12)
    assert np.max(np.abs(s)) > 1.0 and residual < 1e-2      # differences: O(dt^2)
    # foil: Kanayama's proportional loop u = kv (z_k - z) with kv = Q lacks z_d_dot and
    # P sat(s); its z_k is this z_d for v_r > 0, and the identity fails along its run
    o = Options(controller="kanayama", system="continuous", kanayama=Kanayama(kv=g.q1))
    r = simulate(scenario(3), options=o, disturbance=d, duration=1.5, record_interval=1e-3)
    assert _reaching_residual(r, (g.q1, g.q2), (g.p1, g.p2), 0.05)[1] > 0.5


def _lyapunov(r):
    from polarsmc.laws.kanayama import robot_frame_errors

    e = np.array([robot_frame_errors(*a) for a in zip(
        r["x"][0], r["y"][0], r["theta"][0], r["x_r"][0], r["y_r"][0], r["theta_r"][0])])
    ky = Velocity().ky
    return e, (e[:, 0] ** 2 + e[:, 1] ** 2) / 2 + (1 - np.cos(e[:, 2])) / ky


def test_kanayamas_lyapunov_function_decreases_once_s_is_in_the_layer_for_v_r_below_0():
    o = Options(controller="velocity", system="continuous")
    r = simulate(scenario(4), options=o, disturbance=NONE, duration=8.0,
                 record_interval=0.01)
    e, V = _lyapunov(r)
    s = np.hypot(r["s1"][0], r["s2"][0])
    inside = np.flatnonzero(s < 1e-3)
    k = inside[0]
    assert np.all(s[k:] < 1e-3)                       # the layer, once entered, kept
    assert np.all(np.diff(V[k:]) <= 1e-9 * (1 + V[k:-1])) and V[-1] < 1e-3 * V[k]
    # foil: the heading term of Kanayama's signed V_dot, -(kth/ky) v_r sin^2 e_theta,
    # would push V up along this run (v_r < 0); the |v_r| form's pulls it down
    kx, ky, kth = LAW[:3]
    signed = -kth / ky * r["v_r"][0][k:] * np.sin(e[k:, 2]) ** 2
    assert np.all(signed >= 0.0) and np.max(signed) > 0.0


def test_both_systems_agree_on_a_scenario():
    out = []
    for system in ("sampled", "continuous"):
        r = simulate(scenario(3), options=Options(controller="velocity", system=system),
                     disturbance=NONE, duration=10.0, record_interval=0.1)
        out.append(r)
    a, b = out
    assert a.status == b.status == ["ok"]
    gap = np.hypot(a["x"][0] - b["x"][0], a["y"][0] - b["y"][0])
    assert np.max(gap) < 0.02 and np.max(gap) > 0.0
    sa, sb = a.summary_records()[0], b.summary_records()[0]
    assert abs(sa["settling_time"] - sb["settling_time"]) <= 0.02


def test_every_scenario_converges_in_both_systems_and_the_supervisor_runs():
    from polarsmc import scenarios

    for system in ("sampled", "continuous"):
        r = simulate(scenarios(), options=Options(controller="velocity", system=system),
                     disturbance=NONE, duration=30.0, record_interval=0.5)
        assert r.status == ["ok"] * 6
        rows = r.summary_records()
        assert all(row["position_error"] < 1e-3 for row in rows), system
        assert rows[1]["final_mode"] == Mode.HEADING      # Scenario 2: the still point
        assert rows[3]["final_mode"] == Mode.REVERSE      # Scenario 4: v_r < 0


def test_the_worst_disturbance_is_minus_the_bound_times_sgn_s():
    assert worst_disturbance(0.2, -0.1, 0.5) == (-0.5, 0.5)
    d = Disturbance(kind="worst", bound=0.5)
    r = simulate(scenario(1), options=Options(controller="velocity"), disturbance=d,
                 duration=0.5, record_interval=0.01)
    s1, f1 = r["s1"][0][1:], r["f1"][0][1:]
    assert r.status == ["ok"] and np.all(f1[s1 != 0.0] == -0.5 * np.sign(s1[s1 != 0.0]))


def test_the_disturbance_at_the_bound_keeps_s_in_the_layer():
    """P > f_m: the layer |s_i| <= w is reached and kept under the worst case."""
    o = Options(controller="velocity", system="sampled")
    r = simulate(scenario(1), options=o, disturbance=Disturbance(kind="worst"),
                 duration=10.0, record_interval=0.01)
    s = np.maximum(np.abs(r["s1"][0]), np.abs(r["s2"][0]))
    k = np.flatnonzero(s <= o.boundary_layer)[0]
    assert r.time[k] < 5.0 and np.all(s[k:] <= o.boundary_layer * 1.01)


def test_the_gains_are_validated_naming_the_parameter_and_the_rule():
    with pytest.raises(ParameterError, match=r"ky must be > 0, got 0.0"):
        Velocity(ky=0.0)
    with pytest.raises(ParameterError, match=r"gamma must be > 0"):
        Velocity(gamma=-1.0)
    with pytest.raises(ParameterError, match=r"velocity must be a Velocity"):
        Options(velocity="fast")
    o = Options(controller="velocity", velocity=Velocity(kx=3.0))
    assert kernel_options(o).law[0] == 3.0


def test_the_entry_is_supervised_with_its_own_laws_and_no_other_is():
    s = spec("velocity")
    assert s.supervised and s.code == Controller.VELOCITY and own_laws(int(s.code))
    assert not any(own_laws(int(c)) for c in Controller if c != Controller.VELOCITY)


def test_the_cli_runs_it_like_the_api(capsys):
    code = main(["run", "--scenario", "3", "--json", "--duration", "2", "--controller",
                 "velocity", "--no-disturbance"])
    out, err = capsys.readouterr()
    assert code == 0, err
    api = simulate(scenario(3), duration=2.0, record_interval=None, disturbance=NONE,
                   options=Options(controller="velocity"))
    assert json.loads(out)["position_error"] == api.summary_records()[0]["position_error"]


def test_it_runs_under_actuator_limits_as_the_others_do():
    from polarsmc import Actuators

    free = simulate(scenario(3), options=Options(controller="velocity"), disturbance=NONE,
                    duration=10.0, record_interval=None).summary_records()[0]
    act = Actuators(torque=0.5 * free["peak_torque"])
    r = simulate(scenario(3), options=Options(controller="velocity"), disturbance=NONE,
                 duration=10.0, record_interval=None, actuators=act)
    row = r.summary_records()[0]
    assert r.status == ["ok"] and row["saturated_time"] > 0.0
    assert row["peak_torque"] <= act.torque * (1 + 1e-9)
