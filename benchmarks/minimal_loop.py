"""A minimal numba program for the six closed loops of Table II: the floor that
`polarsmc run --scenario all --json` is measured against (benchmarks/cli_floor.py).

It does what the command does with nothing around it: the paper's law (20)/(33) with
surface (17)/(32) (saturation of width 0.05, the kinematic reading of d|s_theta|/dt),
Table I's supervisor with the heading law (35) and its brake, Section IV's Gaussian
disturbance (variance 0.5, one draw per control period), the zero-order hold at
dt = 1 ms with one RK4 step per period on the Cartesian kinematics (10), 30 s, the six
runs in parallel, one compiled kernel cached on disk; it prints one JSON object per
run.  It imports numpy and numba only, and shares no code with the package, so its
numbers agree with the package's only to the accuracy the tests of the loop ask for
(its draws are not the package's); its work per step is the same.
"""

from __future__ import annotations

import json
import math
import sys

import numpy as np
from numba import njit, prange

PI = math.pi
#: Table II: v_r, omega_r, reference (rho, phi, theta), robot (rho, phi, theta).
TABLE = np.array([
    [5.0, 0.0, 1.0, PI / 4, PI / 4, 27.3, 2.38, -0.38],
    [0.0, 0.0, 20.0, 0.0, PI / 2, 37.3, 2.38, -0.38],
    [5.0, -0.1, 1.0, PI / 4, PI / 2, 7.3, 2.38, -0.38],
    [-12.0, 0.8, 35.0, PI / 4, -PI / 4, 37.3, 2.38, -0.38],
    [5.0, 0.0, 30.0, PI / 4, PI / 4, 17.3, 2.38, -0.38],
    [4.0, 0.0, 25.0, PI / 2, 0.0, 0.0, 0.0, 0.0]])
K0, K1, K2, K3, K3H, Q1, Q2, P1, P2 = 1.1, 2.0, 2.0, 0.002, 2.0, 10.0, 10.0, 1.0, 1.0
WIDTH, RHO_EPS, ENTER_D, EXIT_D, ENTER_V = 0.05, 0.01, 0.05, 0.25, 0.02
DT, STEPS = 1e-3, 30_000


@njit(cache=True)
def wrap(a):
    return np.pi - np.mod(np.pi - a, 2.0 * np.pi)


@njit(cache=True)
def sat(x):
    return min(1.0, max(-1.0, x / WIDTH))


@njit(cache=True)
def sat_rate(x, x_dot):
    return 0.0 if abs(x) >= WIDTH else x_dot / WIDTH


@njit(cache=True)
def position_law(rho, phi, theta, v, omega, rho_r, phi_r, theta_r, v_r, omega_r, sg):
    """(20) with (17) (sg = 1) or (33) with (32) (sg = -1); returns (u1, u2)."""
    alpha = phi - theta
    c, s = math.cos(alpha), math.sin(alpha)
    rho_d = max(rho, RHO_EPS)
    rho_dot, phi_dot = v * c, -v * s / rho_d
    alpha_dot = phi_dot - omega
    a_r = phi_r - theta_r
    c_r, s_r = math.cos(a_r), math.sin(a_r)
    rho_r_dot, phi_r_dot = v_r * c_r, -v_r * s_r / rho_r
    a_r_dot = phi_r_dot - omega_r
    rho_r_dd = -v_r * s_r * a_r_dot
    phi_r_dd = -v_r * (c_r * a_r_dot * rho_r - s_r * rho_r_dot) / (rho_r * rho_r)
    rho_e, phi_e, theta_e = rho - rho_r, wrap(phi - phi_r), wrap(theta - theta_r)
    rho_e_dot, phi_e_dot, theta_e_dot = rho_dot - rho_r_dot, phi_dot - phi_r_dot, \
        omega - omega_r
    s_theta = theta_e_dot + K3 * theta_e
    abs_st, sgn_st = abs(s_theta), (s_theta > 0.0) - (s_theta < 0.0) + 0.0
    sig_rho, sig_phi = sat(rho_e), sat(phi_e)
    a = rho_e_dot + K1 * rho_e + K0 * sig_rho * abs_st
    b = rho * (phi_e_dot + K2 * phi_e) + K0 * sig_phi * abs_st
    s1 = c * a - s * b
    s2 = sg * (s * a + c * b) + s_theta
    g1, g2 = c * sig_rho - s * sig_phi, sg * (s * sig_rho + c * sig_phi)
    d_rho, d_phi = sat_rate(rho_e, rho_e_dot), sat_rate(phi_e, phi_e_dot)
    g1_dot = alpha_dot * (-s * sig_rho - c * sig_phi) + c * d_rho - s * d_phi
    g2_dot = sg * (alpha_dot * (c * sig_rho - s * sig_phi) + s * d_rho + c * d_phi)
    abs_st_dot = sgn_st * K3 * theta_e_dot
    w1, w2 = rho_r_dot - K1 * rho_e, phi_r_dot - K2 * phi_e
    y1, y2, y3 = rho_r_dd - K1 * rho_e_dot, phi_r_dd - K2 * phi_e_dot, -K3 * theta_e_dot
    r1 = (-s * alpha_dot * w1 + (-rho_dot * s - rho * c * alpha_dot) * w2 + c * y1
          - rho * s * y2)
    r2 = (sg * c * alpha_dot * w1 + sg * (rho_dot * c - rho * s * alpha_dot) * w2
          + sg * (s * y1 + rho * c * y2) + y3)
    u1 = r1 - K0 * (abs_st_dot * g1 + abs_st * g1_dot) - Q1 * s1 - P1 * sat(s1)
    u2 = r2 - K0 * (abs_st_dot * g2 + abs_st * g2_dot) - Q2 * s2 - P2 * sat(s2)
    return u1, u2


