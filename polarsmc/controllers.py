"""The three sliding-mode controllers and Table I's supervisor, in plain NumPy matrix form.

* position controller for ``v_r >= 0``: surface (17), law (20);
* position controller for ``v_r < 0``: surface (32), law (33) (garbled in the printed text;
  reconstructed as (20) with ``M`` replaced by ``N`` throughout, including the bracketed
  ``d/dt`` term, which is what the derivation (23)-(26) gives for the surface (32));
* heading-direction controller: surface (34), law (35).

Each law returns the velocity-level input ``u`` of (22), ``z_dot = z_r_dot + u - f``; the
torque follows from (19) (:func:`polarsmc.dynamics.computed_torque`).  The compiled kernel
evaluates the same laws in scalar form; ``tests/test_kernel.py`` checks that they agree.
"""

from __future__ import annotations

import numpy as np

from .kinematics import M_dot, M_matrix, N_dot, N_matrix, polar_rates
from .reference import reference_accelerations, reference_rates
from .surfaces import surface, switch, switch_rate, tracking_errors

__all__ = ["MODES", "position_law", "heading_law", "select_mode", "determinant", "g_vector"]

#: Mode numbers used in results: Table I's three rows.
MODES = {0: "position (v_r >= 0)", 1: "position (v_r < 0)", 2: "heading", 3: "baseline"}


def _rates(q_c, z_c, q_r, z_r, rho_eps):
    rho_t = max(q_c[0], rho_eps)
    qc_dot = np.array(polar_rates(rho_t, q_c[1], q_c[2], z_c[0], z_c[1]), dtype=float)
    qr_dot = np.array(reference_rates(*q_r, *z_r), dtype=float)
    qr_ddot = np.array(reference_accelerations(*q_r, *z_r), dtype=float)
    return qc_dot, qr_dot, qr_ddot


def g_vector(q_c, e, kind="M", signum="sat", width=0.05):
    """The vector g with ``s = M(q_c)(e_dot + K e) + k0 |s_theta| g`` for the surface (17)
    (``kind="M"``; its second row negated for (32), ``kind="N"``):
    ``g = (cos(a) sgn(rho_e) - sin(a) sgn(phi_e), sin(a) sgn(rho_e) + cos(a) sgn(phi_e))``
    with ``a = phi_c - theta_c``.  Works on arrays of states as well as on one state."""
    c, s = np.cos(q_c[1] - q_c[2]), np.sin(q_c[1] - q_c[2])
    sr, sp = switch(e[0], signum, width), switch(e[1], signum, width)
    sign2 = 1.0 if kind == "M" else -1.0
    return np.array([c * sr - s * sp, sign2 * (s * sr + c * sp)])


def determinant(q_c, e, s_theta, gains, *, kind="M", signum="sat", width=0.05):
    """Determinant ``1 + k0 sgn(s_theta) g_2`` of the 2x2 system the ``exact`` reading solves.

    ``g_2 = sin(phi_c - theta_c) sgn(rho_e) + cos(phi_c - theta_c) sgn(phi_e)`` for (20)
    (its negative for (33)); since ``|g_2|`` reaches ``sqrt(2)`` and ``k0 > 1``, it can vanish.
    """
    return 1.0 + gains.k0 * np.sign(s_theta) * g_vector(q_c, e, kind, signum, width)[1]


