"""The comparison controllers: each law at a point worked by hand, the Lyapunov identity
each design rests on, convergence with the default gains, and the rule that says where
Aicardi et al.'s stabiliser applies."""

import math

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from polarsmc import (Case, Disturbance, Options, ParameterError, Posture, Reference,
                      scenario, scenarios, simulate)
from polarsmc.laws import aicardi, dixon, kanayama
from polarsmc.laws.aicardi import AICARDI_E_MIN, aicardi_errors, aicardi_law, sinc
from polarsmc.laws.kanayama import velocity_loop
from polarsmc.laws.dixon import (DixonLaw, dixon_errors, dixon_law, dixon_radius, dixon_start,
                                 oscillator_rate)
from polarsmc.sim.registry import applies
from polarsmc.outputs.cli import main
from polarsmc.studies.experiments import CONVERGED
from polarsmc.sim.packing import kernel_options
from polarsmc.sim.params import CONTROLLERS, Aicardi, Dixon

NO_DIST = Disturbance(kind="none")
SYSTEMS = ["sampled", "continuous"]


def _opt(**kw):
    return kernel_options(Options(**kw))


# ---------------------------------------------------------------- values worked by hand


def test_aicardi_law_at_a_point_worked_by_hand():
    """e = 2, alpha = pi/4, theta = 0.5, gamma = 1, k = 2, h = 1.5:
    v = cos(pi/4) 2 = sqrt(2); omega = 2 pi/4 + cos(pi/4) sin(pi/4) / (pi/4) (pi/4 + 0.75)
    = pi/2 + (2/pi)(pi/4 + 3/4) = pi/2 + 1/2 + 3/(2 pi) = 2.548261..."""
    v, omega = aicardi_law(2.0, math.pi / 4, 0.5, 1.0, 2.0, 1.5)
    assert v == pytest.approx(1.4142135623730951, rel=1e-14)
    assert omega == pytest.approx(math.pi / 2 + 0.5 + 1.5 / math.pi, rel=1e-14)
    assert omega == pytest.approx(2.548261, abs=1e-6)


@pytest.mark.parametrize("robot, expected", [
    ((1.0, 0.0, math.pi / 2), (2.0, 0.0, 0.0)),                 # 2 m behind, facing it
    ((3.0, 2.0, math.pi), (2.0, 0.0, math.pi / 2)),             # on its right, facing it
    ((1.0, 4.0, -math.pi / 2), (2.0, 0.0, math.pi)),            # in front, facing it
    ((1.0, 0.0, 0.0), (2.0, math.pi / 2, 0.0)),                 # behind, facing across
])
def test_aicardi_coordinates_worked_by_hand(robot, expected):
    """The goal at (1, 2) heading pi/2 (along +y)."""
    got = aicardi_errors(*robot, 1.0, 2.0, math.pi / 2)
    np.testing.assert_allclose(got, expected, atol=1e-12)


def test_aicardi_control_closes_the_velocity_loop_on_the_law():
    opt = _opt(controller="aicardi", aicardi=Aicardi(gamma=1.0, k=2.0, h=1.5, kv=10.0))
    # the goal at the origin, heading 0; the robot at e = 2 in the direction theta = 0.5
    # from it, heading theta - alpha with alpha = pi/4
    x, y = -2 * math.cos(0.5), -2 * math.sin(0.5)
    u1, u2, _ = aicardi.control(x, y, 0.5 - math.pi / 4, 0.3, -0.2, 0.0, 0.0, 0.0, 0.0, 0.0,
                                0.0, 0.0, 0.0, 0.0, opt.law)
    assert u1 == pytest.approx(10 * (math.sqrt(2) - 0.3), rel=1e-12)
    assert u2 == pytest.approx(10 * (math.pi / 2 + 0.5 + 1.5 / math.pi + 0.2), rel=1e-12)


