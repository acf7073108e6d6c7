"""A sliding surface on the velocity error, over kinematic laws with Lyapunov proofs.

The robot's velocities ``z = (v, omega)`` obey the velocity-level plant (22),
``z_dot = u - f`` within a reference segment (the computed torque (19) has cancelled
the dynamics).  A kinematic law gives the velocities the robot should have,
``z_d(q, q_r, z_r)`` (:func:`desired_velocities`), and the sliding variable is the
velocity error

    s = z - z_d,        u = z_d_dot - Q s - P sat(s / w)        (or sgn(s)),

with ``z_d_dot`` differentiated exactly along the kinematics (10) and (12)
(:func:`desired_rates`).  ``z_d`` depends on the postures and the reference, not on
``z``, so ``u`` enters ``s_dot`` with the factor ``A = I``: no implicit term and no
determinant, and ``s_dot = -Q s - P sat(s / w) - f`` exactly; ``P > f_m`` (which
:class:`~polarsmc.sim.params.Gains` already requires, ``p_i > fm_i``) is the reaching
condition under Assumption 1.  This is the backstepping route of :cite:t:`fierro1997`,
with a sliding-mode velocity loop.

The kinematic laws (:func:`desired_velocities`), picked by the column of Table I, whether
the reference is still (``|v_r| <= Switching.still_speed``; the supervisor's own test):

* a moving reference: Kanayama et al.'s tracking law :cite:p:`kanayama1990` with the
  heading term's gain ``kth v_r`` replaced by ``kth |v_r|``
  (:func:`kanayama_velocities`),
  ``v_d = v_r cos e_theta + kx e_x``,
  ``omega_d = omega_r + ky v_r e_y + kth |v_r| sin e_theta``; with Kanayama's
  ``V = (e_x^2 + e_y^2) / 2 + (1 - cos e_theta) / ky`` it gives
  ``V_dot = -kx e_x^2 - (kth / ky) |v_r| sin^2 e_theta`` for either sign of ``v_r``
  (Kanayama's own form has ``v_r`` there, and ``V`` grows for ``v_r < 0``).  The
  device, a heading gain that is a positive function of the reference's speed, is the
  one of the tracking laws of :cite:t:`canudas1993` (their ``k_3(v_r, omega_r) > 0``);
  the sympy derivation is :mod:`polarsmc.oracles.velocity_proof`;
* a still reference: Aicardi et al.'s posture law :cite:p:`aicardi1995`
  (:func:`polarsmc.laws.aicardi.aicardi_law`), with
  ``V = (e^2 + alpha^2 + h theta^2) / 2``, ``V_dot = -gamma cos^2(alpha) e^2 - k alpha^2``.

Table I's supervisor (:func:`polarsmc.laws.sliding.next_mode`) switches where it
switches the paper's law: in its heading row (the reference still, the robot within
``enter_distance`` of it and slow) the paper turns the robot to the reference's heading,
and so does this law, with Kanayama et al.'s law at ``v_r = omega_r = 0`` and the
heading gain ``k3_heading`` of :class:`~polarsmc.sim.params.Gains`:
``v_d = kx e_x``, ``omega_d = k3_heading sin e_theta``, for which the same ``V`` (any
``ky > 0``) has ``V_dot = -kx e_x^2 - (k3_heading / ky) sin^2 e_theta`` (the lateral
error is held, not corrected, as in the paper's heading mode).  Aicardi et al.'s law
alone, near the goal, turns the robot about under a disturbance: its rates divide by
the distance, and the direction of a goal a fraction of a millimetre away is what the
disturbance sets.  Where those rates divide by ``e``, they divide by
``max(e, rho_eps)``, as the paper's law divides by ``max(rho, rho_eps)``, so that
``z_d_dot`` is exact for ``e >= rho_eps`` (1 cm by default).
"""

from __future__ import annotations

import math
from typing import NamedTuple

from numba import njit

from ..base.enums import Mode
from .aicardi import aicardi_errors, aicardi_law, sinc
from .kanayama import robot_frame_errors
from .surfaces import sgn, switch

