"""The compiled closed loop: supervisor, controller, zero-order hold and plant, one run per
thread.

:func:`run_block` advances every run of a batch through a block of control steps; each
step of one run (:func:`_control_step`) reads the reference, lets the supervisor pick the
mode, evaluates that mode's law, records and tallies, checks for divergence and advances
the plant over the control period.  The data are named (:mod:`polarsmc.sim.layout`): ``st`` is
one run's :data:`~polarsmc.sim.layout.STATE` record, ``tally`` its
:data:`~polarsmc.sim.layout.TALLY`, ``sig`` its :data:`~polarsmc.sim.layout.SIGNAL`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .actuators import actuate, clamp, saturated, torques
from ..laws.sliding import heading_control, next_mode, position_law, worst_disturbance
from ..base.enums import Derivative, Mode, Origin, Status
from ..model.kinematics import wrap_angle
from .layout import LawGains
from .plant import rk4_cartesian, rk4_cartesian_bounded, rk4_polar, rk4_polar_bounded
from .registry import comparison_control, own_laws, state_step, supervised_control, \
    supervised_worst
from ..model.reference import reference_step, segment_velocity
from ..laws.surfaces import abs_smooth, tracking_errors

__all__ = ["run_block"]


@njit(cache=True, inline="always")
def _law_gains(g):
    """A run's gains record as the laws take it."""
    return LawGains(g.k0, g.k1, g.k2, g.k3, g.k3_heading, g.q1, g.q2, g.p1, g.p2, g.w_theta)


@njit(cache=True, inline="always")
def _control(mode, x, y, theta, v, omega, rho, phi, x_r, y_r, theta_r, phi_r, rho_r, v_r,
             omega_r, gains, opt, abs_st_prev, xc1, xc2, pc1, t):
    """The input of ``mode``'s law: ``(u1, u2, s1, s2, s_theta, det, aux)``; in
    ``Mode.BASELINE`` the registered controller ``opt.controller``'s, with its states
    ``xc1, xc2``, its constant ``pc1`` and ``aux`` what their rate needs (Dixon et al.'s
    rotation rate; :mod:`polarsmc.sim.registry`), 0 otherwise."""
    if mode == Mode.BASELINE:
        u1, u2, aux = comparison_control(opt.controller, x, y, theta, v, omega, x_r, y_r,
                                         theta_r, v_r, omega_r, xc1, xc2, pc1, t, opt.law)
        return u1, u2, 0.0, 0.0, 0.0, 1.0, aux
    if own_laws(opt.controller):                # a supervised controller's own laws
        u1, u2, s1, s2 = supervised_control(opt.controller, mode, x, y, theta, v, omega,
                                            x_r, y_r, theta_r, v_r, omega_r, gains, opt)
        return u1, u2, s1, s2, 0.0, 1.0, 0.0
    if mode == Mode.HEADING:
        u1, u2, s_theta = heading_control(theta, v, omega, theta_r, v_r, omega_r, gains, opt)
        return u1, u2, 0.0, s_theta, s_theta, 1.0, 0.0
    u1, u2, s1, s2, s_theta, det = position_law(rho, phi, theta, v, omega,
                                                max(rho_r, opt.rho_eps), phi_r, theta_r,
                                                v_r, omega_r, gains, opt, mode, abs_st_prev)
    return u1, u2, s1, s2, s_theta, det, 0.0


@njit(cache=True, inline="always")
def _record(sig, st, rho_r, v_r, omega_r, distance, u1, u2, s1, s2, s_theta, det, mode,
            f1, f2, u1_applied, u2_applied, tau_l, tau_r, sat):
    """Write the signals of this instant into the record ``sig``."""
    rho_e, phi_e, theta_e = tracking_errors(st.rho, st.phi, st.theta, rho_r, st.phi_r,
                                            st.theta_r)
    sig.x = st.x
    sig.y = st.y
    sig.theta = st.theta
    sig.v = st.v
    sig.omega = st.omega
    sig.rho = st.rho
    sig.phi = st.phi
    sig.x_r = st.x_r
    sig.y_r = st.y_r
    sig.theta_r = st.theta_r
    sig.rho_r = rho_r
    sig.phi_r = st.phi_r
    sig.v_r = v_r
    sig.omega_r = omega_r
    sig.rho_e = rho_e
    sig.phi_e = phi_e
    sig.theta_e = theta_e
    sig.distance = distance
    sig.u1 = u1
    sig.u2 = u2
    sig.s1 = s1
    sig.s2 = s2
    sig.s_theta = s_theta
    sig.det = det
    sig.mode = mode
    sig.f1 = f1
    sig.f2 = f2
    sig.u1_applied = u1_applied
    sig.u2_applied = u2_applied
    sig.tau_left = tau_l
    sig.tau_right = tau_r
    sig.saturated = 1.0 if sat else 0.0
    sig.zd1 = st.xc1
    sig.zd2 = st.xc2


