"""The plant and every controller as python-control input/output systems.

python-control (the optional extra ``control``: ``pip install polarsmc[control]``) is
what control engineers already use to wire blocks together.  This module exposes

* :func:`plant_system`: the robot's kinematics (10) and velocity-level plant (22),
  states and outputs ``x, y, theta, v, omega``, inputs ``u1, u2`` and, optionally, the
  disturbance ``f1, f2``;
* :func:`controller_system`: one of the package's controllers (``"chwa"``,
  ``"repaired"``, ``"kanayama"``, ``"dixon"``, ``"aicardi"``; see
  :class:`~polarsmc.sim.params.Options`) tracking a case's reference, inputs ``x, y,
  theta, v, omega``, outputs ``u1, u2``; static but for Dixon et al.'s controller, whose
  oscillator ``(zd1, zd2)`` is its state;
* :func:`closed_loop`: the two interconnected (``control.interconnect``), ready for
  ``control.input_output_response``, with :func:`initial_state` its initial state.

The controller evaluates the compiled law the simulator evaluates (the function
``_control`` of :mod:`polarsmc.sim.sampled` that :func:`~polarsmc.sim.continuous.closed_loop_rhs`
calls, with the gains and options packed by :mod:`polarsmc.sim.packing`), so a block
here and ``simulate(..., options=Options(system="continuous"))`` share one definition of
each law; what differs is the integrator, and what a static block cannot remember.

What the simulator carries between its steps and these blocks do not:

* **Table I's supervisor has hysteresis** (:func:`~polarsmc.laws.sliding.next_mode`):
  the heading mode is entered below ``enter_distance`` and left above ``exit_distance``.
  A static block has no memory of the mode, and a mode held as a discrete state updated
  at the ODE solver's evaluations would depend on where the solver happens to evaluate
  (rejected steps included).  So the controller evaluates the supervisor from the
  current state alone, as seen from the position mode: ``next_mode(POSITION, ...)``.
  The mode is then the simulator's as long as the heading mode is not entered (on
  Table II's scenarios, until the robot has settled near the one still reference,
  Scenario 2's; never on the moving references), except that the simulator picks it
  at the start of each of its steps and the block at every evaluation; inside the heading mode the block leaves it as soon
  as the distance exceeds ``enter_distance`` or the speed ``enter_speed``, without the
  band between ``enter_distance`` and ``exit_distance``.
* **Section III's stop of the reference** inside ``rho_eps`` is a function of time
  only, so it is computed once, when the block is built: the first instant (searched up
  to ``horizon``) at which the reference's ``rho_r`` falls below ``rho_eps``, found to
  machine precision by root-finding; after it the reference stands still.  The
  continuous simulator notices the stop at the start of one of its steps, when ``rho_r``
  is between ``rho_eps / 2`` and ``rho_eps``.
* **The polar angles** are taken on the branch nearest the case's initial ones
  (``phi_c(0)``, ``phi_r(0)``), and at the origin equal to them.  The laws use them only
  through wrapped errors and trigonometric functions, so the branch does not change the
  input.
* Not modelled: the actuator bounds (:class:`~polarsmc.sim.params.Actuators`), the
  origin rule's hold of a robot inside ``rho_eps`` while the stopped reference is too
  (``origin="joint"``; ``origin="freeze"``, which integrates the polar form, is refused),
  the backward-difference reading (sampled system only) and the signum (its closed loop
  is a Filippov system).

Example
-------
>>> import control as ct
>>> import numpy as np
>>> from polarsmc import scenario
>>> case = scenario(1)
>>> loop = closed_loop(case)
>>> loop.input_labels, loop.output_labels[:3]
(['f1', 'f2'], ['x', 'y', 'theta'])
>>> resp = ct.input_output_response(loop, np.linspace(0.0, 0.5, 6),
...                                 X0=initial_state(case))
>>> bool(np.hypot(*(resp.outputs[:2, -1] - resp.outputs[:2, 0])) > 0.1)
True
"""

from __future__ import annotations

import bisect
import math
from dataclasses import replace

import numpy as np

from ..base.enums import Mode
from ..base.validation import ParameterError
from ..laws.sliding import next_mode
from ..model.kinematics import cartesian_rates, wrap_angle
from ..model.reference import reference_step
from ..sim.packing import kernel_options, law_gains
from ..sim.params import Disturbance, Gains, Options, Switching
from ..sim.registry import REGISTRY, applies, spec, state_rate
from ..sim.sampled import _control