__all__ = ["VelocityLaw", "pack", "unpack", "kanayama_velocities", "kanayama_error_rates",
           "kanayama_rates", "sinc_rate", "aicardi_rates", "aicardi_velocity_rates",
           "heading_gain", "desired_velocities", "desired_rates", "still", "control",
           "worst_disturbance"]


class VelocityLaw(NamedTuple):
    """The gains as the compiled law reads them (:func:`unpack`)."""

    kx: float
    ky: float
    kth: float
    gamma: float
    k: float
    h: float


def pack(gains) -> tuple:
    """The gains record (:class:`~polarsmc.sim.params.Velocity`) as the floats of
    ``KernelOptions.law``, in :class:`VelocityLaw`'s order.

    Parameters
    ----------
    gains : Velocity
        The record.

    Returns
    -------
    tuple of float
    """
    return (gains.kx, gains.ky, gains.kth, gains.gamma, gains.k, gains.h)


@njit(cache=True, inline="always")
def unpack(law):
    """``KernelOptions.law`` as a :class:`VelocityLaw`."""
    return VelocityLaw(law[0], law[1], law[2], law[3], law[4], law[5])


@njit(cache=True)
def kanayama_velocities(e_x, e_y, e_theta, v_r, omega_r, kx, ky, k_turn):
    """Kanayama et al.'s tracking law with a heading gain ``k_turn >= 0`` of its own.

    ``v_d = v_r cos e_theta + kx e_x``,
    ``omega_d = omega_r + ky v_r e_y + k_turn sin e_theta``; the tracking law has
    ``k_turn = kth |v_r|`` (Kanayama's own has ``kth v_r``), Table I's heading row
    ``k_turn = k3_heading`` with ``v_r = omega_r = 0`` (:func:`heading_gain`).

    Parameters
    ----------
    e_x, e_y, e_theta : float
        Errors in the robot's frame
        (:func:`~polarsmc.laws.kanayama.robot_frame_errors`).
    v_r, omega_r : float
        Reference velocities.
    kx, ky, k_turn : float
        Gains.

    Returns
    -------
    tuple of float
        ``(v_d, omega_d)``.

    Examples
    --------
    >>> kanayama_velocities(1.0, 0.0, 0.0, -2.0, 0.5, 1.0, 1.0, 4.0)
    (-1.0, 0.5)
    """
    v_d = v_r * math.cos(e_theta) + kx * e_x
    omega_d = omega_r + ky * v_r * e_y + k_turn * math.sin(e_theta)
    return v_d, omega_d


@njit(cache=True)
def kanayama_error_rates(e_x, e_y, e_theta, v, omega, v_r, omega_r):
    """Rates of the robot-frame errors along the kinematics (10) and (12).

    ``e_x_dot = omega e_y - v + v_r cos e_theta``,
    ``e_y_dot = -omega e_x + v_r sin e_theta``, ``e_theta_dot = omega_r - omega``.

    Parameters
    ----------
    e_x, e_y, e_theta : float
        Errors in the robot's frame.
    v, omega : float
        Robot velocities.
    v_r, omega_r : float
        Reference velocities.

    Returns
    -------
    tuple of float
        ``(e_x_dot, e_y_dot, e_theta_dot)``.

    Examples
    --------
    >>> kanayama_error_rates(0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0)
    (0.0, 0.0, 0.0)
    """
    e_x_dot = omega * e_y - v + v_r * math.cos(e_theta)
    e_y_dot = -omega * e_x + v_r * math.sin(e_theta)
    e_theta_dot = omega_r - omega
    return e_x_dot, e_y_dot, e_theta_dot


