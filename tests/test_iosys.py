"""The plant and the controllers as python-control systems (polarsmc.outputs.iosys): a
second, independent integrator closes the loop and must agree with the simulator.

``control.input_output_response`` integrates the interconnection with SciPy's
``solve_ivp`` using LSODA (Adams/BDF multistep, rtol 1e-10, atol 1e-12), a method of
another family than the simulator's own Dormand-Prince 5(4) Runge-Kutta steps (run at
rtol 1e-10, atol 1e-12).  Both evaluate the same compiled law, so what separates the
trajectories is the two integrators' errors; the laws' saturations make the right-hand
side only piecewise smooth, which costs each adaptive method accuracy at every kink.
Measured over 3 s: positions and heading agree to 1e-10 .. 1e-7 (m, rad; the positions
are tens of metres), the speeds to 1e-9 .. 1.1e-6 (m/s, rad/s; the worst is Scenario
6, whose robot starts at the origin).  ``TOL = 1e-5`` on every state is ten times the
worst measured gap and far below what a wrong gain does (the foil: q1 = 10.5 instead
of 10 moves Scenario 2's trajectory by more than 1 m; the test asks for 1e-2).

The supervisor of the blocks has no hysteresis memory (see the module), so the
comparison is made where the simulator's mode never changes: each test checks that
premise on the simulator's record.  A horizon of 3 s passes through the transient of
every scenario (the paper's controller settles in 1.4-3.4 s).
"""

import inspect

import numpy as np
import pytest
from numpydoc.docscrape import NumpyDocString

try:
    import control as ct
except ImportError:                      # the extra is in the lock: fail, never skip
    raise ImportError("tests/test_iosys.py needs python-control, the optional extra "
                      "'control' (pip install 'polarsmc[control]'); CI installs every "
                      "extra") from None

from polarsmc import Disturbance, Gains, Options, scenario, scenario5_toward_origin, \
    scenarios, simulate
from polarsmc.sim.registry import applies
from polarsmc.outputs import iosys

HORIZON = 3.0
RECORD = 0.01
TOL = 1e-5
SIM_OPTIONS = dict(system="continuous", rtol=1e-10, atol=1e-12)
IVP = dict(solve_ivp_method="LSODA", solve_ivp_kwargs=dict(rtol=1e-10, atol=1e-12))


def _simulated(case, controller, gains=None):
    r = simulate(case, gains=gains, options=Options(controller=controller, **SIM_OPTIONS),
                 disturbance=Disturbance(kind="none"), duration=HORIZON,
                 record_interval=RECORD)
    assert r.status == ["ok"]
    assert np.unique(r["mode"][0]).size == 1, "the mode switches: the blocks' premise fails"
    return r


def _python_control(case, controller, gains=None, options=None):
    o = Options() if options is None else options
    loop = iosys.closed_loop(case, controller, gains, o)
    t = np.round(np.arange(0.0, HORIZON + RECORD / 2, RECORD), 10)
    resp = ct.input_output_response(loop, t, 0.0, X0=iosys.initial_state(case, controller,
                                                                         o), **IVP)
    return resp


def _gap(case, controller, gains=None, sim_gains=None):
    r = _simulated(case, controller, sim_gains)
    resp = _python_control(case, controller, gains)
    np.testing.assert_allclose(resp.time, r.time, rtol=0, atol=1e-12)
    sim = np.stack([r[name][0] for name in iosys.STATES])
    return np.abs(resp.outputs[:5] - sim).max(axis=1)


@pytest.mark.parametrize("case", scenarios(), ids=lambda c: c.label)
def test_paper_controller_matches_the_continuous_simulator(case):
    gap = _gap(case, "chwa")
    assert gap.max() < TOL, dict(zip(iosys.STATES, gap))


COMPARISONS = [(c, n) for c in ("repaired", "kanayama", "dixon", "aicardi")
               for n in [next(n for n in range(1, 7) if applies(c, scenario(n)))]]


@pytest.mark.parametrize("controller,number", COMPARISONS,
                         ids=[f"{c}-{n}" for c, n in COMPARISONS])
def test_each_controller_matches_the_continuous_simulator(controller, number):
    gap = _gap(scenario(number), controller)
    assert gap.max() < TOL, dict(zip(iosys.STATES, gap))


def test_a_wrong_gain_is_seen():
    # the foil: the python-control loop with q1 = 10.5, the simulator with the paper's 10
    gap = _gap(scenario(2), "chwa", gains=Gains(q1=10.5))
    assert gap.max() > 1e-2
    # ... and with the same wrong gain on both sides they agree again
    assert _gap(scenario(2), "chwa", Gains(q1=10.5), Gains(q1=10.5)).max() < TOL