@njit(cache=True, inline="always")
def _tally(tally, t, dt, last, mode, distance, sig, v, omega, u1, u2, opt):
    """Running metrics over ``[t, t + dt)`` (rectangle rule) and the settling bookkeeping;
    ``sig`` is this instant's record (``theta_e``, the applied torques, ``saturated``)."""
    theta_e = sig.theta_e
    if not last:
        tally.iae += distance * dt
        tally.ise += distance * distance * dt
        tally.effort += (u1 * u1 + u2 * u2) * dt
        if mode == Mode.HEADING:
            tally.time_heading += dt
        if sig.saturated > 0.0:
            tally.time_saturated += dt
    tally.peak_distance = max(tally.peak_distance, distance)
    tally.peak_heading = max(tally.peak_heading, abs(theta_e))
    tally.peak_u1 = max(tally.peak_u1, abs(u1))
    tally.peak_u2 = max(tally.peak_u2, abs(u2))
    tally.peak_v = max(tally.peak_v, abs(v))
    tally.peak_omega = max(tally.peak_omega, abs(omega))
    # wheel torques (19) of the applied input, tau = H u + F(z), z_r_dot = 0
    tally.peak_torque = max(tally.peak_torque, abs(sig.tau_left), abs(sig.tau_right))
    if t > 0.0:
        tally.tv_v += abs(v - tally.prev_v)
        tally.tv_omega += abs(omega - tally.prev_omega)
    tally.prev_v = v
    tally.prev_omega = omega
    if distance > opt.settle_distance:
        tally.unsettled_distance = t + dt
    if abs(theta_e) > opt.settle_heading:
        tally.unsettled_heading = t + dt


@njit(cache=True, inline="always")
def _stop(st, status, t):
    st.status = status
    st.done = True
    st.t_end = t


@njit(cache=True, inline="always")
def _advance(st, a1, a2, held, v_r, omega_r, opt, y, k, y_stage):
    """Plant and reference over one control period with the accelerations held.

    The robot is integrated in Cartesian form (10), or, with the literal origin rule
    ``Origin.FREEZE``, in polar form (11) with its rates zero while ``rho < rho_eps``.
    """
    dt = opt.dt
    h = dt / opt.substeps
    polar = opt.origin == Origin.FREEZE
    bounded = opt.v_max < math.inf or opt.w_max < math.inf
    if held and not polar:
        st.v = st.v + dt * a1        # robot and reference both inside rho_eps: posture held
        st.omega = st.omega + dt * a2
        if bounded:
            st.v = clamp(st.v, opt.v_max)
            st.omega = clamp(st.omega, opt.w_max)
    elif bounded:
        _advance_bounded(st, a1, a2, polar, opt, y, k, y_stage)
    else:
        if polar:
            y[0], y[1], y[2] = st.rho, st.phi, st.theta
        else:
            y[0], y[1], y[2] = st.x, st.y, st.theta
        v = st.v
        omega = st.omega
        for _ in range(opt.substeps):
            if not polar:
                rk4_cartesian(y, h, (v, omega, a1, a2), k, y_stage)
            elif y[0] >= opt.rho_eps:    # the paper's rule: rates zero inside rho_eps
                rk4_polar(y, h, (v, omega, a1, a2), k, y_stage)
            v = v + h * a1
            omega = omega + h * a2
        st.v = v
        st.omega = omega
        _set_posture(st, y, polar)
    if v_r != 0.0 or omega_r != 0.0:
        st.x_r, st.y_r, st.theta_r = reference_step(st.x_r, st.y_r, st.theta_r, v_r,
                                                    omega_r, dt)
    rho_r = math.sqrt(st.x_r * st.x_r + st.y_r * st.y_r)
    if rho_r > 0.0:
        st.phi_r = st.phi_r + wrap_angle(math.atan2(st.y_r, st.x_r) - st.phi_r)


