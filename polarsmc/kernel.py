"""The compiled closed loop: controller, supervisor and RK4 plant, one run per thread.

The mathematics is the same as in :mod:`polarsmc.controllers` (NumPy matrix form), written
out one scalar formula per line with the paper's symbols, so that numba can compile it.
``tests/test_kernel.py`` checks each piece against the NumPy version.

Layout of the per-run arrays (all float64):

* ``state[i]``: see ``ST_*`` below; carried from one block of steps to the next.
* ``par[i]``: the gains, ``PAR_*``.
* ``opt``: options shared by every run, ``OPT_*``.
* ``acc[i]``: running metrics, ``ACC_*``.
* ``rec[i, j]``: recorded signals, columns ``SIGNALS``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .kinematics import wrap_angle as _wrap_py

wrap = njit(cache=True)(_wrap_py)

SIGNALS = ("x", "y", "theta", "v", "omega", "rho", "phi",
           "x_r", "y_r", "theta_r", "rho_r", "phi_r", "v_r", "omega_r",
           "rho_e", "phi_e", "theta_e", "distance",
           "u1", "u2", "s1", "s2", "s_theta", "det", "mode", "f1", "f2")
SIG = {name: j for j, name in enumerate(SIGNALS)}
N_SIG = len(SIGNALS)

# state columns
(ST_X, ST_Y, ST_TH, ST_V, ST_W, ST_PHI, ST_RHO, ST_XR, ST_YR, ST_THR, ST_PHIR,
 ST_FROZEN, ST_MODE, ST_STATUS, ST_TEND, ST_DONE) = range(16)
N_ST = 16
# gains
PAR_K0, PAR_K1, PAR_K2, PAR_K3, PAR_K3H, PAR_Q1, PAR_Q2, PAR_P1, PAR_P2 = range(9)
N_PAR = 9
# options
(OPT_SIGN, OPT_WIDTH, OPT_RHOEPS, OPT_EXACT, OPT_DETTOL, OPT_ENTER_D, OPT_EXIT_D,
 OPT_ENTER_V, OPT_STILL_V, OPT_BOUND, OPT_FREEZE, OPT_SETTLE_D, OPT_SETTLE_H, OPT_DT,
 OPT_SUB, OPT_BRAKE, OPT_USE_N, OPT_CTRL, OPT_KX, OPT_KY, OPT_KTH, OPT_KV, OPT_G1,
 OPT_G2) = range(24)
N_OPT = 24
# running metrics
(ACC_PEAK_D, ACC_PEAK_H, ACC_IAE, ACC_ISE, ACC_EFFORT, ACC_TV_V, ACC_TV_W, ACC_SWITCHES,
 ACC_UNSETTLED_D, ACC_UNSETTLED_H, ACC_PEAK_U1, ACC_PEAK_U2, ACC_T_HEADING, ACC_PREV_V,
 ACC_PREV_W, ACC_MIN_DET) = range(16)
N_ACC = 16

STATUS = ("ok", "diverged", "singular")


@njit(cache=True)
def switch(x, sign_mode, width):
    """sgn(x), or sat(x / width) when ``sign_mode == 0`` (see surfaces.switch)."""
    if sign_mode == 1:
        return (x > 0.0) - (x < 0.0) + 0.0
    r = x / width
    return min(1.0, max(-1.0, r))


@njit(cache=True)
def switch_rate(x, x_dot, sign_mode, width):
    """Rate of :func:`switch` along x(t) (see surfaces.switch_rate)."""
    if sign_mode == 1 or abs(x) >= width:
        return 0.0
    return x_dot / width


@njit(cache=True)
def position_control(rho_c, phi_c, theta_c, v_c, omega_c, rho_r, phi_r, theta_r, v_r, omega_r,
                     par, opt, kind_n):
    """Law (20) with surface (17) (kind_n = 0) or law (33) with surface (32) (kind_n = 1).

    Returns u1, u2, s1, s2, s_theta, det.
    """
    k0 = par[PAR_K0]
    k1 = par[PAR_K1]
    k2 = par[PAR_K2]
    k3 = par[PAR_K3]
    sign_mode = int(opt[OPT_SIGN])
    width = opt[OPT_WIDTH]
    sg = -1.0 if kind_n == 1 else 1.0          # N flips the sign of M's second row (but theta)

    # robot rates (11), with rho replaced by max(rho, rho_eps) where it divides
    alpha_c = phi_c - theta_c
    c = math.cos(alpha_c)
    s = math.sin(alpha_c)
    rho_t = max(rho_c, opt[OPT_RHOEPS])
    rho_c_dot = v_c * c
    phi_c_dot = -v_c * s / rho_t
    theta_c_dot = omega_c
    alpha_c_dot = phi_c_dot - theta_c_dot

    # reference rates (12) and accelerations
    alpha_r = phi_r - theta_r
    cr = math.cos(alpha_r)
    sr_ = math.sin(alpha_r)
    rho_r_dot = v_r * cr
    phi_r_dot = -v_r * sr_ / rho_r
    theta_r_dot = omega_r
    alpha_r_dot = phi_r_dot - theta_r_dot
    rho_r_ddot = -v_r * sr_ * alpha_r_dot
    phi_r_ddot = -v_r * (cr * alpha_r_dot * rho_r - sr_ * rho_r_dot) / (rho_r * rho_r)
    theta_r_ddot = 0.0

    # tracking errors (13), angles wrapped, and their rates
    rho_e = rho_c - rho_r
    phi_e = wrap(phi_c - phi_r)
    theta_e = wrap(theta_c - theta_r)
    rho_e_dot = rho_c_dot - rho_r_dot
    phi_e_dot = phi_c_dot - phi_r_dot
    theta_e_dot = theta_c_dot - theta_r_dot

    # sliding variables (14); rho_c * s_phi is formed without dividing by rho_c (Remark 1)
    s_rho = rho_e_dot + k1 * rho_e
    rho_s_phi = rho_c * (phi_e_dot + k2 * phi_e)
    s_theta = theta_e_dot + k3 * theta_e
    abs_st = abs(s_theta)

    # surface (17) / (32)
    sig_rho = switch(rho_e, sign_mode, width)
    sig_phi = switch(phi_e, sign_mode, width)
    a = s_rho + k0 * sig_rho * abs_st            # first entry of the bracketed vector
    b = rho_s_phi + k0 * sig_phi * abs_st        # rho_c times its second entry
    s1 = c * a - s * b
    s2 = sg * (s * a + c * b) + s_theta

    # g = d[k0 |s_theta| g]/d(k0 |s_theta|) and its rate along the kinematics
    g1 = c * sig_rho - s * sig_phi
    g2 = sg * (s * sig_rho + c * sig_phi)
    dsig_rho = switch_rate(rho_e, rho_e_dot, sign_mode, width)
    dsig_phi = switch_rate(phi_e, phi_e_dot, sign_mode, width)
    g1_dot = alpha_c_dot * (-s * sig_rho - c * sig_phi) + c * dsig_rho - s * dsig_phi
    g2_dot = sg * (alpha_c_dot * (c * sig_rho - s * sig_phi) + s * dsig_rho + c * dsig_phi)
    sgn_st = (s_theta > 0.0) - (s_theta < 0.0) + 0.0
    abs_st_dot_kin = sgn_st * k3 * theta_e_dot   # d|s_theta|/dt without omega_e_dot
    bracket1 = k0 * (abs_st_dot_kin * g1 + abs_st * g1_dot)
    bracket2 = k0 * (abs_st_dot_kin * g2 + abs_st * g2_dot)

    # Mdot_c (qr_dot - K e) + M_c (qr_ddot - K e_dot); M_r terms sum to z_r_dot = 0;
    # the theta column of Mdot_c is zero, that of M_c is (0, 1)
    w1 = rho_r_dot - k1 * rho_e
    w2 = phi_r_dot - k2 * phi_e
    y1 = rho_r_ddot - k1 * rho_e_dot
    y2 = phi_r_ddot - k2 * phi_e_dot
    y3 = theta_r_ddot - k3 * theta_e_dot
    m11d = -s * alpha_c_dot
    m12d = -rho_c_dot * s - rho_c * c * alpha_c_dot
    m21d = sg * c * alpha_c_dot
    m22d = sg * (rho_c_dot * c - rho_c * s * alpha_c_dot)
    r1 = m11d * w1 + m12d * w2 + c * y1 - rho_c * s * y2
    r2 = m21d * w1 + m22d * w2 + sg * (s * y1 + rho_c * c * y2) + y3
    r1 = r1 - bracket1 - par[PAR_Q1] * s1 - par[PAR_P1] * switch(s1, sign_mode, width)
    r2 = r2 - bracket2 - par[PAR_Q2] * s2 - par[PAR_P2] * switch(s2, sign_mode, width)

    if opt[OPT_EXACT] == 0.0:
        return r1, r2, s1, s2, s_theta, 1.0
    # exact reading: bracket also holds k0 sgn(s_theta) g (omega_c_dot - omega_r_dot) = ... u2
    det = 1.0 + k0 * sgn_st * g2
    u2 = r2 / det
    u1 = r1 - k0 * sgn_st * g1 * u2
    return u1, u2, s1, s2, s_theta, det


@njit(cache=True)
def heading_control(theta_c, v_c, omega_c, theta_r, v_r, omega_r, par, opt):
    """Law (35) with surface (34).  Returns u1, u2, s_theta.

    ``u1 = 0`` as in (35), or, with the ``brake`` option, ``-q1 (v_c - v_r) - p1 sat(v_c - v_r)``.
    """
    k3h = par[PAR_K3H]
    u1 = 0.0
    if opt[OPT_BRAKE] != 0.0:
        s_v = v_c - v_r
        u1 = -par[PAR_Q1] * s_v - par[PAR_P1] * switch(s_v, int(opt[OPT_SIGN]), opt[OPT_WIDTH])
    theta_e = wrap(theta_c - theta_r)
    theta_e_dot = omega_c - omega_r
    s_theta = theta_e_dot + k3h * theta_e
    u2 = (-k3h * theta_e_dot - par[PAR_Q2] * s_theta
          - par[PAR_P2] * switch(s_theta, int(opt[OPT_SIGN]), opt[OPT_WIDTH]))
    return u1, u2, s_theta


@njit(cache=True)
def kanayama_control(x, y, theta, v, omega, x_r, y_r, theta_r, v_r, omega_r, opt):
    """Baseline: Kanayama et al.'s law (robot-frame errors) and a velocity loop.
    Returns u1, u2 (see baselines.kanayama_law)."""
    c = math.cos(theta)
    s = math.sin(theta)
    e_x = c * (x_r - x) + s * (y_r - y)
    e_y = -s * (x_r - x) + c * (y_r - y)
    e_theta = wrap(theta_r - theta)
    v_k = v_r * math.cos(e_theta) + opt[OPT_KX] * e_x
    omega_k = omega_r + v_r * (opt[OPT_KY] * e_y + opt[OPT_KTH] * math.sin(e_theta))
    return opt[OPT_KV] * (v_k - v), opt[OPT_KV] * (omega_k - omega)


@njit(cache=True)
def next_mode(mode, distance, v_c, v_r, opt):
    """Table I with hysteresis (see controllers.select_mode)."""
    position = 1 if (v_r < 0.0 and opt[OPT_USE_N] != 0.0) else 0
    still = abs(v_r) <= opt[OPT_STILL_V]
    if mode == 2:
        if still and distance <= opt[OPT_EXIT_D]:
            return 2
        return position
    if still and distance < opt[OPT_ENTER_D] and abs(v_c) < opt[OPT_ENTER_V]:
        return 2
    return position


@njit(cache=True)
def plant_rk4(x, y, th, v, w, a1, a2, h, freeze, rho_eps):
    """One RK4 step of kinematics (10) (or (11) when ``freeze``) driven by (22) with
    ``v_dot = a1``, ``omega_dot = a2`` held over the step.

    With ``freeze`` the first three arguments are ``rho, phi, theta`` and (11) is integrated
    with the paper's rule: all rates zero while ``rho < rho_eps``.
    """
    if freeze:
        if x < rho_eps:
            return x, y, th, v + a1 * h, w + a2 * h
        k1x = v * math.cos(y - th)
        k1y = -v * math.sin(y - th) / x
        k1t = w
        v2 = v + 0.5 * h * a1
        w2 = w + 0.5 * h * a2
        x2 = x + 0.5 * h * k1x
        y2 = y + 0.5 * h * k1y
        t2 = th + 0.5 * h * k1t
        k2x = v2 * math.cos(y2 - t2)
        k2y = -v2 * math.sin(y2 - t2) / x2
        k2t = w2
        x3 = x + 0.5 * h * k2x
        y3 = y + 0.5 * h * k2y
        t3 = th + 0.5 * h * k2t
        k3x = v2 * math.cos(y3 - t3)
        k3y = -v2 * math.sin(y3 - t3) / x3
        k3t = w2
        v4 = v + h * a1
        w4 = w + h * a2
        x4 = x + h * k3x
        y4 = y + h * k3y
        t4 = th + h * k3t
        k4x = v4 * math.cos(y4 - t4)
        k4y = -v4 * math.sin(y4 - t4) / x4
        k4t = w4
    else:
        k1x = v * math.cos(th)
        k1y = v * math.sin(th)
        k1t = w
        v2 = v + 0.5 * h * a1
        w2 = w + 0.5 * h * a2
        t2 = th + 0.5 * h * k1t
        k2x = v2 * math.cos(t2)
        k2y = v2 * math.sin(t2)
        k2t = w2
        t3 = th + 0.5 * h * k2t
        k3x = v2 * math.cos(t3)
        k3y = v2 * math.sin(t3)
        k3t = w2
        v4 = v + h * a1
        w4 = w + h * a2
        t4 = th + h * k3t
        k4x = v4 * math.cos(t4)
        k4y = v4 * math.sin(t4)
        k4t = w4
    x = x + h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x)
    y = y + h / 6.0 * (k1y + 2.0 * k2y + 2.0 * k3y + k4y)
    th = th + h / 6.0 * (k1t + 2.0 * k2t + 2.0 * k3t + k4t)
    return x, y, th, v + h * a1, w + h * a2


@njit(cache=True)
def reference_step(xr, yr, thr, v_r, w_r, h):
    """Exact step of the reference model (12) (written in Cartesian form) over ``h`` with
    ``v_r``, ``omega_r`` constant: a straight segment or a circular arc."""
    if w_r == 0.0:
        return xr + v_r * h * math.cos(thr), yr + v_r * h * math.sin(thr), thr
    th_new = thr + w_r * h
    return (xr + v_r / w_r * (math.sin(th_new) - math.sin(thr)),
            yr - v_r / w_r * (math.cos(th_new) - math.cos(thr)), th_new)


@njit(cache=True)
def _segment_velocity(t, seg_t, seg_v, seg_w, n_seg):
    j = 0
    for m in range(1, n_seg):
        if t >= seg_t[m]:
            j = m
    return seg_v[j], seg_w[j]


@njit(cache=True)
def _run_block(i, k_start, k_stop, n_steps, rec_every, state, par, opt, seg_t, seg_v, seg_w,
               n_seg, dist, acc, rec, final):
    dt = opt[OPT_DT]
    n_sub = int(opt[OPT_SUB])
    h = dt / n_sub
    freeze = opt[OPT_FREEZE] == 1.0
    joint = opt[OPT_FREEZE] == 2.0
    rho_eps = opt[OPT_RHOEPS]
    bound = opt[OPT_BOUND]
    st = state[i]
    p = par[i]
    for k in range(k_start, k_stop + 1):
        if st[ST_DONE] != 0.0 or k > n_steps:
            return
        t = k * dt
        x = st[ST_X]
        y = st[ST_Y]
        th = st[ST_TH]
        v = st[ST_V]
        w = st[ST_W]
        rho_c = st[ST_RHO]
        phi_c = st[ST_PHI]
        xr = st[ST_XR]
        yr = st[ST_YR]
        thr = st[ST_THR]
        phir = st[ST_PHIR]
        rho_r = math.sqrt(xr * xr + yr * yr)
        if st[ST_FROZEN] == 0.0 and rho_r < rho_eps:
            st[ST_FROZEN] = 1.0                     # Section III: the reference stops
        if st[ST_FROZEN] != 0.0:
            v_r = 0.0
            w_r = 0.0
        else:
            v_r, w_r = _segment_velocity(t, seg_t[i], seg_v[i], seg_w[i], n_seg[i])
        distance = math.sqrt((x - xr) ** 2 + (y - yr) ** 2)
        # a robot whose posture the origin rule holds is not moving, whatever v says
        held = rho_c < rho_eps and (freeze or (joint and st[ST_FROZEN] != 0.0))
        if opt[OPT_CTRL] == 1.0:
            mode = 3                                  # the baseline: no supervisor
        else:
            mode = next_mode(int(st[ST_MODE]), distance, 0.0 if held else v, v_r, opt)
            if k > 0 and mode != int(st[ST_MODE]):
                acc[i, ACC_SWITCHES] += 1.0
        st[ST_MODE] = mode
        det = 1.0
        if mode == 3:
            u1, u2 = kanayama_control(x, y, th, v, w, xr, yr, thr, v_r, w_r, opt)
            s1 = 0.0
            s2 = 0.0
            s_th = 0.0
        elif mode == 2:
            u1, u2, s_th = heading_control(th, v, w, thr, v_r, w_r, p, opt)
            s1 = 0.0
            s2 = s_th
        else:
            u1, u2, s1, s2, s_th, det = position_control(
                rho_c, phi_c, th, v, w, max(rho_r, rho_eps), phir, thr, v_r, w_r, p, opt, mode)
        rho_e = rho_c - rho_r
        phi_e = wrap(phi_c - phir)
        theta_e = wrap(th - thr)
        f1 = 0.0
        f2 = 0.0
        if k < n_steps:
            f1 = dist[i, k - k_start, 0]
            f2 = dist[i, k - k_start, 1]
        sig = final[i]
        sig[0] = x; sig[1] = y; sig[2] = th; sig[3] = v; sig[4] = w
        sig[5] = rho_c; sig[6] = phi_c; sig[7] = xr; sig[8] = yr; sig[9] = thr
        sig[10] = rho_r; sig[11] = phir; sig[12] = v_r; sig[13] = w_r
        sig[14] = rho_e; sig[15] = phi_e; sig[16] = theta_e; sig[17] = distance
        sig[18] = u1; sig[19] = u2; sig[20] = s1; sig[21] = s2; sig[22] = s_th
        sig[23] = det; sig[24] = mode; sig[25] = f1; sig[26] = f2
        if rec_every > 0 and k % rec_every == 0:
            j = k // rec_every
            for m in range(N_SIG):
                rec[i, j, m] = sig[m]
        st[ST_TEND] = t
        if mode < 2:
            acc[i, ACC_MIN_DET] = min(acc[i, ACC_MIN_DET], abs(det))
        if not (math.isfinite(u1) and math.isfinite(u2)) or abs(u1) > bound or abs(u2) > bound:
            st[ST_STATUS] = 1.0
            st[ST_DONE] = 1.0
            return
        if opt[OPT_EXACT] != 0.0 and mode < 2 and abs(det) < opt[OPT_DETTOL]:
            st[ST_STATUS] = 2.0
            st[ST_DONE] = 1.0
            return
        # running metrics over [t, t + dt) (rectangle rule)
        if k < n_steps:
            acc[i, ACC_IAE] += distance * dt
            acc[i, ACC_ISE] += distance * distance * dt
            acc[i, ACC_EFFORT] += (u1 * u1 + u2 * u2) * dt
            if mode == 2:
                acc[i, ACC_T_HEADING] += dt
        acc[i, ACC_PEAK_D] = max(acc[i, ACC_PEAK_D], distance)
        acc[i, ACC_PEAK_H] = max(acc[i, ACC_PEAK_H], abs(theta_e))
        acc[i, ACC_PEAK_U1] = max(acc[i, ACC_PEAK_U1], abs(u1))
        acc[i, ACC_PEAK_U2] = max(acc[i, ACC_PEAK_U2], abs(u2))
        if k > 0:
            acc[i, ACC_TV_V] += abs(v - acc[i, ACC_PREV_V])
            acc[i, ACC_TV_W] += abs(w - acc[i, ACC_PREV_W])
        acc[i, ACC_PREV_V] = v
        acc[i, ACC_PREV_W] = w
        if distance > opt[OPT_SETTLE_D]:
            acc[i, ACC_UNSETTLED_D] = t + dt
        if abs(theta_e) > opt[OPT_SETTLE_H]:
            acc[i, ACC_UNSETTLED_H] = t + dt
        if k == n_steps:
            return
        # plant over one control period: z_dot = z_r_dot + u - f, z_r_dot = 0 within segments
        a1 = opt[OPT_G1] * u1 - f1
        a2 = opt[OPT_G2] * u2 - f2
        if freeze:
            for _ in range(n_sub):
                rho_c, phi_c, th, v, w = plant_rk4(rho_c, phi_c, th, v, w, a1, a2, h, True, rho_eps)
            x = rho_c * math.cos(phi_c)
            y = rho_c * math.sin(phi_c)
        elif held:
            v = v + dt * a1                 # robot and reference both inside rho_eps: posture held
            w = w + dt * a2
        else:
            for _ in range(n_sub):
                x, y, th, v, w = plant_rk4(x, y, th, v, w, a1, a2, h, False, rho_eps)
            rho_c = math.sqrt(x * x + y * y)
            if rho_c > 0.0:
                phi_c = phi_c + wrap(math.atan2(y, x) - phi_c)    # continuous polar angle
        if v_r != 0.0 or w_r != 0.0:
            xr, yr, thr = reference_step(xr, yr, thr, v_r, w_r, dt)
        rho_r = math.sqrt(xr * xr + yr * yr)
        if rho_r > 0.0:
            phir = phir + wrap(math.atan2(yr, xr) - phir)
        st[ST_X] = x; st[ST_Y] = y; st[ST_TH] = th; st[ST_V] = v; st[ST_W] = w
        st[ST_RHO] = rho_c; st[ST_PHI] = phi_c
        st[ST_XR] = xr; st[ST_YR] = yr; st[ST_THR] = thr; st[ST_PHIR] = phir
        if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(th)
                and math.isfinite(v) and math.isfinite(w)) or rho_c > bound \
                or abs(v) > bound or abs(w) > bound:
            st[ST_STATUS] = 1.0
            st[ST_DONE] = 1.0
            st[ST_TEND] = t + dt
            return


@njit(cache=True, parallel=True)
def run_block(k_start, k_stop, n_steps, rec_every, state, par, opt, seg_t, seg_v, seg_w, n_seg,
              dist, acc, rec, final):
    """Advance every run through control steps ``k_start .. k_stop`` (inclusive)."""
    for i in prange(state.shape[0]):
        _run_block(i, k_start, k_stop, n_steps, rec_every, state, par, opt, seg_t, seg_v,
                   seg_w, n_seg, dist, acc, rec, final)