@njit(cache=True)
def kanayama_rates(e_x, e_y, e_theta, v, omega, v_r, omega_r, kx, ky, k_turn):
    """``z_d_dot`` of :func:`kanayama_velocities` along the kinematics, the reference's
    velocities constant (within a segment).

    Parameters
    ----------
    e_x, e_y, e_theta : float
        Errors in the robot's frame.
    v, omega : float
        Robot velocities.
    v_r, omega_r : float
        Reference velocities.
    kx, ky, k_turn : float
        Gains (``k_turn`` constant: ``v_r`` is, within a segment).

    Returns
    -------
    tuple of float
        ``(v_d_dot, omega_d_dot)``.

    Examples
    --------
    On the reference, moving with it, nothing changes:

    >>> kanayama_rates(0.0, 0.0, 0.0, 1.0, 0.2, 1.0, 0.2, 1.0, 1.0, 2.0)
    (0.0, 0.0)
    """
    e_x_dot, e_y_dot, e_theta_dot = kanayama_error_rates(e_x, e_y, e_theta, v, omega,
                                                         v_r, omega_r)
    v_d_dot = -v_r * math.sin(e_theta) * e_theta_dot + kx * e_x_dot
    omega_d_dot = ky * v_r * e_y_dot + k_turn * math.cos(e_theta) * e_theta_dot
    return v_d_dot, omega_d_dot


@njit(cache=True)
def sinc_rate(a):
    """``d/da (sin(a) / a) = (a cos a - sin a) / a^2``, a Taylor polynomial below 1e-2.

    Parameters
    ----------
    a : float
        Angle (rad).

    Returns
    -------
    float

    Examples
    --------
    >>> sinc_rate(0.0) == 0.0, round(sinc_rate(math.pi), 12)
    (True, -0.318309886184)
    """
    if abs(a) < 1e-2:
        a2 = a * a
        return a * (-1.0 / 3.0 + a2 * (1.0 / 30.0 - a2 / 840.0))
    return (a * math.cos(a) - math.sin(a)) / (a * a)


@njit(cache=True)
def aicardi_rates(e, alpha, v, omega, e_min):
    """Rates of Aicardi et al.'s coordinates along the kinematics, the goal still.

    ``e_dot = -v cos(alpha)``, ``theta_dot = v sin(alpha) / e``,
    ``alpha_dot = -omega + theta_dot``, with ``e`` replaced by ``max(e, e_min)`` where it
    divides.

    Parameters
    ----------
    e, alpha : float
        Distance to the goal and angle of the goal from the robot's heading
        (:func:`~polarsmc.laws.aicardi.aicardi_errors`).
    v, omega : float
        Robot velocities.
    e_min : float
        Least divisor (m; the loops pass ``rho_eps``).

    Returns
    -------
    tuple of float
        ``(e_dot, alpha_dot, theta_dot)``.

    Examples
    --------
    >>> aicardi_rates(2.0, 0.0, 1.0, 0.5, 0.01)
    (-1.0, -0.5, 0.0)
    """
    e_dot = -v * math.cos(alpha)
    theta_dot = v * math.sin(alpha) / max(e, e_min)
    alpha_dot = -omega + theta_dot
    return e_dot, alpha_dot, theta_dot


@njit(cache=True)
def aicardi_velocity_rates(e, alpha, theta_a, e_dot, alpha_dot, theta_dot, gamma, k, h):
    """``z_d_dot`` of :func:`~polarsmc.laws.aicardi.aicardi_law` from the coordinates'
    rates (:func:`aicardi_rates`).

    ``v_d_dot = gamma (cos(alpha) e_dot - sin(alpha) e alpha_dot)``,
    ``omega_d_dot = k alpha_dot + gamma (c'(alpha) alpha_dot (alpha + h theta)
    + c(alpha) (alpha_dot + h theta_dot))`` with ``c = cos(alpha) sin(alpha) / alpha``.

    Parameters
    ----------
    e, alpha, theta_a : float
        Aicardi et al.'s coordinates.
    e_dot, alpha_dot, theta_dot : float
        Their rates.
    gamma, k, h : float
        Gains.

    Returns
    -------
    tuple of float
        ``(v_d_dot, omega_d_dot)``.

    Examples
    --------
    >>> aicardi_velocity_rates(2.0, 0.0, 0.0, -1.0, 0.0, 0.0, 1.0, 2.0, 1.0)
    (-1.0, 0.0)
    """
    ca = math.cos(alpha)
    sa = math.sin(alpha)
    c = ca * sinc(alpha)
    c_rate = -sa * sinc(alpha) + ca * sinc_rate(alpha)
    v_d_dot = gamma * (ca * e_dot - sa * e * alpha_dot)
    omega_d_dot = k * alpha_dot + gamma * (c_rate * alpha_dot * (alpha + h * theta_a)
                                           + c * (alpha_dot + h * theta_dot))
    return v_d_dot, omega_d_dot