@njit(cache=True, inline="always")
def _advance_bounded(st, a1, a2, polar, opt, y, k, y_stage):
    """:func:`_advance`'s robot with bounds on ``|v|``, ``|omega|``: a saturated
    integrator, ``v(t) = clamp(v + a1 t, v_max)``."""
    h = opt.dt / opt.substeps
    if polar:
        y[0], y[1], y[2] = st.rho, st.phi, st.theta
    else:
        y[0], y[1], y[2] = st.x, st.y, st.theta
    v = st.v
    omega = st.omega
    for _ in range(opt.substeps):
        args = (v, omega, a1, a2, opt.v_max, opt.w_max)
        if not polar:
            rk4_cartesian_bounded(y, h, args, k, y_stage)
        elif y[0] >= opt.rho_eps:
            rk4_polar_bounded(y, h, args, k, y_stage)
        v = clamp(v + h * a1, opt.v_max)
        omega = clamp(omega + h * a2, opt.w_max)
    st.v = v
    st.omega = omega
    _set_posture(st, y, polar)


@njit(cache=True, inline="always")
def _set_posture(st, y, polar):
    """The robot's posture from the integrated ``y``, Cartesian or polar (11)."""
    st.theta = y[2]
    if polar:
        st.rho, st.phi = y[0], y[1]
        st.x = st.rho * math.cos(st.phi)
        st.y = st.rho * math.sin(st.phi)
    else:
        st.x, st.y = y[0], y[1]
        st.rho = math.sqrt(st.x * st.x + st.y * st.y)
        if st.rho > 0.0:           # keep the polar angle continuous
            st.phi = st.phi + wrap_angle(math.atan2(st.y, st.x) - st.phi)


@njit(cache=True, inline="always")
def _finite_and_bounded(st, bound):
    return (math.isfinite(st.x) and math.isfinite(st.y) and math.isfinite(st.theta)
            and math.isfinite(st.v) and math.isfinite(st.omega) and st.rho <= bound
            and abs(st.v) <= bound and abs(st.omega) <= bound)


@njit(cache=True, inline="always")
def _worst(t, st, mode, s1, s2, s_theta, rho_r, v_r, gains, opt):
    """``Disturbance(kind="worst")``: set at the first instant of each sample period from
    the state there, then held."""
    j = math.floor(t / opt.f_period + 1e-9)
    if j != st.f_index and own_laws(opt.controller):
        st.f1, st.f2 = supervised_worst(opt.controller, mode, s1, s2, opt.f_bound)
        st.f_index = j
    elif j != st.f_index:
        rho_e, phi_e, _ = tracking_errors(st.rho, st.phi, st.theta, rho_r, st.phi_r,
                                          st.theta_r)
        st.f1, st.f2 = worst_disturbance(mode, s1, s2, s_theta, st.phi - st.theta, rho_e,
                                         phi_e, st.v, v_r, gains.k0, opt.f_bound, opt,
                                         gains.w_theta)
        st.f_index = j
    return st.f1, st.f2