__all__ = ["plant_system", "controller_system", "closed_loop", "initial_state",
           "reference_path", "STATES", "CONTROLLER_STATES"]

#: The plant's states and outputs, in order.
STATES = ("x", "y", "theta", "v", "omega")


def _control_module():
    """python-control, or an ImportError that names the extra."""
    try:
        import control
    except ImportError as exc:           # pragma: no cover - the extra is in the lock
        raise ImportError("polarsmc.outputs.iosys needs python-control: install the "
                          "optional extra, pip install 'polarsmc[control]'") from exc
    return control


# ------------------------------------------------------------------ the controllers' states

#: The states of each controller's block (empty: a static block), from the registry.
CONTROLLER_STATES = {name: ("zd1", "zd2")[:s.n_states] for name, s in REGISTRY.items()}


def _start(entry, case, options):
    """The controller's states at t = 0 and its constant for the run (registry)."""
    if entry.start is None:
        return (), 0.0
    xc1, xc2, pc1 = entry.start(case, entry.record(options))
    return (xc1, xc2)[:entry.n_states], pc1


def _options_for(controller, options):
    """``options`` with ``controller``, checked as the continuous system checks them."""
    o = Options() if options is None else options
    spec(controller)                     # refuses an unknown name, naming the choices
    if o.origin == "freeze":
        raise ParameterError("origin='freeze' integrates the polar form (11); the "
                             "python-control plant is the Cartesian form (10)")
    return replace(o, controller=controller, system="continuous")


# ------------------------------------------------------------------ the reference

def reference_path(case, options=None, horizon=None):
    """The case's reference posture and velocities as a function of time.

    Each constant-velocity segment is stepped exactly
    (:func:`~polarsmc.model.reference.reference_step`) from the posture where it
    starts; the reference stops for good at the first instant its ``rho_r`` falls below
    ``options.rho_eps`` (Section III), found once, up to ``horizon``.

    Parameters
    ----------
    case : Case
        Whose reference.
    options : Options, optional
        Uses ``rho_eps`` and ``dt`` (the search grid is at most ``dt``).
    horizon : float, optional
        How far to search for the stop (s); default ``case.duration``.

    Returns
    -------
    callable
        ``at(t) -> (x_r, y_r, theta_r, v_r, omega_r)``, with the attribute ``t_stop``
        (``inf`` if the reference does not stop before ``horizon``).

    Examples
    --------
    >>> from polarsmc import scenario5_toward_origin
    >>> at = reference_path(scenario5_toward_origin(duration=8.0))
    >>> round(at.t_stop, 3), at(7.0)[3:]
    (5.998, (0.0, 0.0))
    """
    from scipy.optimize import brentq

    o = Options() if options is None else options
    ref = case.reference
    horizon = case.duration if horizon is None else float(horizon)
    starts = [ref.start.cartesian()]
    for j in range(len(ref.times) - 1):
        starts.append(reference_step(*starts[j], ref.v[j], ref.omega[j],
                                     ref.times[j + 1] - ref.times[j]))

    def moving(t):
        j = max(bisect.bisect_right(ref.times, t) - 1, 0)
        x, y, th = reference_step(*starts[j], ref.v[j], ref.omega[j], t - ref.times[j])
        return x, y, th, ref.v[j], ref.omega[j]

    def rho(t):
        x, y = moving(t)[:2]
        return math.hypot(x, y) - o.rho_eps

    t_stop = math.inf
    if rho(0.0) < 0.0:
        t_stop = 0.0
    else:
        speed = max(abs(v) for v in ref.v)
        if speed > 0.0:
            h = min(o.dt, 0.25 * o.rho_eps / speed)
            grid = np.arange(0.0, horizon + h, h)
            inside = np.flatnonzero(np.vectorize(rho)(grid) < 0.0)
            if inside.size:
                i = inside[0]
                t_stop = brentq(rho, grid[i - 1], grid[i], xtol=1e-15)
    stopped = moving(t_stop)[:3] if math.isfinite(t_stop) else None

    def at(t):
        if t >= t_stop:
            return (*stopped, 0.0, 0.0)
        return moving(t)

    at.t_stop = t_stop
    return at


# ------------------------------------------------------------------ the blocks

