"""The three sliding-mode controllers and Table I's supervisor, compiled.

* position controller for ``v_r >= 0``: surface (17), law (20);
* position controller for ``v_r < 0``: surface (32), law (33) (garbled in the printed text;
  reconstructed as (20) with ``M`` replaced by ``N`` throughout, including the bracketed
  ``d/dt`` term, which is what the derivation (23)-(26) gives for the surface (32));
* heading-direction controller: surface (34), law (35);
* the supervisor of Table I, :func:`next_mode`.

Each law returns the velocity-level input ``u`` of (22), ``z_dot = z_r_dot + u - f``; the
torque follows from (19) (:func:`polarsmc.model.dynamics.computed_torque`).  These are the only
definitions the simulator uses; the matrix form of the position law is kept apart as a test
oracle (:mod:`polarsmc.oracles.matrix_form`), and a sympy derivation checks both
(``tests/test_symbolic.py``).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..base.enums import Derivative, Mode
from ..model.kinematics import polar_rates, wrap_angle
from ..model.reference import reference_accelerations, reference_rates
from .surfaces import abs_smooth, heading_surface, position_surface, sgn, switch, \
    switch_rate, tracking_errors

__all__ = ["MODES", "row_sign", "g_vector", "g_of_errors", "g_rate", "determinant",
           "amplification_matrix", "position_control",
           "position_law", "heading_control", "next_mode", "worst_disturbance"]

#: Mode numbers used in results: Table I's three rows and the baseline.
MODES = {int(m): m.label for m in Mode}


@njit(cache=True)
def row_sign(mode):
    """1 for the surface (17) (``Mode.POSITION``), -1 for (32) (``Mode.REVERSE``)."""
    return -1.0 if mode == Mode.REVERSE else 1.0


@njit(cache=True)
def g_vector(alpha_c, sig_rho, sig_phi, sign2):
    """The vector g with ``s = M(q_c)(e_dot + K e) + k0 |s_theta| g`` of (17) (``sign2 = 1``),
    or of (32) (``sign2 = -1``, second row negated).

    ``g = (cos a sgn(rho_e) - sin a sgn(phi_e), sin a sgn(rho_e) + cos a sgn(phi_e))`` with
    ``a = phi_c - theta_c``, the signs replaced by :func:`~polarsmc.laws.surfaces.switch` values.

    Parameters
    ----------
    alpha_c : float
        ``phi_c - theta_c``.
    sig_rho, sig_phi : float
        ``switch(rho_e)`` and ``switch(phi_e)``.
    sign2 : float
        :func:`row_sign` of the mode.

    Returns
    -------
    tuple of float
        ``(g1, g2)``.
    """
    c = np.cos(alpha_c)
    s = np.sin(alpha_c)
    g1 = c * sig_rho - s * sig_phi
    g2 = sign2 * (s * sig_rho + c * sig_phi)
    return g1, g2


@njit(cache=True)
def g_of_errors(alpha_c, rho_e, phi_e, signum, width, mode):
    """:func:`g_vector` of the surface of ``mode`` from the position errors: the switches
    ``switch(rho_e)``, ``switch(phi_e)`` and the :func:`row_sign` of ``mode`` (any mode but
    ``Mode.REVERSE`` gives the surface (17)'s sign).

    Parameters
    ----------
    alpha_c : float
        ``phi_c - theta_c``.
    rho_e, phi_e : float
        The position errors of (13).
    signum : int
        :class:`~polarsmc.base.enums.Signum`.
    width : float
        Width of the saturation.
    mode : int
        :class:`~polarsmc.base.enums.Mode`.

    Returns
    -------
    tuple of float
        ``(g1, g2)``.

    Examples
    --------
    >>> g_of_errors(0.0, 1.0, -1.0, 1, 0.05, 1)
    (1.0, 1.0)
    """
    return g_vector(alpha_c, switch(rho_e, signum, width), switch(phi_e, signum, width),
                    row_sign(mode))


@njit(cache=True)
def g_rate(alpha_c, alpha_c_dot, sig_rho, sig_phi, dsig_rho, dsig_phi, sign2):
    """Rate of :func:`g_vector` along the kinematics; returns ``(g1_dot, g2_dot)``."""
    c = np.cos(alpha_c)
    s = np.sin(alpha_c)
    g1_dot = alpha_c_dot * (-s * sig_rho - c * sig_phi) + c * dsig_rho - s * dsig_phi
    g2_dot = sign2 * (alpha_c_dot * (c * sig_rho - s * sig_phi) + s * dsig_rho
                      + c * dsig_phi)
    return g1_dot, g2_dot


@njit(cache=True)
def determinant(k0, s_theta, g2, w_theta=0.0):
    """``D = 1 + k0 sgn(s_theta) g2``, determinant of ``I + k0 sgn(s_theta) g e_2^T``.

    The exact reading of (20)/(33) solves that 2x2 system for ``u``; since ``|g2|`` reaches
    ``sqrt(2)`` and ``k0 > 1``, ``D`` can vanish.  With ``w_theta > 0`` (the smoothed
    ``|s_theta|``, :func:`~polarsmc.laws.surfaces.abs_smooth`), ``sgn(s_theta)`` is ``h'(s_theta)``.

    Parameters
    ----------
    k0 : float
        The weight of ``|s_theta|`` in the surface.
    s_theta : float
        The third sliding variable.
    g2 : float
        Second component of :func:`g_vector`.
    w_theta : float
        Width of the smoothed ``|s_theta|``; 0 for the paper's.

    Returns
    -------
    float

    Examples
    --------
    >>> round(determinant(1.1, -1.0, 2 ** 0.5), 6)
    -0.555635
    """
    return 1.0 + k0 * abs_smooth(s_theta, w_theta)[1] * g2


def amplification_matrix(k0, s_theta, g1, g2, w_theta=0.0) -> np.ndarray:
    """``A = I + k0 sgn(s_theta) g e_2^T``, the factor of ``u`` (and of ``f``) in ``ds/dt``
    of the surfaces (17)/(32); ``A[1, 1]`` is :func:`determinant`'s ``D`` and ``det A = D``.

    With ``w_theta > 0`` ``sgn(s_theta)`` is ``h'(s_theta)``
    (:func:`~polarsmc.laws.surfaces.abs_smooth`).

    Parameters
    ----------
    k0 : float
        The weight of ``|s_theta|`` in the surface.
    s_theta : float
        The third sliding variable.
    g1, g2 : float
        :func:`g_vector`.
    w_theta : float
        Width of the smoothed ``|s_theta|``; 0 for the paper's.

    Returns
    -------
    ndarray
        Shape ``(2, 2)``.

    Examples
    --------
    >>> amplification_matrix(0.5, -1.0, 1.0, 0.5)
    array([[ 1.  , -0.5 ],
           [ 0.  ,  0.75]])
    """
    A = np.eye(2)
    A[:, 1] += k0 * abs_smooth(s_theta, w_theta)[1] * np.array([g1, g2])
    return A


@njit(cache=True)
def position_control(rho_c, phi_c, theta_c, v_c, omega_c, rho_r, phi_r, theta_r, v_r,
                     omega_r, gains, opt, mode):
    """Law (20) with surface (17) (``Mode.POSITION``) or law (33) with (32) (``Mode.REVERSE``).

    :func:`position_law` with no previous sample (the backward reading then takes the
    kinematic value).

    Parameters
    ----------
    rho_c, phi_c, theta_c, v_c, omega_c : float
        Robot posture and velocities.
    rho_r, phi_r, theta_r, v_r, omega_r : float
        Reference posture (``rho_r > 0``) and velocities.
    gains : LawGains
        Controller gains.
    opt : KernelOptions
        Uses ``signum``, ``width``, ``rho_eps``, ``derivative`` and ``dt``.
    mode : int
        :class:`~polarsmc.base.enums.Mode`: ``POSITION`` or ``REVERSE``.

    Returns
    -------
    tuple of float
        ``(u1, u2, s1, s2, s_theta, det)``, as :func:`position_law`.
    """
    return position_law(rho_c, phi_c, theta_c, v_c, omega_c, rho_r, phi_r, theta_r, v_r,
                        omega_r, gains, opt, mode, np.nan)


@njit(cache=True)
def position_law(rho_c, phi_c, theta_c, v_c, omega_c, rho_r, phi_r, theta_r, v_r,
                 omega_r, gains, opt, mode, abs_st_prev):
    """Law (20) with surface (17) or law (33) with (32), given the previous sample.

    Parameters
    ----------
    rho_c, phi_c, theta_c, v_c, omega_c : float
        Robot posture and velocities.
    rho_r, phi_r, theta_r, v_r, omega_r : float
        Reference posture (``rho_r > 0``) and velocities.
    gains : LawGains
        Controller gains.
    opt : KernelOptions
        Uses ``signum``, ``width``, ``rho_eps`` and ``derivative``.
    mode : int
        :class:`~polarsmc.base.enums.Mode`: ``POSITION`` or ``REVERSE``.
    abs_st_prev : float
        ``|s_theta|`` (or its smoothing, ``gains.w_theta > 0``) one control period ago, for ``Derivative.BACKWARD``; NaN if there is
        none (the kinematic value is used then).

    Returns
    -------
    tuple of float
        ``(u1, u2, s1, s2, s_theta, det)``; ``det`` is the exact reading's determinant
        (1.0 in the other readings, which do not solve a system).
    """
    k0 = gains.k0
    k1 = gains.k1
    k2 = gains.k2
    k3 = gains.k3
    signum = opt.signum
    width = opt.width
    sg = row_sign(mode)

    # robot rates (11), with rho replaced by max(rho, rho_eps) where it divides
    alpha_c = phi_c - theta_c
    c = np.cos(alpha_c)
    s = np.sin(alpha_c)
    rho_c_dot, phi_c_dot, theta_c_dot = polar_rates(max(rho_c, opt.rho_eps), phi_c,
                                                    theta_c, v_c, omega_c)
    alpha_c_dot = phi_c_dot - theta_c_dot

    # reference rates (12) and accelerations
    rho_r_dot, phi_r_dot, theta_r_dot = reference_rates(rho_r, phi_r, theta_r, v_r, omega_r)
    rho_r_ddot, phi_r_ddot, theta_r_ddot = reference_accelerations(rho_r, phi_r, theta_r,
                                                                   v_r, omega_r)

    # tracking errors (13) and their rates
    rho_e, phi_e, theta_e = tracking_errors(rho_c, phi_c, theta_c, rho_r, phi_r, theta_r)
    rho_e_dot = rho_c_dot - rho_r_dot
    phi_e_dot = phi_c_dot - phi_r_dot
    theta_e_dot = theta_c_dot - theta_r_dot

    # surface (17) / (32)
    s1, s2, s_theta = position_surface(rho_c, alpha_c, rho_e, phi_e, theta_e, rho_e_dot,
                                       phi_e_dot, theta_e_dot, gains, signum, width, sg)
    # |s_theta| and sgn(s_theta), or h and h' of the smoothed surface: one formula
    abs_st, sgn_st = abs_smooth(s_theta, gains.w_theta)

    # d/dt [k0 |s_theta| g] along the kinematics
    sig_rho = switch(rho_e, signum, width)
    sig_phi = switch(phi_e, signum, width)
    g1, g2 = g_vector(alpha_c, sig_rho, sig_phi, sg)
    dsig_rho = switch_rate(rho_e, rho_e_dot, signum, width)
    dsig_phi = switch_rate(phi_e, phi_e_dot, signum, width)
    g1_dot, g2_dot = g_rate(alpha_c, alpha_c_dot, sig_rho, sig_phi, dsig_rho, dsig_phi, sg)
    abs_st_dot_kin = sgn_st * k3 * theta_e_dot   # d|s_theta|/dt without omega_e_dot
    if opt.derivative == Derivative.BACKWARD and abs_st_prev >= 0.0:
        abs_st_dot_kin = (abs_st - abs_st_prev) / opt.dt   # from the previous sample
    bracket1 = k0 * (abs_st_dot_kin * g1 + abs_st * g1_dot)
    bracket2 = k0 * (abs_st_dot_kin * g2 + abs_st * g2_dot)

    # Mdot_c (qr_dot - K e) + M_c (qr_ddot - K e_dot); the M_r terms sum to z_r_dot = 0;
    # the theta column of Mdot_c is zero, that of M_c is (0, 1)
    w1 = rho_r_dot - k1 * rho_e
    w2 = phi_r_dot - k2 * phi_e
    y1 = rho_r_ddot - k1 * rho_e_dot
    y2 = phi_r_ddot - k2 * phi_e_dot
    y3 = theta_r_ddot - k3 * theta_e_dot
    m11_dot = -s * alpha_c_dot
    m12_dot = -rho_c_dot * s - rho_c * c * alpha_c_dot
    m21_dot = sg * c * alpha_c_dot
    m22_dot = sg * (rho_c_dot * c - rho_c * s * alpha_c_dot)
    r1 = m11_dot * w1 + m12_dot * w2 + c * y1 - rho_c * s * y2
    r2 = m21_dot * w1 + m22_dot * w2 + sg * (s * y1 + rho_c * c * y2) + y3
    r1 = r1 - bracket1 - gains.q1 * s1 - gains.p1 * switch(s1, signum, width)
    r2 = r2 - bracket2 - gains.q2 * s2 - gains.p2 * switch(s2, signum, width)

    if opt.derivative != Derivative.EXACT:
        return r1, r2, s1, s2, s_theta, 1.0
    # exact reading: the bracket also holds k0 sgn(s_theta) g (omega_c_dot - omega_r_dot),
    # that is k0 sgn(s_theta) g u2: solve (I + k0 sgn(s_theta) g e_2^T) u = r
    det = determinant(k0, s_theta, g2, gains.w_theta)
    u2 = r2 / det
    u1 = r1 - k0 * sgn_st * g1 * u2
    return u1, u2, s1, s2, s_theta, det


@njit(cache=True)
def worst_disturbance(mode, s1, s2, s_theta, alpha_c, rho_e, phi_e, v_c, v_r, k0, bound,
                      opt, w_theta=0.0):
    """The disturbance of Assumption 1's box ``|f_i| <= bound`` that makes ``d/dt |s|^2/2``
    largest, (22) with (17)/(32)/(34): ``f = -bound sgn(A^T s)``.

    ``f`` enters the derivative of the sliding variable as ``-A f``; for the position
    surfaces ``A = I + k0 sgn(s_theta) g e_2^T`` (:func:`amplification_matrix`), whose
    transpose gives ``A^T s = (s1, s2 + k0 sgn(s_theta) g^T s)``; in the heading mode
    ``s = (v_c - v_r, s_theta)`` and ``A = I``.

    Parameters
    ----------
    mode : int
        :class:`~polarsmc.base.enums.Mode` of the law in force.
    s1, s2, s_theta : float
        The sliding variables at this instant.
    alpha_c, rho_e, phi_e : float
        ``phi_c - theta_c`` and the position errors (for ``g``).
    v_c, v_r : float
        Robot and reference speeds (m/s).
    k0, bound : float
        The gain ``k0`` and the bound ``f_m``.
    opt : KernelOptions
        Uses ``signum`` and ``width`` (for ``g``'s switches).
    w_theta : float
        Width of the smoothed ``|s_theta|`` (``sgn(s_theta)`` in ``A`` becomes ``h'``,
        :func:`~polarsmc.laws.surfaces.abs_smooth`); 0 for the paper's surface.

    Returns
    -------
    tuple of float
        ``(f1, f2)``.

    Examples
    --------
    >>> from polarsmc.sim.packing import kernel_options
    >>> worst_disturbance(2, 0.0, 0.0, -0.3, 0.0, 0.0, 0.0, 1.0, 0.0, 1.1, 0.5,
    ...                   kernel_options())
    (-0.5, 0.5)
    """
    if mode == Mode.HEADING:
        return -bound * sgn(v_c - v_r), -bound * sgn(s_theta)
    if mode == Mode.BASELINE:
        return 0.0, 0.0
    g1, g2 = g_of_errors(alpha_c, rho_e, phi_e, opt.signum, opt.width, mode)
    a2 = s2 + k0 * abs_smooth(s_theta, w_theta)[1] * (g1 * s1 + g2 * s2)
    return -bound * sgn(s1), -bound * sgn(a2)


@njit(cache=True)
def heading_control(theta_c, v_c, omega_c, theta_r, v_r, omega_r, gains, opt):
    """Law (35) with surface (34).

    ``u1 = 0`` as in (35), or, with ``opt.brake``, ``-q1 (v_c - v_r) - p1 sat(v_c - v_r)``,
    the same sliding law applied to ``s_v = v_c - v_r``.

    Parameters
    ----------
    theta_c, v_c, omega_c : float
        Robot heading and velocities.
    theta_r, v_r, omega_r : float
        Reference heading and velocities.
    gains : LawGains
        Uses ``k3_heading, q1, q2, p1, p2``.
    opt : KernelOptions
        Uses ``brake``, ``signum`` and ``width``.

    Returns
    -------
    tuple of float
        ``(u1, u2, s_theta)``.
    """
    k3h = gains.k3_heading
    u1 = 0.0
    if opt.brake:
        s_v = v_c - v_r
        u1 = -gains.q1 * s_v - gains.p1 * switch(s_v, opt.signum, opt.width)
    theta_e = wrap_angle(theta_c - theta_r)        # third error of (13)
    theta_e_dot = omega_c - omega_r
    s_theta = heading_surface(theta_e, theta_e_dot, k3h)
    u2 = (-k3h * theta_e_dot - gains.q2 * s_theta
          - gains.p2 * switch(s_theta, opt.signum, opt.width))
    return u1, u2, s_theta


@njit(cache=True)
def next_mode(mode, distance, v_c, v_r, opt):
    """Table I with hysteresis: the supervisor's next mode.

    The heading mode is entered when the reference is still (``|v_r| <= still_speed``), the
    robot within ``enter_distance`` of it and slower than ``enter_speed``; it is left when
    the reference moves or the distance exceeds ``exit_distance``.  The position mode is
    ``REVERSE`` (the N-surface) for ``v_r < 0`` when ``opt.n_surface``.

    Parameters
    ----------
    mode : int
        Current :class:`~polarsmc.base.enums.Mode`.
    distance : float
        Planar distance from robot to reference (m).
    v_c, v_r : float
        Robot and reference speeds (m/s).
    opt : KernelOptions
        Uses the supervisor thresholds and ``n_surface``.

    Returns
    -------
    int
        The next mode.
    """
    position = Mode.REVERSE.value if (v_r < 0.0 and opt.n_surface) else Mode.POSITION.value
    still = abs(v_r) <= opt.still_speed
    if mode == Mode.HEADING:
        if still and distance <= opt.exit_distance:
            return Mode.HEADING.value
        return position
    if still and distance < opt.enter_distance and abs(v_c) < opt.enter_speed:
        return Mode.HEADING.value
    return position