def test_blocks_take_a_users_block_in_between():
    # a user's own block between controller and plant, wired by explicit connections: a
    # gain of 1 on u1, u2 leaves the loop as it was (wired by name); a gain of 2 is the
    # plant's input_gain of 2
    case = scenario(3)
    ctrl = iosys.controller_system("chwa", case)
    t = np.linspace(0.0, 0.5, 6)
    x0 = iosys.initial_state(case)

    def through(k, plant):
        amp = ct.nlsys(None, lambda t, x, u, p: k * u, inputs=["c1", "c2"],
                       outputs=["y1", "y2"], name="amp")
        wires = [["amp.c1", "controller.u1"], ["amp.c2", "controller.u2"],
                 ["plant.u1", "amp.y1"], ["plant.u2", "amp.y2"]]
        wires += [[f"controller.{s}", f"plant.{s}"] for s in iosys.STATES]
        loop = ct.interconnect([plant, ctrl, amp], connections=wires, inplist=[],
                               outlist=[f"plant.{s}" for s in iosys.STATES])
        return ct.input_output_response(loop, t, X0=x0, **IVP).outputs

    plant = iosys.plant_system(disturbance_inputs=False)
    plain = ct.input_output_response(
        ct.interconnect([plant, ctrl], inputs=[], outputs=list(iosys.STATES)), t, X0=x0,
        **IVP).outputs
    np.testing.assert_allclose(through(1.0, plant), plain, atol=1e-7)
    doubled = iosys.plant_system(Options(input_gain=(2.0, 2.0)), disturbance_inputs=False)
    np.testing.assert_allclose(through(2.0, plant), through(1.0, doubled), atol=1e-7)
    assert np.abs(through(2.0, plant) - plain).max() > 1e-2


def test_disturbance_enters_the_plant_as_in_22():
    plant = iosys.plant_system(Options(input_gain=(2.0, 0.5)))
    rates = plant.dynamics(0.0, [1.0, 2.0, 0.3, 1.5, -0.4], [1.0, 2.0, 0.25, -0.5])
    np.testing.assert_allclose(rates, [1.5 * np.cos(0.3), 1.5 * np.sin(0.3), -0.4,
                                       2.0 - 0.25, 1.0 + 0.5])


def test_reference_path_matches_the_simulator_and_stops():
    case = scenario5_toward_origin(duration=8.0)
    at = iosys.reference_path(case)
    r = simulate(case, options=Options(system="continuous"),
                 disturbance=Disturbance(kind="none"), record_interval=0.1)
    ref = np.array([at(t)[:3] for t in r.time])
    moving = r.time < at.t_stop - 0.1
    for j, name in enumerate(("x_r", "y_r", "theta_r")):
        np.testing.assert_allclose(ref[moving, j], r[name][0][moving], atol=1e-9)
    # stopped on the rim of rho_eps; the simulator sees the stop at a step's start,
    # within rho_eps / 2 of the rim
    assert np.hypot(*at(at.t_stop + 1.0)[:2]) == pytest.approx(0.01, abs=1e-12)
    assert at(at.t_stop + 1.0)[3:] == (0.0, 0.0)
    after = r.time > at.t_stop + 0.1
    gap = np.hypot(ref[after, 0] - r["x_r"][0][after], ref[after, 1] - r["y_r"][0][after])
    assert gap.max() <= 0.5 * 0.01 + 1e-9
    # the foil: Scenario 5 as printed leaves the origin and never stops
    assert iosys.reference_path(scenario(5)).t_stop == np.inf


def test_dixon_block_has_the_oscillator_as_state():
    ctrl = iosys.controller_system("dixon", scenario(1))
    assert ctrl.state_labels == ["zd1", "zd2"] == list(iosys.CONTROLLER_STATES["dixon"])
    assert iosys.controller_system("chwa", scenario(1)).nstates == 0


def test_refusals():
    with pytest.raises(ValueError, match="does not apply"):
        iosys.controller_system("aicardi", scenario(1))
    with pytest.raises(ValueError, match="freeze"):
        iosys.controller_system("chwa", scenario(1), options=Options(origin="freeze"))
    with pytest.raises(ValueError, match="signum"):
        iosys.controller_system("chwa", scenario(1), options=Options(signum="sign"))
    with pytest.raises(ValueError, match="controller must be"):
        iosys.controller_system("pid", scenario(1))


@pytest.mark.parametrize("func", [iosys.plant_system, iosys.controller_system,
                                  iosys.closed_loop, iosys.initial_state,
                                  iosys.reference_path], ids=lambda f: f.__name__)
def test_every_argument_is_documented(func):
    doc = NumpyDocString(inspect.getdoc(func))
    documented = {n.strip() for p in doc["Parameters"] for n in p.name.split(",")}
    missing = [p for p in inspect.signature(func).parameters if p not in documented]
    assert not missing and doc["Returns"], missing
