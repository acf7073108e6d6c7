"""From validated parameters to the named data of the compiled loop (:mod:`polarsmc.sim.layout`).

These are the only translations from the Python API's words (``"exact"``, ``"joint"``) to the
kernel's integer codes; the book and the tests use them to call the compiled laws directly.
"""

from __future__ import annotations

import math

import numpy as np

from ..base.enums import Derivative, Origin, Signum, System
from .layout import GAINS, N_LAW, STATE, TALLY, KernelOptions, LawGains
from ..model.dynamics import Robot, torque_constants
from .params import Actuators, Disturbance, Gains, Options, Switching
from .registry import spec

__all__ = ["law_gains", "kernel_options", "gains_records", "initial_state", "segments",
           "empty_tally"]


def law_gains(gains: Gains, options: Options | None = None) -> LawGains:
    """The gains as the compiled laws take them.

    Parameters
    ----------
    gains : Gains
        Validated gains.
    options : Options, optional
        With ``controller="repaired"``, ``k0`` is ``options.repaired.k0`` instead of
        ``gains.k0`` and ``w_theta`` is ``options.repaired.w_theta``
        (:class:`~polarsmc.sim.params.Repaired`); otherwise ``w_theta = 0``.

    Returns
    -------
    LawGains

    Examples
    --------
    >>> law_gains(Gains()).k0
    1.1
    >>> law_gains(Gains(), Options(controller="repaired")).k0
    0.5
    """
    lg = LawGains(*(float(getattr(gains, name)) for name in LawGains._fields
                    if name != "w_theta"))
    return lg if options is None else spec(options.controller).law_gains(lg, options)


def kernel_options(options: Options | None = None, switching: Switching | None = None,
                   disturbance: Disturbance | None = None, robot: Robot | None = None,
                   actuators: Actuators | None = None) -> KernelOptions:
    """The options and supervisor thresholds as one :class:`~polarsmc.sim.layout.KernelOptions`.

    Parameters
    ----------
    options : Options, optional
        Default ``Options()``.
    switching : Switching, optional
        Default ``Switching()``.
    disturbance : Disturbance, optional
        Default ``Disturbance()``; the loop needs its sample period, whether it is the
        state-dependent ``"worst"`` and its bound.
    robot : Robot, optional
        Whose wheel torques (19) the records and the summary report, and whose ``H``,
        ``F``, ``r`` and ``b`` the actuator bounds use; default ``Robot()``.
    actuators : Actuators, optional
        Bounds of the actuators; default none (a bound of ``None`` becomes ``inf``).

    Returns
    -------
    KernelOptions

    Examples
    --------
    >>> kernel_options(Options(derivative="exact")).derivative == Derivative.EXACT
    True
    """
    o = Options() if options is None else options
    rb = Robot() if robot is None else robot
    sw = Switching() if switching is None else switching
    entry = spec(o.controller)
    tau_m, tau_i, tau_f, tau_b = torque_constants(rb)
    d = Disturbance() if disturbance is None else disturbance
    act = Actuators() if actuators is None else actuators
    f_period = 0.0 if d.kind == "none" else (o.dt if d.sample_period is None
                                             else d.sample_period)
    derivative = entry.derivative(o)
    return KernelOptions(
        dt=o.dt, substeps=o.substeps, signum=int(Signum.from_name(o.signum)),
        width=o.boundary_layer, derivative=int(Derivative.from_name(derivative)),
        det_tol=o.det_tol, rho_eps=o.rho_eps, origin=int(Origin.from_name(o.origin)),
        controller=int(entry.code), diverge_bound=o.diverge_bound,
        settle_distance=o.settle_distance, settle_heading=o.settle_heading,
        g1=o.input_gain[0], g2=o.input_gain[1],
        enter_distance=sw.enter_distance, exit_distance=sw.exit_distance,
        enter_speed=sw.enter_speed, still_speed=sw.still_speed, brake=bool(sw.brake),
        n_surface=bool(sw.n_surface),
        system=int(System.from_name(o.system)), rtol=o.rtol, atol=o.atol,
        max_step=o.max_step, crawl_steps=o.crawl_steps, f_period=f_period,
        worst=d.kind == "worst", f_bound=d.bound,
        hold=0.0 if o.early_exit is None else o.early_exit,
        tau_m=tau_m, tau_i=tau_i, tau_f=tau_f, tau_b=tau_b, wheel_r=rb.r, limited=act.bounded, v_max=_or_inf(act.speed),
        w_max=_or_inf(act.turn_rate), alpha_max=_or_inf(act.wheel_acceleration),
        tau_max=_or_inf(act.torque), supervised=entry.supervised, n_states=entry.n_states,
        law=_packed(entry, o))


def _packed(entry, options) -> np.ndarray:
    """The controller's own gains as :data:`~polarsmc.sim.layout.N_LAW` floats (an array:
    a tuple inside the options cannot cross into the parallel loop)."""
    law = () if entry.pack is None else tuple(float(x)
                                              for x in entry.pack(entry.record(options)))
    if len(law) > N_LAW:
        raise ValueError(f"controller {entry.name!r} packs {len(law)} gains; "
                         f"KernelOptions.law holds {N_LAW}")
    return np.array(law + (0.0,) * (N_LAW - len(law)))


def _or_inf(bound):
    return math.inf if bound is None else float(bound)


def gains_records(gains_list, options: Options | None = None) -> np.ndarray:
    """One :data:`~polarsmc.sim.layout.GAINS` record per run (``k0`` as :func:`law_gains`
    gives it for ``options``)."""
    out = np.zeros(len(gains_list), dtype=GAINS)
    for i, g in enumerate(gains_list):
        out[i] = tuple(law_gains(g, options))
    return out


def initial_state(cases, options: Options | None = None) -> np.ndarray:
    """The :data:`~polarsmc.sim.layout.STATE` of each case at t = 0, with the
    controller's states where its registry entry starts them (Dixon et al.'s oscillator,
    :func:`~polarsmc.laws.dixon.dixon_start`)."""
    options = Options() if options is None else options
    entry = spec(options.controller)
    state = np.zeros(len(cases), dtype=STATE)
    for i, c in enumerate(cases):
        st = state[i:i + 1]
        st["x"], st["y"], st["theta"] = c.robot.cartesian()
        st["v"], st["omega"] = c.velocity
        st["rho"], st["phi"] = c.robot.rho, c.robot.phi
        st["x_r"], st["y_r"], st["theta_r"] = c.reference.start.cartesian()
        st["phi_r"] = c.reference.start.phi
        if entry.start is not None:
            st["xc1"], st["xc2"], st["pc1"] = entry.start(c, entry.record(options))
    state["abs_st_prev"] = np.nan
    state["f_index"] = -1.0
    return state


def segments(cases):
    """The references' piecewise-constant profiles: ``(seg_t, seg_v, seg_w, n_seg)``."""
    n_seg = np.array([len(c.reference.times) for c in cases], dtype=np.int64)
    seg_t = np.zeros((len(cases), n_seg.max()))
    seg_v = np.zeros_like(seg_t)
    seg_w = np.zeros_like(seg_t)
    for i, c in enumerate(cases):
        m = n_seg[i]
        seg_t[i, :m], seg_v[i, :m], seg_w[i, :m] = (c.reference.times, c.reference.v,
                                                   c.reference.omega)
    return seg_t, seg_v, seg_w, n_seg


def empty_tally(n: int) -> np.ndarray:
    """Zeroed running metrics for ``n`` runs (``min_det`` starts at +inf)."""
    tally = np.zeros(n, dtype=TALLY)
    tally["min_det"] = np.inf
    return tally