def test_aicardi_stops_and_turns_at_the_goal():
    """Within AICARDI_E_MIN the robot is at the goal: v = 0 and the law turns it to the
    goal's heading (alpha = -phi)."""
    e, alpha, theta_a = aicardi_errors(0.5 * AICARDI_E_MIN, 0.0, 0.3, 0.0, 0.0, 0.0)
    assert (e, theta_a) == (0.0, 0.0) and alpha == pytest.approx(-0.3, rel=1e-14)
    v, omega = aicardi_law(e, alpha, theta_a, 1.0, 2.0, 1.0)
    assert v == 0.0 and omega < 0.0


def test_sinc_is_accurate_on_both_sides_of_its_switch():
    for a in (0.0, 1e-9, 5e-5, 9.99e-5, 1e-4, 1.01e-4, 1e-3, 0.5, -2.0, math.pi):
        assert sinc(a) == pytest.approx(np.sinc(a / np.pi), rel=1e-15, abs=1e-17)


def test_dixon_transformation_worked_by_hand():
    """Robot (1, 2, 0), reference (0, 0, 0.5): x~ = 1, y~ = 2, theta~ = -0.5;
    z2 = 1 cos 0 + 2 sin 0 = 1, p = 1 sin 0 - 2 cos 0 = -2, w = 0.5 * 1 + 2 (-2) = -3.5."""
    assert dixon_errors(1.0, 2.0, 0.0, 0.0, 0.0, 0.5) == (-3.5, -0.5, 1.0, -2.0)


def test_dixon_law_at_a_point_worked_by_hand():
    """k1 = 1, k2 = 2, alpha1 = 0.5, eps1 = 1, alpha0 = 1, t = 0: delta_d = 2,
    delta_d_dot = -0.5.  w = 1, z = (0.5, -1), z_d = (0, 2), v_r = 1, omega_r = 0:
    f = -2 sin 0.5 = -0.958851, a = (1 + f) / 4 = 0.010287, Omega1 = 2 - 0.25 + a =
    1.760287; mu1 = -2 a - 2 (0.5) = -1.020575, mu2 = 2 Omega1 + 2 = 5.520575,
    beta = a + Omega1 = 1.770575."""
    opt = DixonLaw(*dixon.pack(Dixon(k1=1.0, k2=2.0, alpha1=0.5, eps1=1.0)))
    mu1, mu2, beta = dixon_law(1.0, 0.5, -1.0, 0.0, 2.0, 1.0, 0.0, 1.0, 0.0, opt)
    a = (1.0 - 2.0 * math.sin(0.5)) / 4.0
    assert a == pytest.approx(0.010287, abs=1e-6)
    assert mu1 == pytest.approx(-2 * a - 1.0, rel=1e-14)
    assert mu2 == pytest.approx(2 * (1.75 + a) + 2.0, rel=1e-14)
    assert beta == pytest.approx(a + 1.75 + a, rel=1e-14)
    np.testing.assert_allclose((mu1, mu2, beta), (-1.020575, 5.520575, 1.770575), atol=1e-6)


def test_velocity_loop_is_shared():
    assert velocity_loop(2.0, -1.0, 1.5, 0.5, 4.0) == (2.0, -6.0)


# ---------------------------------------------------------------- the designs' identities


def _flow(state, v, omega, ref, dt):
    """Robot (x, y, theta) and reference moved by dt along the unicycle, exactly enough."""
    x, y, th = state
    x_r, y_r, th_r, v_r, w_r = ref
    return ((x + dt * v * math.cos(th), y + dt * v * math.sin(th), th + dt * omega),
            (x_r + dt * v_r * math.cos(th_r), y_r + dt * v_r * math.sin(th_r),
             th_r + dt * w_r))


def _rate(fun, state, v, omega, ref, h=1e-6):
    """Central difference of fun(robot, reference) along the flow (second order)."""
    plus = fun(*_flow(state, v, omega, ref, h))
    minus = fun(*_flow(state, v, omega, ref, -h))
    return (np.array(plus) - np.array(minus)) / (2 * h)