def plant_system(options=None, *, disturbance_inputs=True, name="plant"):
    """The robot as a python-control system: kinematics (10) and the velocity-level
    plant (22), ``z_dot = diag(input_gain) u - f`` with ``z = (v, omega)``.

    The reference's acceleration is zero (its velocities are piecewise constant), as in
    :func:`~polarsmc.sim.continuous.closed_loop_rhs`; no actuator bounds.

    Parameters
    ----------
    options : Options, optional
        Uses ``input_gain`` (default ``(1, 1)``, the paper's exact model).
    disturbance_inputs : bool
        Whether the inputs include the disturbance ``f1, f2`` (m/s², rad/s²) after
        ``u1, u2``.
    name : str
        The system's name in an interconnection.

    Returns
    -------
    control.NonlinearIOSystem
        States and outputs ``x, y, theta, v, omega``; inputs ``u1, u2`` (and ``f1,
        f2``).

    Examples
    --------
    >>> plant = plant_system()
    >>> plant.input_labels, plant.nstates
    (['u1', 'u2', 'f1', 'f2'], 5)
    >>> [float(r) for r in plant.dynamics(0.0, [0, 0, 0, 1.0, 0.5], [2.0, 0, 0.5, 0])]
    [1.0, 0.0, 0.5, 1.5, 0.0]
    """
    ct = _control_module()
    g1, g2 = (Options() if options is None else options).input_gain
    inputs = ["u1", "u2"] + (["f1", "f2"] if disturbance_inputs else [])

    def rates(t, s, u, params):
        x_dot, y_dot, theta_dot = cartesian_rates(s[0], s[1], s[2], s[3], s[4])
        f1, f2 = (u[2], u[3]) if disturbance_inputs else (0.0, 0.0)
        return np.array([x_dot, y_dot, theta_dot, g1 * u[0] - f1, g2 * u[1] - f2])

    return ct.nlsys(rates, lambda t, s, u, params: s, inputs=inputs, outputs=list(STATES),
                    states=list(STATES), name=name)


def controller_system(controller, case, gains=None, options=None, switching=None, *,
                      horizon=None, name="controller"):
    """One of the package's controllers as a python-control system tracking ``case``'s
    reference.

    The block evaluates the simulator's own compiled law at the plant's state and the
    reference posture at time ``t`` (:func:`reference_path`).  For ``"chwa"`` and
    ``"repaired"`` the mode is Table I's supervisor evaluated from the current state
    without its hysteresis memory, ``next_mode(POSITION, ...)`` (the module's docstring
    says when that is the simulator's mode); the comparison controllers bypass the
    supervisor, as in the simulator.

    Parameters
    ----------
    controller : {"chwa", "repaired", "kanayama", "dixon", "aicardi"}
        Which law (:class:`~polarsmc.sim.params.Options`'s ``controller``).
    case : Case
        Whose reference the controller tracks (and, for ``"dixon"``, whose initial error
        sets ``alpha0`` when ``Dixon.alpha0`` is ``None``).
    gains : Gains, optional
        Gains of the sliding-mode laws (default the paper's); the comparison
        controllers' gains are in ``options`` (``kanayama``, ``dixon``, ``aicardi``),
        and ``"repaired"`` takes ``k0`` from ``options.repaired``.
    options : Options, optional
        ``boundary_layer``, ``derivative``, ``rho_eps`` and the comparison controllers'
        gains; checked as for ``system="continuous"`` (``signum="sat"``, no
        ``"backward"``); ``origin="freeze"`` is refused.
    switching : Switching, optional
        The supervisor's thresholds (default ``Switching()``).
    horizon : float, optional
        How far to look for the reference's stop (s); default ``case.duration``.
    name : str
        The system's name in an interconnection.

    Returns
    -------
    control.NonlinearIOSystem
        Inputs ``x, y, theta, v, omega``, outputs ``u1, u2``; states
        :data:`CONTROLLER_STATES` ``[controller]`` (``zd1, zd2`` for ``"dixon"``, none
        otherwise).

    Examples
    --------
    >>> from polarsmc import scenario
    >>> ctrl = controller_system("kanayama", scenario(1))
    >>> ctrl.input_labels, ctrl.output_labels, ctrl.nstates
    (['x', 'y', 'theta', 'v', 'omega'], ['u1', 'u2'], 0)
    """
    ct = _control_module()
    o = _options_for(controller, options)
    entry = spec(controller)
    if not applies(controller, case):
        raise ParameterError(f"controller {controller!r} does not apply to this case "
                             "(polarsmc.sim.registry.applies)")
    g = Gains() if gains is None else gains
    if entry.check is not None:
        entry.check(entry.record(o), g)
    lg = law_gains(g, o)
    opt = kernel_options(o, switching if switching is not None else Switching(),
                         Disturbance(kind="none"))
    at = reference_path(case, o, horizon)
    phi_c0, phi_r0 = case.robot.phi, case.reference.start.phi
    _, pc1 = _start(entry, case, o)
    baseline = int(Mode.BASELINE)
    position = int(Mode.POSITION)

    def evaluate(t, z, s):
        x, y, theta, v, omega = s.tolist()
        x_r, y_r, theta_r, v_r, omega_r = at(t)
        rho = math.hypot(x, y)
        rho_r = math.hypot(x_r, y_r)
        phi = phi_c0 if rho == 0.0 else phi_c0 + wrap_angle(math.atan2(y, x) - phi_c0)
        phi_r = phi_r0 if rho_r == 0.0 else phi_r0 + wrap_angle(math.atan2(y_r, x_r)
                                                                 - phi_r0)
        if entry.supervised:
            mode = next_mode(position, math.hypot(x - x_r, y - y_r), v, v_r, opt)
        else:
            mode = baseline
        xc1, xc2 = (float(z[0]), float(z[1])) if entry.n_states else (0.0, 0.0)
        u1, u2, _, _, _, _, aux = _control(mode, x, y, theta, v, omega, rho, phi, x_r,
                                           y_r, theta_r, phi_r, rho_r, v_r, omega_r, lg,
                                           opt, np.nan, xc1, xc2, pc1, float(t))
        return u1, u2, aux

    def output(t, z, s, params):
        u1, u2, _ = evaluate(t, z, s)
        return np.array([u1, u2])

    kwargs = dict(inputs=list(STATES), outputs=["u1", "u2"], name=name)
    if not entry.n_states:
        return ct.nlsys(None, output, **kwargs)

    def update(t, z, s, params):
        beta = evaluate(t, z, s)[2]
        return np.array(state_rate(opt.controller, float(z[0]), float(z[1]), pc1, beta,
                                   float(t), opt.law))

    return ct.nlsys(update, output, states=list(CONTROLLER_STATES[controller]), **kwargs)