def position_law(q_c, z_c, q_r, z_r, gains, *, kind="M", derivative="kinematic",
                 signum="sat", width=0.05, rho_eps=0.01):
    """Position-controller input: law (20) with surface (17) (``kind="M"``), or the
    reconstructed law (33) with surface (32) (``kind="N"``).

    Returns ``(u, s, det)``: the input, the surface and the determinant of the ``exact``
    reading (``1.0`` for ``derivative="kinematic"``).  With ``derivative="exact"`` the
    ``omega_c_dot`` inside ``d/dt |s_theta|`` is the unknown ``u2`` and the 2x2 system
    ``(I + k0 sgn(s_theta) g e_2^T) u = r`` is solved; the disturbance, being unknown, is left out.
    """
    q_c = np.asarray(q_c, float)
    q_r = np.asarray(q_r, float)
    qc_dot, qr_dot, qr_ddot = _rates(q_c, z_c, q_r, z_r, rho_eps)
    e = tracking_errors(q_c, q_r)
    e_dot = qc_dot - qr_dot
    K = np.array([gains.k1, gains.k2, gains.k3])
    Mc, Mc_dot = (M_matrix(*q_c), M_dot(q_c, qc_dot)) if kind == "M" else \
        (N_matrix(*q_c), N_dot(q_c, qc_dot))
    Mr, Mr_dot = (M_matrix(*q_r), M_dot(q_r, qr_dot)) if kind == "M" else \
        (N_matrix(*q_r), N_dot(q_r, qr_dot))
    s = surface(q_c, e, e_dot, gains, kind=kind, signum=signum, width=width)
    s_theta = e_dot[2] + gains.k3 * e[2]
    # d/dt [k0 |s_theta| g]: g and its rate along the kinematics
    g = g_vector(q_c, e, kind, signum, width)
    c, sn = np.cos(q_c[1] - q_c[2]), np.sin(q_c[1] - q_c[2])
    a_dot = qc_dot[1] - qc_dot[2]
    sr, sp = switch(e[0], signum, width), switch(e[1], signum, width)
    dsr, dsp = switch_rate(e[0], e_dot[0], signum, width), switch_rate(e[1], e_dot[1], signum, width)
    sign2 = 1.0 if kind == "M" else -1.0
    g_dot = np.array([
        a_dot * (-sn * sr - c * sp) + c * dsr - sn * dsp,
        sign2 * (a_dot * (c * sr - sn * sp) + sn * dsr + c * dsp),
    ])
    sgn_t = np.sign(s_theta)
    abs_rate_kin = sgn_t * gains.k3 * e_dot[2]          # sgn(s_theta) * k3 * theta_e_dot
    bracket_kin = gains.k0 * (abs_rate_kin * g + abs(s_theta) * g_dot)
    P = np.array([gains.p1, gains.p2])
    Q = np.array([gains.q1, gains.q2])
    # Mr_dot qr_dot + Mr qr_ddot = z_r_dot, zero for piecewise-constant (v_r, omega_r)
    r = (Mc_dot @ (qr_dot - K * e) + Mc @ (qr_ddot - K * e_dot)
         - (Mr_dot @ qr_dot + Mr @ qr_ddot) - bracket_kin
         - Q * s - P * switch(s, signum, width))
    if derivative == "kinematic":
        return r, s, 1.0
    # exact: the bracket also holds k0 sgn(s_theta) g * (omega_c_dot - omega_r_dot) = ... * u2
    A = np.eye(2) + gains.k0 * sgn_t * np.outer(g, [0.0, 1.0])
    det = float(np.linalg.det(A))
    return np.linalg.solve(A, r), s, det


def heading_law(q_c, z_c, q_r, z_r, gains, *, signum="sat", width=0.05, brake=False):
    """Heading-direction controller: surface (34), law (35).  Returns ``(u, s)``.

    ``brake=True``: ``u1 = -q1 (v_c - v_r) - p1 sat(v_c - v_r)`` instead of (35)'s ``u1 = 0``
    (see :class:`~polarsmc.params.Switching`).
    """
    e_theta = tracking_errors(q_c, q_r)[2]
    e_theta_dot = z_c[1] - z_r[1]
    s_theta = e_theta_dot + gains.k3_heading * e_theta
    u2 = (-gains.k3_heading * e_theta_dot - gains.q2 * s_theta
          - gains.p2 * switch(s_theta, signum, width))
    u1 = 0.0
    if brake:
        s_v = z_c[0] - z_r[0]
        u1 = -gains.q1 * s_v - gains.p1 * switch(s_v, signum, width)
    return np.array([u1, u2]), np.array([0.0, s_theta])


def select_mode(mode, distance, v_c, v_r, switching):
    """Table I with the hysteresis of :class:`~polarsmc.params.Switching`.

    ``mode`` is the current mode (0, 1: position controllers; 2: heading), ``distance`` the
    planar distance to the reference.  Returns the next mode.

    Examples
    --------
    >>> from polarsmc.params import Switching
    >>> sw = Switching()
    >>> select_mode(0, 0.01, 0.0, 0.0, sw), select_mode(2, 0.2, 0.0, 0.0, sw)
    (2, 2)
    >>> select_mode(2, 0.5, 0.0, 0.0, sw), select_mode(0, 1.0, 0.0, -1.0, sw)
    (0, 1)
    """
    position = 1 if (v_r < 0.0 and switching.n_surface) else 0
    still = abs(v_r) <= switching.still_speed
    if mode == 2:
        return 2 if (still and distance <= switching.exit_distance) else position
    if still and distance < switching.enter_distance and abs(v_c) < switching.enter_speed:
        return 2
    return position