coords = st.floats(-3.0, 3.0)
angles = st.floats(-3.0, 3.0)


@given(coords, coords, angles, coords, coords, angles, st.floats(-2, 2), st.floats(-1, 1),
       st.floats(-math.pi, math.pi), st.floats(0.0, 3.0))
def test_dixon_lyapunov_derivative_is_minus_k1_w2_minus_k2_ztilde2(x, y, th, x_r, y_r, th_r,
                                                                   v_r, w_r, phase, t):
    """With the commanded velocities applied exactly, V = (w^2 + |z_d - z|^2) / 2 has
    V_dot = -k1 w^2 - k2 |z_d - z|^2: the check of the reconstructed equations."""
    gains = Dixon(k1=1.3, k2=0.7, alpha1=0.4, eps1=0.3)
    opt = DixonLaw(*dixon.pack(gains))
    alpha0 = 1.5
    delta = dixon_radius(t, alpha0, opt)[0]
    zd = delta * np.array([math.cos(phase), math.sin(phase)])
    w, z1, z2, p = dixon_errors(x, y, th, x_r, y_r, th_r)
    mu1, mu2, beta = dixon_law(w, z1, z2, zd[0], zd[1], alpha0, t, v_r, w_r, opt)
    omega = w_r + mu1
    v = v_r * math.cos(z1) + mu2 + omega * p
    assume(abs(v) < 1e3 and abs(omega) < 1e3)
    ref = (x_r, y_r, th_r, v_r, w_r)

    def transformed(robot, reference):
        return dixon_errors(*robot, *reference)[:3]

    w_dot, z1_dot, z2_dot = _rate(transformed, (x, y, th), v, omega, ref)
    zd_dot = np.array(oscillator_rate(zd[0], zd[1], alpha0, beta, t, opt))
    z_t = zd - np.array([z1, z2])
    v_dot = w * w_dot + z_t @ (zd_dot - np.array([z1_dot, z2_dot]))
    expected = -gains.k1 * w * w - gains.k2 * z_t @ z_t
    assert v_dot == pytest.approx(expected, rel=1e-5, abs=1e-5 * (1 + abs(v) + abs(omega)))
    assert zd @ zd_dot == pytest.approx(delta * dixon_radius(t, alpha0, opt)[1], abs=1e-9)


@given(st.floats(0.5, 5.0), st.floats(-2.5, 2.5), st.floats(-2.5, 2.5))
def test_aicardi_lyapunov_derivative(e, alpha, theta_a):
    """V = (e^2 + alpha^2 + h theta^2) / 2 has V_dot = -gamma cos^2(alpha) e^2 - k alpha^2
    along the kinematics with the law's velocities (away from the wrap of the angles)."""
    gamma, k, h = 1.2, 2.5, 0.8
    phi = theta_a - alpha
    robot = (-e * math.cos(theta_a), -e * math.sin(theta_a), phi)     # goal at the origin
    v, omega = aicardi_law(e, alpha, theta_a, gamma, k, h)
    rates = _rate(lambda r, g: aicardi_errors(*r, *g[:3]), robot, v, omega,
                  (0.0, 0.0, 0.0, 0.0, 0.0))
    v_dot = e * rates[0] + alpha * rates[1] + h * theta_a * rates[2]
    expected = -gamma * math.cos(alpha) ** 2 * e * e - k * alpha * alpha
    assert v_dot == pytest.approx(expected, rel=1e-5, abs=1e-6)


# ---------------------------------------------------------------- convergence, defaults


def _track(v, omega):
    return Reference.constant(Posture(5.0, 0.0, math.pi / 2), v, omega)


DIXON_CASES = [Case(_track(v, w), robot, label=f"{name}{j}", duration=15.0)
               for name, (v, w) in {"line": (1.0, 0.0), "circle": (1.0, 0.5),
                                    "point": (0.0, 0.0)}.items()
               for j, robot in enumerate([Posture(7.0, 0.3, 0.0), Posture(3.0, -0.5, 2.5),
                                          Posture(6.0, 0.1, -2.0)])]