def closed_loop(case, controller=None, gains=None, options=None, switching=None, *,
                horizon=None, name="closed_loop"):
    """The plant and a controller interconnected (``control.interconnect``), the
    disturbance ``f1, f2`` its inputs.

    Parameters
    ----------
    case : Case
        The run (its reference; its initial state is :func:`initial_state`).
    controller : str, optional
        Default ``options.controller`` (``"chwa"``).
    gains, options, switching, horizon
        As for :func:`controller_system`; ``options.input_gain`` goes to the plant.
    name : str
        The system's name.

    Returns
    -------
    control.InterconnectedSystem
        Inputs ``f1, f2``; outputs ``x, y, theta, v, omega, u1, u2``; states the plant's
        followed by the controller's.

    Examples
    --------
    >>> from polarsmc import scenario
    >>> loop = closed_loop(scenario(2), "aicardi")
    >>> loop.output_labels
    ['x', 'y', 'theta', 'v', 'omega', 'u1', 'u2']
    """
    ct = _control_module()
    o = Options() if options is None else options
    controller = o.controller if controller is None else controller
    plant = plant_system(o)
    ctrl = controller_system(controller, case, gains, o, switching, horizon=horizon)
    return ct.interconnect([plant, ctrl], inputs=["f1", "f2"],
                           outputs=list(STATES) + ["u1", "u2"], name=name)


def initial_state(case, controller=None, options=None):
    """The initial state of :func:`closed_loop`: the robot's ``x, y, theta, v, omega``,
    then the controller's own states (Dixon et al.'s oscillator,
    :func:`~polarsmc.laws.dixon.dixon_start`).

    Parameters
    ----------
    case : Case
        The run.
    controller : str, optional
        Default ``options.controller``.
    options : Options, optional
        The comparison controllers' gains (``dixon.alpha0``, ``dixon.eps1``).

    Returns
    -------
    ndarray

    Examples
    --------
    >>> from polarsmc import scenario
    >>> initial_state(scenario(6)).tolist()
    [0.0, 0.0, 0.0, 0.0, 0.0]
    >>> initial_state(scenario(6), "dixon").shape
    (7,)
    """
    o = Options() if options is None else options
    controller = o.controller if controller is None else controller
    o = _options_for(controller, o)
    entry = spec(controller)
    x0 = [*case.robot.cartesian(), *case.velocity]
    x0 += list(_start(entry, case, o)[0])
    return np.array(x0, dtype=float)