@njit(cache=True, inline="always")
def _instant(t, count_switch, st, tally, sig, gains, opt, seg_t, seg_v, seg_w, n_seg, f1, f2):
    """Everything at one instant before the plant moves: the reference's velocity and its
    stop inside ``rho_eps``, the supervisor, the law, the signals, ``t_end``.

    Returns ``(u1, u2, a1, a2, det, mode, held, v_r, omega_r, distance, f1, f2, aux)``:
    ``u`` is the input the law commands, ``a = diag(input_gain) u_applied - f`` the
    plant's accelerations with the input the actuators deliver, ``f`` the disturbance
    passed in, or the worst case (``opt.worst``) set on its sample grid, and ``aux`` what
    the rate of the controller's states needs (:func:`_control`).
    """
    rho_eps = opt.rho_eps
    rho_r = math.sqrt(st.x_r * st.x_r + st.y_r * st.y_r)
    if not st.frozen and rho_r < rho_eps:
        st.frozen = True                          # Section III: the reference stops
    if st.frozen:
        v_r = 0.0
        omega_r = 0.0
    else:
        v_r, omega_r = segment_velocity(t, seg_t, seg_v, seg_w, n_seg)
    distance = math.sqrt((st.x - st.x_r) ** 2 + (st.y - st.y_r) ** 2)
    # a robot whose posture the origin rule holds is not moving, whatever v says
    held = st.rho < rho_eps and (opt.origin == Origin.FREEZE
                                 or (opt.origin == Origin.JOINT and st.frozen))
    if not opt.supervised:
        mode = Mode.BASELINE.value                 # a baseline bypasses the supervisor
    else:
        mode = next_mode(st.mode, distance, 0.0 if held else st.v, v_r, opt)
        if count_switch and mode != st.mode:
            tally.switches += 1
    prev = st.abs_st_prev if mode == st.mode else np.nan
    st.mode = mode
    u1, u2, s1, s2, s_theta, det, aux = _control(
        mode, st.x, st.y, st.theta, st.v, st.omega, st.rho, st.phi, st.x_r, st.y_r,
        st.theta_r, st.phi_r, rho_r, v_r, omega_r, gains, opt, prev, st.xc1, st.xc2,
        st.pc1, t)
    st.abs_st_prev = abs_smooth(s_theta, gains.w_theta)[0]
    if opt.worst:
        f1, f2 = _worst(t, st, mode, s1, s2, s_theta, rho_r, v_r, gains, opt)
    u1_applied, u2_applied, a1, a2, sat = _actuators(st, u1, u2, f1, f2, opt)
    tau_l, tau_r = torques(st.v, st.omega, u1_applied, u2_applied, opt)
    _record(sig, st, rho_r, v_r, omega_r, distance, u1, u2, s1, s2, s_theta, det, mode, f1,
            f2, u1_applied, u2_applied, tau_l, tau_r, sat)
    st.t_end = t
    if mode == Mode.POSITION or mode == Mode.REVERSE:
        tally.min_det = min(tally.min_det, abs(det))
    return u1, u2, a1, a2, det, mode, held, v_r, omega_r, distance, f1, f2, aux


@njit(cache=True, inline="always")
def _actuators(st, u1, u2, f1, f2, opt):
    """The input the actuators deliver (:func:`~polarsmc.sim.actuators.actuate`), the plant's
    accelerations ``diag(input_gain) u_applied - f`` and whether a bound is active."""
    if not opt.limited:
        return u1, u2, opt.g1 * u1 - f1, opt.g2 * u2 - f2, False
    u1_applied, u2_applied = actuate(u1, u2, st.v, st.omega, opt)
    a1 = opt.g1 * u1_applied - f1
    a2 = opt.g2 * u2_applied - f2
    sat = saturated(u1, u2, u1_applied, u2_applied, st.v, st.omega, a1, a2, opt)
    return u1_applied, u2_applied, a1, a2, sat


@njit(cache=True, inline="always")
def _input_fails(st, t, u1, u2, det, mode, opt):
    """Stop the run if the input is non-finite or beyond the bound, or the exact
    reading's determinant has (nearly) vanished."""
    if not (math.isfinite(u1) and math.isfinite(u2)) or abs(u1) > opt.diverge_bound \
            or abs(u2) > opt.diverge_bound:
        _stop(st, Status.DIVERGED, t)
        return True
    if opt.derivative == Derivative.EXACT and (mode == Mode.POSITION or mode == Mode.REVERSE) \
            and abs(det) < opt.det_tol:
        _stop(st, Status.SINGULAR, t)
        return True
    return False


@njit(cache=True, inline="always")
def _settled_long_enough(tally, t, opt):
    """``Options.early_exit``: the errors have stayed within tolerance for ``hold`` s."""
    since = max(tally.unsettled_distance, tally.unsettled_heading)
    return opt.hold > 0.0 and t > 0.0 and t - since >= opt.hold