@pytest.mark.parametrize("system", SYSTEMS)
def test_dixon_tracks_a_line_and_a_circle_and_regulates_to_a_point(system):
    """With the default gains: w -> 0 and |z| -> eps1, the ultimate bound, on a line, a
    circle (tracking) and a point (regulation); within the book's tolerance."""
    r = simulate(DIXON_CASES, options=Options(controller="dixon", system=system),
                 disturbance=NO_DIST, record_interval=0.01)
    assert r.status == ["ok"] * len(DIXON_CASES)
    eps1 = Dixon().eps1
    for i in range(r.n_runs):
        w, z1, z2, _ = dixon_errors(*(r.final_value(n)[i] for n in
                                      ("x", "y", "theta", "x_r", "y_r", "theta_r")))
        assert abs(w) < 1e-3, r.labels[i]
        assert math.hypot(z1, z2) == pytest.approx(eps1, rel=0.05), r.labels[i]
    s = r.summary()
    assert (s["position_error"] < 0.05).all()
    assert (s["heading_error"].abs() <= 1.05 * eps1).all()


@pytest.mark.parametrize("system", SYSTEMS)
def test_dixon_settles_on_the_moving_scenarios_of_table_ii(system):
    """The gain rule's scenarios: Scenario 1 settles as the paper's controller does (3.0 s)
    and the other moving references converge too."""
    r = simulate(scenarios([1, 3, 4, 5, 6]), options=Options(controller="dixon",
                                                             system=system),
                 disturbance=NO_DIST, record_interval=None)
    s = r.summary()
    assert CONVERGED.met(s).all()
    assert s["settling_time"].iloc[0] == pytest.approx(3.0, abs=0.05)


@pytest.mark.parametrize("system", SYSTEMS)
def test_dixon_oscillator_keeps_its_radius(system):
    r = simulate(scenario(3), options=Options(controller="dixon", system=system),
                 disturbance=NO_DIST, record_interval=0.1, duration=6.0)
    _, _, alpha0 = dixon_start(scenario(3), Dixon())
    g = Dixon()
    radius = alpha0 * np.exp(-g.alpha1 * r.time) + g.eps1
    np.testing.assert_allclose(np.hypot(r["zd1"][0], r["zd2"][0]), radius, rtol=1e-9)
    assert np.ptp(np.arctan2(r["zd2"][0], r["zd1"][0])) > 0.1      # and it turns


def test_dixon_start_is_along_the_initial_error():
    c = Case(_track(1.0, 0.0), Posture(7.0, 0.3, 0.0))
    zd1, zd2, alpha0 = dixon_start(c, Dixon())
    w, z1, z2, _ = dixon_errors(*c.robot.cartesian(), *c.reference.start.cartesian())
    assert alpha0 == pytest.approx(math.sqrt(w * w + z1 * z1 + z2 * z2))
    assert math.hypot(zd1, zd2) == pytest.approx(alpha0 + Dixon().eps1)
    assert zd1 * z2 - zd2 * z1 == pytest.approx(0.0, abs=1e-12) and zd1 * z1 > 0
    assert dixon_start(c, Dixon(alpha0=2.0))[2] == 2.0


GOAL = Reference.constant(Posture(math.hypot(3.0, 2.0), math.atan2(2.0, 3.0), 0.4), 0.0, 0.0)