@njit(cache=True)
def still(v_r, still_speed):
    """Table I's column: the reference is still (``|v_r| <= still_speed``), so the
    posture law applies.

    Parameters
    ----------
    v_r : float
        Reference speed (m/s).
    still_speed : float
        :attr:`~polarsmc.sim.params.Switching.still_speed`.

    Returns
    -------
    bool

    Examples
    --------
    >>> still(0.0, 1e-9), still(-5.0, 1e-9)
    (True, False)
    """
    return abs(v_r) <= still_speed


@njit(cache=True)
def heading_gain(v_r, kth, turning):
    """The heading gain ``k_turn`` of :func:`kanayama_velocities`: ``turning`` in Table
    I's heading row (``turning > 0``), ``kth |v_r|`` elsewhere.

    Parameters
    ----------
    v_r : float
        Reference speed.
    kth : float
        Gain of ``|v_r| sin e_theta``.
    turning : float
        ``k3_heading`` in the heading mode, 0 elsewhere.

    Returns
    -------
    float

    Examples
    --------
    >>> heading_gain(-5.0, 2.0, 0.0), heading_gain(0.0, 2.0, 3.0)
    (10.0, 3.0)
    """
    return turning if turning > 0.0 else kth * abs(v_r)


@njit(cache=True)
def desired_velocities(x, y, theta, x_r, y_r, theta_r, v_r, omega_r, law, still_speed,
                       turning=0.0):
    """``z_d``: the velocities the kinematic law asks for.

    In Table I's heading row (``turning > 0``), Kanayama et al.'s law at the still
    reference with the heading gain ``turning``: ``v_d = kx e_x``, ``omega_d = turning
    sin e_theta``; elsewhere Aicardi et al.'s posture law where the reference is still
    (:func:`still`), Kanayama et al.'s law with ``|v_r|`` where it moves.

    Parameters
    ----------
    x, y, theta : float
        Robot posture.
    x_r, y_r, theta_r : float
        Reference posture.
    v_r, omega_r : float
        Reference velocities.
    law : ndarray of float
        ``KernelOptions.law`` (:func:`pack`).
    still_speed : float
        :attr:`~polarsmc.sim.params.Switching.still_speed`.
    turning : float
        ``k3_heading`` in Table I's heading mode, 0 elsewhere.

    Returns
    -------
    tuple of float
        ``(v_d, omega_d)``.
    """
    g = unpack(law)
    if turning <= 0.0 and still(v_r, still_speed):
        e, alpha, theta_a = aicardi_errors(x, y, theta, x_r, y_r, theta_r)
        return aicardi_law(e, alpha, theta_a, g.gamma, g.k, g.h)
    e_x, e_y, e_theta = robot_frame_errors(x, y, theta, x_r, y_r, theta_r)
    return kanayama_velocities(e_x, e_y, e_theta, v_r, omega_r, g.kx, g.ky,
                               heading_gain(v_r, g.kth, turning))


