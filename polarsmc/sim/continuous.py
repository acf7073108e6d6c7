"""The continuous-time closed loop: the law evaluated at every instant, as in Theorem 1.

The state ``(x, y, theta, v, omega)`` follows (10) and (22) with ``u`` the law of the
current mode evaluated at every stage of an adaptive Dormand-Prince 5(4) step
(:func:`~polarsmc.sim.plant.embedded_rk`); the reference moves exactly along (12).  The
discrete parts stay discrete and are evaluated between steps: the supervisor's mode, the
reference's stop inside ``rho_eps`` and the origin rule.  A step never crosses a record
instant, a change of the reference's velocity, an instant where the held disturbance
changes (if there is one), the end of a block, or more than ``max_step``; near the origin
it is also short enough that the reference cannot pass through ``rho_eps`` unseen.

The bookkeeping at each accepted instant is the sampled loop's own
(:func:`polarsmc.sim.sampled._instant`): the same laws, records, checks and tallies, with the
integrals over the step just taken.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .actuators import actuate, bounded_rate, clamp
from ..base.enums import Mode, Status
from ..model.kinematics import cartesian_rates, wrap_angle
from .sampled import _control, _finite_and_bounded, _input_fails, _instant, _law_gains, \
    _settled_long_enough, _stop, _tally
from .plant import DOPRI5, embedded_rk
from .registry import state_project, state_rate
from ..model.reference import reference_step

__all__ = ["closed_loop_rhs", "reference_clear", "run_continuous_block"]

#: Smallest step the controller accepts before the run ends with status "stalled" (s).
H_MIN = 1e-10
#: Steps a run may try, beyond ten per disturbance period, before it is "stalled": a
#: step that collapses (the input growing without bound, as near D = 0) would otherwise
#: crawl for hours.
STEP_BUDGET = 100_000
#: A run whose accepted steps stay below H_CRAWL for ``Options.crawl_steps`` steps in a
#: row is "stalled" too: the step has collapsed onto a discontinuity of the right-hand
#: side (the exact reading switches with sgn(s_theta), a Filippov sliding motion) and
#: would spend its whole budget there.
H_CRAWL = 1e-5
#: A settled run stops early (``simulate(settle=...)``) only while the reference's path
#: for the rest of the horizon keeps at least this far from the origin (m), where the
#: polar coordinates are singular and a run that tracked well can fail.
CLEARANCE = 1.0


@njit(cache=True, inline="always")
def _polar_angle(x, y, phi_prev):
    """atan2(y, x) on the branch closest to ``phi_prev`` (``phi_prev`` at the origin)."""
    if x == 0.0 and y == 0.0:
        return phi_prev
    return phi_prev + wrap_angle(math.atan2(y, x) - phi_prev)


@njit(cache=True, inline="always")
def closed_loop_rhs(t, y, args, k, i):
    """(10) and (22) with ``u`` the law of the step's mode at time ``t`` into the step,
    as the actuators deliver it (:func:`~polarsmc.sim.actuators.actuate`; with bounds on
    ``|v|``, ``|omega|`` a saturated integrator).

    ``y = (x, y, theta, v, omega)``, followed by the controller's ``opt.n_states`` states
    (Dixon et al.'s oscillator; :mod:`polarsmc.sim.registry`); ``args = (gains, opt,
    mode, held, reference, phi_c, phi_r, f1, f2, t0, pc1)`` with ``reference = (x_r, y_r,
    theta_r, v_r, omega_r)`` at the start ``t0`` of the step, ``phi_c``, ``phi_r`` the
    polar angles there and ``pc1`` the controller's constant for the run.
    """
    gains, opt, mode, held, ref, phi_c0, phi_r0, f1, f2, t0, pc1 = args
    x_r0, y_r0, theta_r0, v_r, omega_r = ref
    x_r, y_r, theta_r = reference_step(x_r0, y_r0, theta_r0, v_r, omega_r, t)
    rho = math.sqrt(y[0] * y[0] + y[1] * y[1])
    rho_r = math.sqrt(x_r * x_r + y_r * y_r)
    phi = _polar_angle(y[0], y[1], phi_c0)
    phi_r = _polar_angle(x_r, y_r, phi_r0)
    stateful = opt.n_states > 0
    xc1 = y[5] if stateful else 0.0
    xc2 = y[6] if stateful else 0.0
    u1, u2, _, _, _, _, aux = _control(mode, y[0], y[1], y[2], y[3], y[4], rho, phi, x_r,
                                       y_r, theta_r, phi_r, rho_r, v_r, omega_r, gains, opt,
                                       np.nan, xc1, xc2, pc1, t0 + t)
    if stateful:
        k[i, 5], k[i, 6] = state_rate(opt.controller, xc1, xc2, pc1, aux, t0 + t, opt.law)
    if held:
        k[i, 0], k[i, 1], k[i, 2] = 0.0, 0.0, 0.0
    else:
        k[i, 0], k[i, 1], k[i, 2] = cartesian_rates(y[0], y[1], y[2], y[3], y[4])
    if not opt.limited:
        k[i, 3] = opt.g1 * u1 - f1
        k[i, 4] = opt.g2 * u2 - f2
        return
    u1, u2 = actuate(u1, u2, y[3], y[4], opt)
    k[i, 3] = bounded_rate(y[3], opt.g1 * u1 - f1, opt.v_max)    # saturated integrator
    k[i, 4] = bounded_rate(y[4], opt.g2 * u2 - f2, opt.w_max)


dopri5_closed_loop = embedded_rk(closed_loop_rhs, DOPRI5)


@njit(cache=True, inline="always")
def _step_limit(t, t_stop, st, v_r, rec_dt, opt, seg_t, n_seg):
    """The largest step allowed from ``t``: no crossing of a boundary the loop must see."""
    limit = min(t_stop, t + opt.max_step)
    if rec_dt > 0.0:
        t_rec = (math.floor(t / rec_dt + 1e-9) + 1.0) * rec_dt
        # t + max_step a rounding short of the record instant ends on it: with max_step =
        # rec_dt the shortfalls add up, step after step, beyond the tolerance of the
        # record test (1e-9 dt), and every record is skipped until the block's end
        limit = t_rec if limit >= t_rec - 1e-9 * opt.dt and t_rec <= t_stop else limit
    if opt.f_period > 0.0:
        limit = min(limit, (math.floor(t / opt.f_period + 1e-9) + 1.0) * opt.f_period)
    for m in range(1, n_seg):
        if seg_t[m] > t + 1e-12:
            limit = min(limit, seg_t[m])
            break
    if not st.frozen and v_r != 0.0:          # do not jump over the reference's stop
        rho_r = math.sqrt(st.x_r * st.x_r + st.y_r * st.y_r)
        near = (rho_r - 0.5 * opt.rho_eps) / abs(v_r)
        limit = min(limit, t + max(near, 1e-6))
    return limit


@njit(cache=True)
def reference_clear(x_r, y_r, theta_r, v_r, omega_r, duration, clearance):
    """Whether the reference, moving with constant ``(v_r, omega_r)`` from ``(x_r, y_r,
    theta_r)`` along (12) for ``duration`` s, keeps at least ``clearance`` from the
    origin: exactly on a line, by the circle's whole distance ``| |c| - |R| |`` from the
    origin on an arc (a lower bound, so an arc that never comes near may be refused).

    Parameters
    ----------
    x_r, y_r, theta_r : float
        The reference's posture now (m, rad).
    v_r, omega_r : float
        Its velocities, constant over ``duration`` (m/s, rad/s).
    duration : float
        How far ahead (s), >= 0.
    clearance : float
        The least distance from the origin (m).

    Returns
    -------
    bool

    Examples
    --------
    >>> reference_clear(1.0, 0.0, 0.0, 5.0, 0.0, 10.0, 0.5)     # moving away
    True
    >>> reference_clear(-5.0, 0.1, 0.0, 5.0, 0.0, 10.0, 0.5)    # passes 0.1 m away
    False
    >>> reference_clear(-5.0, 0.1, 0.0, 5.0, 0.0, 0.5, 0.5)     # ... but not yet
    True
    """
    if math.sqrt(x_r * x_r + y_r * y_r) < clearance:
        return False
    if omega_r == 0.0:
        d_x = math.cos(theta_r) * math.copysign(1.0, v_r)
        d_y = math.sin(theta_r) * math.copysign(1.0, v_r)
        s = min(max(-(x_r * d_x + y_r * d_y), 0.0), abs(v_r) * duration)
        p_x, p_y = x_r + s * d_x, y_r + s * d_y
        return math.sqrt(p_x * p_x + p_y * p_y) >= clearance
    radius = v_r / omega_r
    c_x, c_y = x_r - radius * math.sin(theta_r), y_r + radius * math.cos(theta_r)
    return abs(math.sqrt(c_x * c_x + c_y * c_y) - abs(radius)) >= clearance


@njit(cache=True, inline="always")
def _calm(sig, mode, v_r, omega_r, opt):
    """The conditions of a settled run at one instant besides its errors: no controller
    states of its own, no actuator bound active, the speeds within the settling
    tolerances per second of the reference's, the sliding variables inside the boundary
    layer, and a mode the supervisor keeps (the position mode behind a moving reference,
    the heading mode at a still one, while the distance stays below ``exit_distance``)."""
    if opt.n_states > 0 or sig.saturated > 0.0:
        return False
    if abs(sig.v - v_r) > opt.settle_distance or \
            abs(sig.omega - omega_r) > opt.settle_heading:
        return False
    if max(abs(sig.s1), abs(sig.s2), abs(sig.s_theta)) > opt.width:
        return False
    still = abs(v_r) <= opt.still_speed
    if mode == Mode.HEADING:
        return still and opt.settle_distance < opt.exit_distance
    return not still and (mode == Mode.POSITION or mode == Mode.REVERSE)


@njit(cache=True, inline="always")
def _settled_for_good(tally, t, calm_since, settle, horizon, v_r, omega_r, st, seg_t, n_seg):
    """``simulate(settle=...)``: errors within tolerance and :func:`_calm` for ``settle``
    s, the reference's velocity constant and its path clear of the origin
    (:func:`reference_clear`) to the horizon."""
    since = max(tally.unsettled_distance, tally.unsettled_heading, calm_since)
    if not (t > 0.0 and t - since >= settle):
        return False
    for m in range(1, n_seg):
        if t < seg_t[m] < horizon:
            return False                      # the reference's velocity changes ahead
    return reference_clear(st.x_r, st.y_r, st.theta_r, v_r, omega_r, horizon - t, CLEARANCE)


@njit(cache=True, inline="always")
def _run_continuous(i, k_start, k_stop, n_steps, rec_every, state, gains, opt, seg_t, seg_v,
                    seg_w, n_seg, dist, tally, rec, final, settle):
    st = state[i]
    law_gains = _law_gains(gains[i])
    dt = opt.dt
    horizon = n_steps * dt
    t_stop = min(k_stop + 1, n_steps) * dt
    rec_dt = rec_every * dt
    n = 5 + opt.n_states                      # with the controller's own states
    y = np.empty(n)
    y_new = np.empty(n)
    y_stage = np.empty(n)
    kk = np.empty((7, n))
    tiny = 1e-9 * dt
    budget = STEP_BUDGET + 10 * n_steps
    crawl = 0
    calm_since = st.t                         # counted afresh in each block
    while not st.done:
        t = st.t
        last = t >= horizon - tiny
        if t >= t_stop - tiny and not last:
            return                                  # the next block goes on from here
        kd = min(int(math.floor(t / dt + 1e-9)), n_steps - 1) - k_start
        f1 = dist[i, kd, 0] if 0 <= kd < dist.shape[1] else 0.0
        f2 = dist[i, kd, 1] if 0 <= kd < dist.shape[1] else 0.0
        u1, u2, _, _, det, mode, held, v_r, omega_r, distance, f1, f2, _ = _instant(
            t, t > 0.0, st, tally[i], final[i], law_gains, opt, seg_t[i], seg_v[i],
            seg_w[i], n_seg[i], f1, f2)
        if rec_every > 0:
            j = int(math.floor(t / rec_dt + 0.5))
            if abs(t - j * rec_dt) <= tiny and j < rec.shape[1]:
                rec[i, j] = final[i]
        if _input_fails(st, t, u1, u2, det, mode, opt):
            return
        if settle > 0.0 and not _calm(final[i], mode, v_r, omega_r, opt):
            calm_since = t
        if last or _settled_long_enough(tally[i], t, opt) or settle > 0.0 and \
                _settled_for_good(tally[i], t, calm_since, settle, horizon, v_r, omega_r, st,
                                  seg_t[i], n_seg[i]):
            _tally(tally[i], t, dt, True, mode, distance, final[i], st.v, st.omega, u1, u2,
                   opt)
            st.done = True
            return
        limit = _step_limit(t, t_stop, st, v_r, rec_dt, opt, seg_t[i], n_seg[i])
        h = min(st.h, limit - t) if st.h > 0.0 else min(1e-3, limit - t)
        y[0], y[1], y[2], y[3], y[4] = st.x, st.y, st.theta, st.v, st.omega
        if n > 5:
            y[5], y[6] = st.xc1, st.xc2
        args = (law_gains, opt, mode, held, (st.x_r, st.y_r, st.theta_r, v_r, omega_r),
                st.phi, st.phi_r, f1, f2, t, st.pc1)
        err = dopri5_closed_loop(y, h, args, kk, y_stage, y_new, opt.atol, opt.rtol, False)
        tally[i].steps += 1
        while not err <= 1.0 or tally[i].steps > budget:
            if tally[i].steps > budget:
                _stop(st, Status.STALLED, t)
                return
            if h <= H_MIN or not math.isfinite(err) and h <= 1e-6:
                status = Status.STALLED if math.isfinite(err) else Status.DIVERGED
                _stop(st, status, t)
                return
            shrink = 0.2 if not math.isfinite(err) else max(0.2, 0.9 * err ** -0.2)
            h = max(h * shrink, H_MIN)
            # a retry from the same y: the first stage is the last trial's (the same bits)
            err = dopri5_closed_loop(y, h, args, kk, y_stage, y_new, opt.atol, opt.rtol,
                                     True)
            tally[i].steps += 1
        crawl = crawl + 1 if h < H_CRAWL else 0
        if crawl > opt.crawl_steps:
            _stop(st, Status.STALLED, t)
            return
        _tally(tally[i], t, h, False, mode, distance, final[i], st.v, st.omega, u1, u2, opt)
        t_new = limit if t + h >= limit - tiny else t + h
        grow = 5.0 if err == 0.0 else min(5.0, max(0.2, 0.9 * err ** -0.2))
        st.h = h * grow
        st.x, st.y, st.theta, st.v, st.omega = y_new[0], y_new[1], y_new[2], y_new[3], y_new[4]
        if opt.limited:                   # the saturated integrator's bound, exactly
            st.v = clamp(st.v, opt.v_max)
            st.omega = clamp(st.omega, opt.w_max)
        if n > 5:                         # the controller's states, back on their set
            st.xc1, st.xc2 = state_project(opt.controller, y_new[5], y_new[6], st.pc1, t_new,
                                           opt.law)
        st.rho = math.sqrt(st.x * st.x + st.y * st.y)
        st.phi = _polar_angle(st.x, st.y, st.phi)
        if v_r != 0.0 or omega_r != 0.0:
            st.x_r, st.y_r, st.theta_r = reference_step(st.x_r, st.y_r, st.theta_r, v_r,
                                                        omega_r, h)
        st.phi_r = _polar_angle(st.x_r, st.y_r, st.phi_r)
        st.t = t_new
        if not _finite_and_bounded(st, opt.diverge_bound):
            _stop(st, Status.DIVERGED, t_new)
            return


@njit(cache=True, parallel=True)
def run_continuous_block(k_start, k_stop, n_steps, rec_every, state, gains, opt, seg_t,
                         seg_v, seg_w, n_seg, dist, tally, rec, final, settle):
    """Advance every run of the continuous system from its current instant to the end of
    the block of disturbance periods ``k_start .. k_stop`` (arguments as for
    :func:`polarsmc.sim.sampled.run_block`); ``settle > 0`` (s) stops a run once it has
    been settled for good for that long (:func:`_settled_for_good`; the dwell of the
    conditions besides the errors is counted afresh in each block)."""
    for i in prange(state.shape[0]):
        _run_continuous(i, k_start, k_stop, n_steps, rec_every, state, gains, opt, seg_t,
                        seg_v, seg_w, n_seg, dist, tally, rec, final, settle)