@pytest.mark.parametrize("system", SYSTEMS)
@pytest.mark.parametrize("dx, dy, heading", [
    (-4.0, 0.0, 0.0),          # behind the goal, facing along it
    (-4.0, 1.0, math.pi),      # behind the goal, facing away
    (5.0, 0.0, 0.4),           # in front of the goal, facing away from it (behind the robot)
    (5.0, 0.0, math.pi + 0.4),  # in front, facing the goal: it must turn round
    (0.0, -6.0, 2.0),          # beside it
    (0.3, 0.2, -1.0),          # close, heading wrong
])
def test_aicardi_drives_e_alpha_and_theta_to_zero(dx, dy, heading, system):
    x_r, y_r, th_r = GOAL.start.cartesian()
    c, s = math.cos(th_r), math.sin(th_r)
    x, y = x_r + c * dx - s * dy, y_r + s * dx + c * dy       # (dx, dy) in the goal frame
    case = Case(GOAL, Posture(math.hypot(x, y), math.atan2(y, x), heading), duration=20.0)
    r = simulate(case, options=Options(controller="aicardi", system=system),
                 disturbance=NO_DIST, record_interval=None)
    assert r.status == ["ok"]
    e, alpha, theta_a = aicardi_errors(*(r.final_value(n)[0] for n in
                                         ("x", "y", "theta", "x_r", "y_r", "theta_r")))
    assert e < 1e-6 and abs(alpha) < 1e-5 and abs(theta_a) < 1e-5
    assert abs(r.final_value("theta_e")[0]) < 1e-5


def test_aicardi_settles_on_scenario_2_as_the_paper_s_controller():
    """The gain rule: matched settling time (f = 0, continuous) on Scenario 2."""
    out = [simulate(scenario(2), options=Options(controller=c, system="continuous"),
                    disturbance=NO_DIST, record_interval=None).summary()["settling_time"]
           .iloc[0] for c in ("chwa", "aicardi")]
    assert out[1] == pytest.approx(out[0], abs=0.05)


# ---------------------------------------------------------------- where each applies


def test_applies_aicardi_only_to_a_reference_that_never_moves():
    assert [applies("aicardi", c) for c in scenarios()] == [False, True, False, False,
                                                            False, False]
    stops = Reference(GOAL.start, times=(0.0, 1.0), v=(1.0, 0.0), omega=(0.0, 0.0))
    assert not applies("aicardi", Case(stops, Posture(1.0, 0.0, 0.0)))
    turns = Reference.constant(GOAL.start, 0.0, 0.3)          # turning on the spot moves it
    assert not applies("aicardi", Case(turns, Posture(1.0, 0.0, 0.0)))
    assert all(applies(c, case) for c in CONTROLLERS if c != "aicardi"
               for case in scenarios())


def test_simulate_refuses_aicardi_for_a_moving_reference():
    with pytest.raises(ParameterError, match="'aicardi' stabilises a fixed posture.*"
                                             "'Scenario 1' moves"):
        simulate(scenarios([2, 1]), options=Options(controller="aicardi"), duration=0.1)


@pytest.mark.parametrize("controller", ["dixon", "aicardi"])
def test_the_worst_disturbance_stays_with_the_paper_s_controller(controller):
    with pytest.raises(ParameterError, match="controller='chwa'"):
        simulate(scenario(2), options=Options(controller=controller), duration=0.1,
                 disturbance=Disturbance(kind="worst"))


# ---------------------------------------------------------------- reproducibility


@pytest.mark.parametrize("system", SYSTEMS)
@pytest.mark.parametrize("controller", ["dixon", "aicardi"])
def test_repeat_runs_and_batches_are_bit_identical(controller, system):
    cases = [c for c in scenarios() if applies(controller, c)]
    opts = Options(controller=controller, system=system)
    a = simulate(cases, options=opts, seed=4, duration=3.0)
    b = simulate(cases, options=opts, seed=4, duration=3.0)
    assert np.array_equal(a.signals, b.signals, equal_nan=True)
    assert a.tally.tobytes() == b.tally.tobytes()
    one = simulate(cases[-1], options=opts, seed=[a.seeds[-1]], duration=3.0)
    assert np.array_equal(one.signals[0], a.signals[-1], equal_nan=True)