@njit(cache=True)
def desired_rates(x, y, theta, v, omega, x_r, y_r, theta_r, v_r, omega_r, law,
                  still_speed, e_min, turning=0.0):
    """``z_d_dot`` along the kinematics (10), (12) at the robot's velocities ``z``.

    Parameters
    ----------
    x, y, theta, v, omega : float
        Robot posture and velocities.
    x_r, y_r, theta_r, v_r, omega_r : float
        Reference posture and velocities (constant within a segment).
    law : ndarray of float
        ``KernelOptions.law`` (:func:`pack`).
    still_speed : float
        :attr:`~polarsmc.sim.params.Switching.still_speed`.
    e_min : float
        Least divisor of Aicardi et al.'s rates (:func:`aicardi_rates`).
    turning : float
        As in :func:`desired_velocities`.

    Returns
    -------
    tuple of float
        ``(v_d_dot, omega_d_dot)``.
    """
    g = unpack(law)
    if turning <= 0.0 and still(v_r, still_speed):
        e, alpha, theta_a = aicardi_errors(x, y, theta, x_r, y_r, theta_r)
        e_dot, alpha_dot, theta_dot = aicardi_rates(e, alpha, v, omega, e_min)
        return aicardi_velocity_rates(e, alpha, theta_a, e_dot, alpha_dot, theta_dot,
                                      g.gamma, g.k, g.h)
    e_x, e_y, e_theta = robot_frame_errors(x, y, theta, x_r, y_r, theta_r)
    return kanayama_rates(e_x, e_y, e_theta, v, omega, v_r, omega_r, g.kx, g.ky,
                          heading_gain(v_r, g.kth, turning))


@njit(cache=True)
def control(mode, x, y, theta, v, omega, x_r, y_r, theta_r, v_r, omega_r, gains, opt):
    """The velocity-surface law: ``s = z - z_d``, ``u = z_d_dot - Q s - P sat(s / w)``.

    ``z_d`` is :func:`desired_velocities`' for Table I's ``mode``: in the heading mode
    the turn to the reference's heading with ``k3_heading``; in the position modes the
    posture law or the tracking law, as the reference is still or moves.

    ``Q = diag(q1, q2)``, ``P = diag(p1, p2)`` from the run's gains; ``sat(s / w)`` is
    :func:`~polarsmc.laws.surfaces.switch` (the signum with ``Options(signum="sign")``).

    Parameters
    ----------
    mode : int
        Table I's mode (:class:`~polarsmc.base.enums.Mode`).
    x, y, theta, v, omega : float
        Robot posture and velocities.
    x_r, y_r, theta_r, v_r, omega_r : float
        Reference posture and velocities.
    gains : LawGains
        Uses ``q1, q2, p1, p2`` and ``k3_heading``.
    opt : KernelOptions
        Uses ``signum``, ``width``, ``still_speed``, ``rho_eps`` and ``law``.

    Returns
    -------
    tuple of float
        ``(u1, u2, s1, s2)``.
    """
    turning = gains.k3_heading if mode == Mode.HEADING else 0.0
    v_d, omega_d = desired_velocities(x, y, theta, x_r, y_r, theta_r, v_r, omega_r,
                                      opt.law, opt.still_speed, turning)
    v_d_dot, omega_d_dot = desired_rates(x, y, theta, v, omega, x_r, y_r, theta_r, v_r,
                                         omega_r, opt.law, opt.still_speed, opt.rho_eps,
                                         turning)
    s1 = v - v_d
    s2 = omega - omega_d
    u1 = v_d_dot - gains.q1 * s1 - gains.p1 * switch(s1, opt.signum, opt.width)
    u2 = omega_d_dot - gains.q2 * s2 - gains.p2 * switch(s2, opt.signum, opt.width)
    return u1, u2, s1, s2


@njit(cache=True)
def worst_disturbance(s1, s2, bound):
    """The disturbance of Assumption 1's box ``|f_i| <= bound`` that makes
    ``d/dt |s|^2 / 2`` largest: ``s_dot = -Q s - P sat(s / w) - f`` (``A = I``), so
    ``f = -bound sgn(s)``.

    Parameters
    ----------
    s1, s2 : float
        The velocity error.
    bound : float
        ``f_m``.

    Returns
    -------
    tuple of float
        ``(f1, f2)``.

    Examples
    --------
    >>> worst_disturbance(0.2, -0.1, 0.5)
    (-0.5, 0.5)
    """
    return -bound * sgn(s1), -bound * sgn(s2)
