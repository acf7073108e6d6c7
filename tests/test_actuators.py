"""Actuator bounds (the paper's further study): the records respect them, slack bounds
change nothing, the torque bound is the clipped computed torque (19), and both systems run
every controller to a clear status under the bounds of a small robot."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from polarsmc import (Actuators, Case, Disturbance, Options, ParameterError, Posture,
                      Reference, scenario, scenarios, simulate)
from polarsmc.sim.actuators import actuate, bounded_rate, input_from_torques, torques
from polarsmc.outputs.cli import main
from polarsmc.model.dynamics import Robot, wheel_torques
from polarsmc.base.enums import Status
from polarsmc.sim.packing import kernel_options
from polarsmc.sim.params import CONTROLLERS
from polarsmc.studies.regions import map_cases

NO_DIST = Disturbance(kind="none")
#: A small robot: 1 m/s, 2 rad/s, 5 N m per wheel.
SMALL = Actuators(speed=1.0, turn_rate=2.0, torque=5.0)
ULP = 1e-12


def _within(x, bound):
    return np.nanmax(np.abs(x)) <= bound * (1.0 + ULP)


def _applies(controller):
    """The six scenarios the controller applies to (Aicardi's: the fixed point only)."""
    from polarsmc.sim.registry import applies

    return [c for c in scenarios() if applies(controller, c)]


# ---------------------------------------------------------------- validation


@pytest.mark.parametrize("field", ["speed", "turn_rate", "wheel_acceleration", "torque"])
@pytest.mark.parametrize("value, rule", [(0.0, "> 0"), (-1.0, "> 0"), (math.inf, "finite"),
                                         (math.nan, "finite"), ("5", "finite"),
                                         (True, "finite")])
def test_a_bad_bound_is_refused_naming_its_field(field, value, rule):
    with pytest.raises(ParameterError, match=rf"^{field} must be .*{rule}"):
        Actuators(**{field: value})


def test_bounds_are_none_or_floats():
    a = Actuators(speed=1, torque=np.float32(2.5))
    assert a.speed == 1.0 and isinstance(a.speed, float) and a.turn_rate is None
    assert a.bounded and not Actuators().bounded


def test_simulate_refuses_what_is_not_an_actuators():
    with pytest.raises(ParameterError, match="actuators must be an Actuators"):
        simulate(scenario(1), duration=0.1, actuators={"speed": 1.0})


@pytest.mark.parametrize("velocity, field", [((1.5, 0.0), "speed"), ((0.0, -3.0), "turn_rate")])
def test_a_case_starting_beyond_a_bound_is_refused(velocity, field):
    """Our choice for a state beyond its bound at t = 0: refuse it (the actuators could
    not have produced it) rather than clamp it silently."""
    case = Case(scenario(1).reference, scenario(1).robot, velocity=velocity, label="fast")
    with pytest.raises(ParameterError, match=rf"'fast' starts .* beyond actuators.{field}"):
        simulate(case, duration=0.1, actuators=SMALL)
    simulate(case, duration=0.1, actuators=Actuators(speed=2.0, turn_rate=3.0))  # within


# ---------------------------------------------------------------- the compiled pieces


@given(st.floats(-3, 3), st.floats(-3, 3), st.floats(-50, 50), st.floats(-50, 50))
def test_input_from_torques_inverts_the_computed_torque(v, omega, u1, u2):
    opt = kernel_options()
    back = input_from_torques(v, omega, *torques(v, omega, u1, u2, opt), opt)
    np.testing.assert_allclose(back, (u1, u2), rtol=1e-9, atol=1e-9)


def test_compiled_torques_equal_the_matrix_form_of_dynamics():
    from polarsmc.model.dynamics import computed_torque

    robot = Robot(m=12.0, I_c=0.7, r=0.08, b=0.3, d=0.1)
    opt = kernel_options(robot=robot)
    z, u = (0.7, -1.3), (2.0, 5.0)
    np.testing.assert_allclose(torques(*z, *u, opt), computed_torque(z, (0, 0), u, robot),
                               rtol=1e-12)


@given(st.floats(-2, 2), st.floats(-2, 2), st.floats(-200, 200), st.floats(-200, 200))
def test_actuate_respects_both_input_bounds_and_keeps_the_turn(v, omega, u1, u2):
    opt = kernel_options(actuators=Actuators(torque=5.0, wheel_acceleration=300.0))
    a1, a2 = actuate(u1, u2, v, omega, opt)
    assert max(abs(t) for t in torques(v, omega, a1, a2, opt)) <= 5.0 * (1 + ULP)
    alpha = np.abs([(a1 - opt.tau_b * a2) / opt.wheel_r, (a1 + opt.tau_b * a2) / opt.wheel_r])
    assert alpha.max() <= 300.0 * (1 + ULP)
    only_wheels = kernel_options(actuators=Actuators(wheel_acceleration=300.0))
    b1, b2 = actuate(u1, u2, v, omega, only_wheels)
    assert abs(b1 * u2 - b2 * u1) <= 1e-9 * (1 + abs(u1 * u2))   # scaled, not bent


def test_the_saturated_integrator_zeroes_only_an_outward_rate():
    assert bounded_rate(1.0, 0.3, 1.0) == 0.0 and bounded_rate(-1.0, -0.3, 1.0) == 0.0
    assert bounded_rate(1.0, -0.3, 1.0) == -0.3 and bounded_rate(0.99, 0.3, 1.0) == 0.3
    assert bounded_rate(5.0, 0.3, math.inf) == 0.3


# ---------------------------------------------------------------- the records


@pytest.mark.parametrize("system", ["sampled", "continuous"])
@pytest.mark.parametrize("controller", CONTROLLERS)
def test_the_small_robot_runs_every_scenario_to_a_clear_status_within_its_bounds(system,
                                                                                 controller):
    cases = _applies(controller)
    r = simulate(cases, duration=30.0, actuators=SMALL, record_interval=0.01,
                 options=Options(system=system, controller=controller))
    assert set(r.status) <= set(Status.names())
    for i in range(r.n_runs):
        alive = r.time <= r.t_end[i] + 1e-12
        assert np.isfinite(r.signals[i, alive]).all(), r.labels[i]
    assert np.nanmax(np.abs(r["v"])) <= 1.0 and np.nanmax(np.abs(r["omega"])) <= 2.0
    assert _within(r["tau_left"], 5.0) and _within(r["tau_right"], 5.0)
    s = r.summary()
    assert (s["peak_torque"] <= 5.0 * (1 + ULP)).all()
    assert s["saturated_time"].between(0.0, 1.0).all() and s["saturated_time"].max() > 0.5
    assert (s["peak_v"] <= 1.0).all()
    # no collapse onto the bounds (Dixon's wind-up is reported in the comparison chapter)
    if system == "continuous" and controller != "dixon":
        assert (s["status"] == "ok").all()
        assert (s["solver_steps"] < 1.5 * 30.0 / r.options.dt).all()
    # Dixon et al.'s law, its robot unable to follow, commands 1e5-1e6 m/s^2 and its
    # oscillator spins at thousands of rad/s: its runs end "diverged" (the input beyond
    # diverge_bound) or, in the continuous system, "stalled" (the step follows the
    # oscillator), both clear statuses with finite records.


def test_slack_bounds_change_nothing_bit_for_bit():
    """Bounds that never bind take the bounded code path and give the unbounded run's
    every signal, the applied input equal to the commanded one."""
    slack = Actuators(speed=1e3, turn_rate=1e3, wheel_acceleration=1e9, torque=1e9)
    for options in (Options(), Options(system="continuous")):
        free = simulate(scenarios(), duration=5.0, seed=3, options=options)
        bounded = simulate(scenarios(), duration=5.0, seed=3, options=options,
                           actuators=slack)
        assert np.array_equal(free.signals, bounded.signals, equal_nan=True)
        assert np.array_equal(bounded["u1"], bounded["u1_applied"], equal_nan=True)
        assert np.array_equal(bounded["u2"], bounded["u2_applied"], equal_nan=True)
        assert (bounded.summary()["saturated_time"] == 0.0).all()


def test_without_bounds_applied_equals_commanded_and_nothing_saturates(six):
    assert np.array_equal(six.inputs, six.applied_inputs, equal_nan=True)
    assert np.nanmax(six["saturated"]) == 0.0


def test_torque_bound_is_the_clipped_computed_torque():
    """Per wheel, the applied input's torques (19) are the commanded ones clipped: checked
    through the matrix form of :mod:`polarsmc.model.dynamics`, for a robot that is not the
    default (the bound uses the robot passed in)."""
    robot = Robot(m=20.0, I_c=1.0, r=0.1, b=0.3, d=0.1)
    bound = 5.0
    r = simulate(scenarios([1, 3]), duration=10.0, robot=robot, record_interval=0.01,
                 actuators=Actuators(torque=bound), disturbance=NO_DIST)
    applied = {"v": r["v"], "omega": r["omega"], "u1": r["u1_applied"], "u2": r["u2_applied"]}
    for i in range(r.n_runs):
        commanded = wheel_torques(r, i, robot)
        np.testing.assert_allclose(wheel_torques(applied, i, robot),
                                   np.clip(commanded, -bound, bound), rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(np.stack([r["tau_left"][i], r["tau_right"][i]], -1),
                                   np.clip(commanded, -bound, bound), rtol=1e-9, atol=1e-9)
        clipped = np.abs(commanded).max(axis=1) > bound
        assert clipped.any() and not clipped.all()       # the test can see both
        assert np.array_equal(r["saturated"][i] > 0, clipped)


def test_wheel_acceleration_bound_scales_the_input():
    rb = Robot()
    bound = 40.0
    r = simulate(scenario(1), duration=5.0, record_interval=0.001, disturbance=NO_DIST,
                 actuators=Actuators(wheel_acceleration=bound))
    u1, u2, a1, a2 = (r[n][0] for n in ("u1", "u2", "u1_applied", "u2_applied"))
    alpha = np.stack([(a1 - rb.b * a2) / rb.r, (a1 + rb.b * a2) / rb.r])
    assert _within(alpha, bound)
    scaled = np.abs(np.stack([(u1 - rb.b * u2) / rb.r, (u1 + rb.b * u2) / rb.r])).max(0) > bound
    assert scaled.any()
    np.testing.assert_allclose(a1[scaled] * u2[scaled], a2[scaled] * u1[scaled], rtol=1e-9,
                               atol=1e-9)


@pytest.mark.parametrize("system", ["sampled", "continuous"])
def test_the_speed_bound_holds_exactly_against_the_disturbance(system):
    """A reference at 5 m/s behind a 1 m/s bound: the robot runs at the bound, the Gaussian
    disturbance pushing both ways, and the saturated integrator holds |v| <= 1 exactly."""
    r = simulate(scenario(1), duration=10.0, record_interval=0.001, seed=4,
                 actuators=Actuators(speed=1.0), options=Options(system=system))
    v = r["v"][0]
    assert np.max(np.abs(v)) <= 1.0
    assert np.mean(v == 1.0) > 0.5                      # it does run at the bound
    assert r.summary()["saturated_time"].iloc[0] > 0.5


def test_saturated_time_is_the_share_of_instants_with_a_bound_active():
    r = simulate(scenario(2), duration=4.0, record_interval=1e-3, disturbance=NO_DIST,
                 actuators=Actuators(torque=5.0))
    share = r.summary()["saturated_time"].iloc[0]
    assert 0.0 < share < 1.0
    assert share == pytest.approx(np.mean(r["saturated"][0][:-1]), abs=1e-12)


def test_the_continuous_solver_does_not_stall_at_a_speed_bound_with_the_torque_clipped():
    """The configuration on which a zeroing of the input itself made the continuous
    system's step collapse (the clipped torques put back a small component of u1 at the
    bound): the point map's corners at 2 m/s and 5 N m."""
    _, cases, _ = map_cases("point", 2, 1)
    r = simulate(cases, options=Options(system="continuous"), duration=15.0,
                 disturbance=NO_DIST, record_interval=None,
                 actuators=Actuators(speed=2.0, torque=5.0))
    assert r.status == ["ok"] * 4
    assert r.summary()["solver_steps"].max() < 5000


def test_batch_with_bounds_equals_one_by_one():
    cases = scenarios([1, 4])
    batch = simulate(cases, seed=5, duration=3.0, actuators=SMALL)
    for i, c in enumerate(cases):
        one = simulate(c, seed=[batch.seeds[i]], duration=3.0, actuators=SMALL)
        assert np.array_equal(one.signals[0], batch.signals[i], equal_nan=True)


def test_result_carries_the_bounds_and_the_robot():
    robot = Robot(m=11.0)
    r = simulate(scenario(1), duration=0.1, actuators=SMALL, robot=robot)
    assert r.actuators == SMALL and r.robot == robot
    assert r.select(0).actuators == SMALL


def test_a_stopped_reference_with_the_robot_held_still_obeys_the_bounds():
    case = Case(Reference.constant(Posture(0.005, 0.0, 0.0), 0.0, 0.0), Posture(0.0, 0.0, 1.0),
                label="held")
    r = simulate(case, duration=2.0, actuators=Actuators(turn_rate=0.5), seed=1)
    assert np.nanmax(np.abs(r["omega"])) <= 0.5


# ---------------------------------------------------------------- the command line


@pytest.mark.parametrize("flag, value, fragment", [
    ("--speed-limit", "0", "--speed-limit: speed must be > 0"),
    ("--turn-limit", "-2", "--turn-limit: turn_rate must be > 0"),
    ("--accel-limit", "x", "--accel-limit: expected a number"),
    ("--torque-limit", "nan", "--torque-limit: expected a finite number"),
])
@pytest.mark.parametrize("command", ["run", "sweep"])
def test_cli_refuses_a_bad_bound_in_one_line(flag, value, fragment, command, capsys, tmp_path):
    base = (["run", "--scenario", "1", "--duration", "1"] if command == "run" else
            ["sweep", "--map", "point", "--grid", "2", "--headings", "1", "--out",
             str(tmp_path / "m.csv")])
    assert main(base + [flag, value]) == 2
    out, err = capsys.readouterr()
    assert out == "" and err.count("\n") == 1 and fragment in err
    assert not (tmp_path / "m.csv").exists()


def test_cli_run_with_bounds_matches_the_api(capsys):
    import json

    code = main(["run", "--scenario", "1", "--duration", "3", "--json", "--speed-limit", "1",
                 "--turn-limit", "2", "--torque-limit", "5", "--accel-limit", "80"])
    out, err = capsys.readouterr()
    assert code == 0 and err == ""
    act = Actuators(speed=1.0, turn_rate=2.0, torque=5.0, wheel_acceleration=80.0)
    api = simulate(scenario(1), duration=3.0, actuators=act, record_interval=None)
    assert json.loads(out)["final_v"] == api.summary_records()[0]["final_v"]