def test_the_other_controllers_record_no_oscillator(six):
    assert np.nanmax(np.abs(six["zd1"])) == 0.0 and np.nanmax(np.abs(six["zd2"])) == 0.0


# ---------------------------------------------------------------- parameters, CLI


@pytest.mark.parametrize("cls, field", [(Dixon, f) for f in ("k1", "k2", "alpha0", "alpha1",
                                                            "eps1", "kv")]
                         + [(Aicardi, f) for f in ("gamma", "k", "h", "kv")])
@pytest.mark.parametrize("value", [0.0, -1.0, math.nan, "1"])
def test_a_bad_gain_is_refused_naming_it(cls, field, value):
    with pytest.raises(ParameterError, match=rf"^{field} must be "):
        cls(**{field: value})


@pytest.mark.parametrize("field, value", [("dixon", 3), ("aicardi", Dixon())])
def test_options_check_the_gains_type(field, value):
    with pytest.raises(ParameterError, match=rf"{field} must be an? {field.capitalize()}"):
        Options(**{field: value})


def test_kernel_options_take_the_velocity_loop_of_the_controller_in_use():
    o = Options(controller="dixon", dixon=Dixon(kv=123.0), aicardi=Aicardi(kv=7.0))
    assert dixon.unpack(kernel_options(o).law).kv == 123.0
    o = Options(controller="aicardi", aicardi=Aicardi(kv=7.0))
    assert aicardi.unpack(kernel_options(o).law).kv == 7.0
    o = Options(controller="kanayama", dixon=Dixon(kv=123.0))
    assert kanayama.unpack(kernel_options(o).law).kv == Options().kanayama.kv


def test_dixon_control_in_the_compiled_loop_matches_the_functions():
    """The loop's first sample is the law of polarsmc.laws.dixon at the case's start."""
    case = scenario(3)
    r = simulate(case, options=Options(controller="dixon"), duration=0.01,
                 record_interval=0.001, disturbance=NO_DIST)
    zd1, zd2, alpha0 = dixon_start(case, Dixon())
    u1, u2, _ = dixon.control(*case.robot.cartesian(), 0.0, 0.0,
                              *case.reference.start.cartesian(), 5.0, -0.1, zd1, zd2, alpha0,
                              0.0, _opt(controller="dixon").law)
    assert (r["u1"][0, 0], r["u2"][0, 0]) == (u1, u2)


def test_cli_runs_the_comparison_controllers(capsys):
    import json

    assert main(["run", "--scenario", "all", "--controller", "aicardi", "--json",
                 "--duration", "5"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert [r["scenario"] for r in rows] == [2]          # where it applies
    assert main(["run", "--scenario", "3", "--controller", "dixon", "--json",
                 "--duration", "5", "--no-disturbance"]) == 0
    assert json.loads(capsys.readouterr().out)["status"] == "ok"


@pytest.mark.parametrize("args, fragment", [
    (["run", "--scenario", "1", "--controller", "aicardi"], "stabilises a fixed posture"),
    (["run", "--scenario", "1", "--controller", "pid"], "invalid choice: 'pid'"),
    (["sweep", "--map", "line", "--controller", "aicardi", "--out", "m.csv"],
     "use --map point"),
])
def test_cli_refuses_a_controller_where_it_does_not_apply(args, fragment, capsys, tmp_path,
                                                          monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(args) == 2
    out, err = capsys.readouterr()
    assert out == "" and err.count("\n") == 1 and fragment in err
    assert not (tmp_path / "m.csv").exists()


def test_cli_sweep_takes_a_controller(tmp_path, capsys):
    import json

    out = tmp_path / "m.csv"
    assert main(["sweep", "--map", "point", "--controller", "aicardi", "--grid", "2",
                 "--headings", "1", "--out", str(out), "--no-progress"]) == 0
    verdict = json.loads(capsys.readouterr().out)
    assert verdict["controller"] == "aicardi" and verdict["runs"] == 4