@njit(cache=True)
def rates(y, v, omega, a1, a2, t, k, i):
    vt = v + a1 * t
    k[i, 0], k[i, 1], k[i, 2] = vt * math.cos(y[2]), vt * math.sin(y[2]), omega + a2 * t


@njit(cache=True)
def rk4(y, v, omega, a1, a2, k, ys):
    h = DT
    rates(y, v, omega, a1, a2, 0.0, k, 0)
    for i, (cf, tf) in enumerate(((0.5, 0.5), (0.5, 0.5), (1.0, 1.0))):
        for m in range(3):
            ys[m] = y[m] + cf * h * k[i, m]
        rates(ys, v, omega, a1, a2, tf * h, k, i + 1)
    for m in range(3):
        y[m] += h / 6.0 * (k[0, m] + 2.0 * k[1, m] + 2.0 * k[2, m] + k[3, m])


@njit(cache=True, parallel=True)
def run(table, dist, out):
    """The six loops, one per thread; out[i] = final (distance, |theta_e|, v, omega)."""
    for i in prange(table.shape[0]):
        v_r, omega_r = table[i, 0], table[i, 1]
        x_r = table[i, 2] * math.cos(table[i, 3])
        y_r = table[i, 2] * math.sin(table[i, 3])
        theta_r = table[i, 4]
        y = np.array([table[i, 5] * math.cos(table[i, 6]),
                      table[i, 5] * math.sin(table[i, 6]), table[i, 7]])
        k, ys = np.empty((4, 3)), np.empty(3)
        v = omega = 0.0
        heading = False
        frozen = False
        phi, phi_r = table[i, 6], table[i, 3]
        distance = 0.0
        for n in range(STEPS + 1):
            rho = math.sqrt(y[0] * y[0] + y[1] * y[1])
            if rho > 0.0:
                phi = phi + wrap(math.atan2(y[1], y[0]) - phi)
            rho_r = math.sqrt(x_r * x_r + y_r * y_r)
            frozen = frozen or rho_r < RHO_EPS
            vr, wr = (0.0, 0.0) if frozen else (v_r, omega_r)
            if rho_r > 0.0:
                phi_r = phi_r + wrap(math.atan2(y_r, x_r) - phi_r)
            distance = math.sqrt((y[0] - x_r) ** 2 + (y[1] - y_r) ** 2)
            still = abs(vr) <= 1e-9
            heading = still and (distance <= EXIT_D if heading else
                                 distance < ENTER_D and abs(v) < ENTER_V)
            if n == STEPS:
                break
            if heading:
                u1 = -Q1 * (v - vr) - P1 * sat(v - vr)
                th_e, th_e_dot = wrap(y[2] - theta_r), omega - wr
                s_th = th_e_dot + K3H * th_e
                u2 = -K3H * th_e_dot - Q2 * s_th - P2 * sat(s_th)
            else:
                u1, u2 = position_law(rho, phi, y[2], v, omega, max(rho_r, RHO_EPS), phi_r,
                                      theta_r, vr, wr, -1.0 if vr < 0.0 else 1.0)
            a1, a2 = u1 - dist[i, n, 0], u2 - dist[i, n, 1]
            rk4(y, v, omega, a1, a2, k, ys)
            v, omega = v + DT * a1, omega + DT * a2
            if vr != 0.0 or wr != 0.0:
                mid = theta_r + 0.5 * wr * DT
                x_r, y_r = x_r + vr * DT * math.cos(mid), y_r + vr * DT * math.sin(mid)
                theta_r = theta_r + wr * DT
        out[i, 0], out[i, 1] = distance, abs(wrap(y[2] - theta_r))
        out[i, 2], out[i, 3] = v, omega


def main() -> int:
    dist = np.stack([np.random.default_rng(i).normal(0.0, math.sqrt(0.5), (STEPS, 2))
                     for i in range(len(TABLE))])
    out = np.empty((len(TABLE), 4))
    run(TABLE, dist, out)
    for i, (d, h, v, w) in enumerate(out):
        print(json.dumps({"scenario": i + 1, "position_error": d, "heading_error": h,
                          "final_v": v, "final_omega": w}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