@njit(cache=True, inline="always")
def _control_step(k, n_steps, rec_every, st, tally, sig, rec, gains, opt, seg_t, seg_v, seg_w,
                  n_seg, f1, f2, y, kk, y_stage):
    """One control period of one run; returns True once the run has stopped."""
    dt = opt.dt
    t = k * dt
    u1, u2, a1, a2, det, mode, held, v_r, omega_r, distance, f1, f2, aux = _instant(
        t, k > 0, st, tally, sig, gains, opt, seg_t, seg_v, seg_w, n_seg, f1, f2)
    if rec_every > 0 and k % rec_every == 0:
        rec[k // rec_every] = sig
    if _input_fails(st, t, u1, u2, det, mode, opt):
        return True
    if _settled_long_enough(tally, t, opt):
        _tally(tally, t, dt, True, mode, distance, sig, st.v, st.omega, u1, u2, opt)
        st.done = True
        return True
    _tally(tally, t, dt, k == n_steps, mode, distance, sig, st.v, st.omega, u1, u2, opt)
    if k == n_steps:
        return True
    # plant over one control period: z_dot = z_r_dot + g u - f, z_r_dot = 0 within segments
    _advance(st, a1, a2, held, v_r, omega_r, opt, y, kk, y_stage)
    if opt.n_states > 0:                      # the controller's own states, at its rate
        st.xc1, st.xc2 = state_step(opt.controller, st.xc1, st.xc2, st.pc1, aux, t, dt,
                                    opt.law)
    if not _finite_and_bounded(st, opt.diverge_bound):
        _stop(st, Status.DIVERGED, t + dt)
        return True
    return False


@njit(cache=True, inline="always")
def _run_block(i, k_start, k_stop, n_steps, rec_every, state, gains, opt, seg_t, seg_v,
               seg_w, n_seg, dist, tally, rec, final):
    st = state[i]
    law_gains = _law_gains(gains[i])
    y = np.empty(3)
    kk = np.empty((4, 3))
    y_stage = np.empty(3)
    for k in range(k_start, k_stop + 1):
        if st.done or k > n_steps:
            return
        f1 = 0.0
        f2 = 0.0
        if k < n_steps:
            f1 = dist[i, k - k_start, 0]
            f2 = dist[i, k - k_start, 1]
        stopped = _control_step(k, n_steps, rec_every, st, tally[i], final[i], rec[i],
                                law_gains, opt, seg_t[i], seg_v[i], seg_w[i], n_seg[i], f1, f2,
                                y, kk, y_stage)
        if stopped:
            if k == n_steps:
                st.done = True
            return


@njit(cache=True, parallel=True)
def run_block(k_start, k_stop, n_steps, rec_every, state, gains, opt, seg_t, seg_v, seg_w,
              n_seg, dist, tally, rec, final):
    """Advance every run through control steps ``k_start .. k_stop`` (inclusive).

    Parameters
    ----------
    k_start, k_stop, n_steps : int
        The block's first and last step, and the horizon in steps.
    rec_every : int
        Record every ``rec_every`` steps into ``rec`` (0: never).
    state : ndarray of STATE, shape (n_runs,)
        Carried between blocks; updated in place.
    gains : ndarray of GAINS, shape (n_runs,)
        Per-run gains.
    opt : KernelOptions
        Shared options.
    seg_t, seg_v, seg_w : ndarray, shape (n_runs, n_segments)
        Piecewise-constant reference profiles; ``n_seg[i]`` segments are used.
    n_seg : ndarray of int
    dist : ndarray, shape (n_runs, block, 2)
        Disturbance ``(f1, f2)`` of each control period of the block.
    tally : ndarray of TALLY, shape (n_runs,)
        Running metrics; updated in place.
    rec : ndarray of SIGNAL, shape (n_runs, n_records)
        Recorded signals.
    final : ndarray of SIGNAL, shape (n_runs,)
        Signals at the last instant reached.
    """
    for i in prange(state.shape[0]):
        _run_block(i, k_start, k_stop, n_steps, rec_every, state, gains, opt, seg_t, seg_v,
                   seg_w, n_seg, dist, tally, rec, final)
