"""Aicardi et al.'s polar-coordinate posture stabiliser.

Aicardi, Casalino, Bicchi and Balestrino, "Closed loop steering of unicycle-like vehicles
via Lyapunov techniques", IEEE Robotics and Automation Magazine 2(1), 1995.  In the frame
of the goal posture, ``e`` is the distance to the goal, ``theta`` the direction of the
vector from the robot to the goal and ``alpha = theta - phi`` its angle from the robot's
heading ``phi`` (:func:`aicardi_errors`); they obey ``e_dot = -v cos(alpha)``,
``alpha_dot = -omega + v sin(alpha) / e``, ``theta_dot = v sin(alpha) / e``.  The law
(:func:`aicardi_law`) is

    v = gamma cos(alpha) e,
    omega = k alpha + gamma cos(alpha) sin(alpha) / alpha (alpha + h theta),

with ``sin(alpha) / alpha`` evaluated safely (:func:`sinc`); with it
``V = (e^2 + alpha^2 + h theta^2) / 2`` has ``V_dot = -gamma cos^2(alpha) e^2 - k alpha^2``
(checked in ``tests/test_baselines.py``).  The robot may drive backwards (``v < 0`` for
``|alpha| > pi/2``).  It stabilises a fixed posture only:
:func:`polarsmc.sim.registry.applies` says so; :func:`control` closes the velocity loop
on it.
"""

from __future__ import annotations

import math
from typing import NamedTuple

from numba import njit

from .kanayama import velocity_loop
from ..model.kinematics import wrap_angle

__all__ = ["AICARDI_E_MIN", "AicardiLaw", "pack", "unpack", "aicardi_errors", "sinc",
           "aicardi_law", "control", "applies"]


class AicardiLaw(NamedTuple):
    """The gains as the compiled law reads them (:func:`unpack`)."""

    gamma: float
    k: float
    h: float
    kv: float


def pack(gains) -> tuple:
    """The gains record (:class:`~polarsmc.sim.params.Aicardi`) as the floats of
    ``KernelOptions.law``, in :class:`AicardiLaw`'s order."""
    return (gains.gamma, gains.k, gains.h, gains.kv)


@njit(cache=True, inline="always")
def unpack(law):
    """``KernelOptions.law`` as an :class:`AicardiLaw`."""
    return AicardiLaw(law[0], law[1], law[2], law[3])

#: Distance to the goal (m) below which Aicardi et al.'s goal direction is taken as the
#: goal's heading (:func:`aicardi_errors`).
AICARDI_E_MIN = 1e-8


@njit(cache=True)
def aicardi_errors(x, y, theta, x_r, y_r, theta_r):
    """Aicardi et al.'s polar coordinates of the robot in the goal's frame.

    ``e`` is the distance to the goal, ``theta_a`` the direction of the vector from the
    robot to the goal, measured from the goal's heading, and ``alpha = theta_a - phi``
    its angle from the robot's heading ``phi = theta - theta_r``; both angles wrapped to
    (-pi, pi].  Within ``AICARDI_E_MIN`` of the goal the robot is at the goal: ``e = 0``
    and ``theta_a = 0``, so that the law stops it and turns it in place to the goal's
    heading.  Without this the direction of a vector that short, lost in the rounding of
    the positions (at 20 m from the origin they are resolved to about 4e-15 m), feeds
    the law noise: once ``e`` has decayed to ~1e-12 m it turns the robot away from the
    goal's heading (and ``theta_a = 0`` alone, with ``e`` kept, drives a robot that is
    in front of the goal away from it).

    Parameters
    ----------
    x, y, theta : float
        Robot posture (Cartesian).
    x_r, y_r, theta_r : float
        Goal posture.

    Returns
    -------
    tuple of float
        ``(e, alpha, theta_a)``.

    Examples
    --------
    A robot 2 m behind the goal, facing it:

    >>> [round(float(q), 12) for q in aicardi_errors(-2.0, 0.0, 0.0, 0.0, 0.0, 0.0)]
    [2.0, 0.0, 0.0]
    """
    c = math.cos(theta_r)
    s = math.sin(theta_r)
    x_g = c * (x - x_r) + s * (y - y_r)
    y_g = -s * (x - x_r) + c * (y - y_r)
    e = math.sqrt(x_g * x_g + y_g * y_g)
    if e <= AICARDI_E_MIN:           # at the goal: no direction to it
        e = 0.0
        theta_a = 0.0
    else:
        theta_a = wrap_angle(math.atan2(-y_g, -x_g))     # atan2 gives -pi for y_g = +0
    alpha = wrap_angle(theta_a - (theta - theta_r))
    return e, alpha, theta_a


@njit(cache=True)
def sinc(a):
    """``sin(a) / a``, 1 at ``a = 0``, accurate near it (a Taylor polynomial below 1e-4).

    Parameters
    ----------
    a : float
        Angle (rad).

    Returns
    -------
    float

    Examples
    --------
    >>> sinc(0.0), round(sinc(math.pi / 2), 12)
    (1.0, 0.636619772368)
    """
    if abs(a) < 1e-4:
        return 1.0 - a * a / 6.0
    return math.sin(a) / a


@njit(cache=True)
def aicardi_law(e, alpha, theta_a, gamma, k, h):
    """Aicardi et al.'s velocities, ``v = gamma cos(alpha) e`` and
    ``omega = k alpha + gamma cos(alpha) sin(alpha) / alpha (alpha + h theta)``.

    Parameters
    ----------
    e, alpha, theta_a : float
        Polar coordinates of the robot in the goal's frame (:func:`aicardi_errors`).
    gamma, k, h : float
        Gains.

    Returns
    -------
    tuple of float
        ``(v, omega)``.

    Examples
    --------
    >>> aicardi_law(2.0, 0.0, 0.0, 1.0, 2.0, 1.0)
    (2.0, 0.0)
    """
    c = math.cos(alpha)
    v = gamma * c * e
    omega = k * alpha + gamma * c * sinc(alpha) * (alpha + h * theta_a)
    return v, omega


@njit(cache=True)
def control(x, y, theta, v, omega, x_r, y_r, theta_r, v_r, omega_r, xc1, xc2, pc1, t, law):
    """Velocity-level input of Aicardi et al.'s stabiliser (:func:`aicardi_law`) with the
    velocity loop ``u = kv (z_k - z)``, in the registry's common arguments.

    Parameters
    ----------
    x, y, theta, v, omega : float
        Robot posture and velocities.
    x_r, y_r, theta_r : float
        Goal posture (the reference, which must not move).
    v_r, omega_r : float
        Reference velocities (zero where the law applies; unused).
    xc1, xc2, pc1 : float
        The controller's state and constant (it carries none; unused).
    t : float
        Time (s; unused).
    law : ndarray of float
        ``KernelOptions.law`` (:func:`pack`).

    Returns
    -------
    tuple of float
        ``(u1, u2, 0.0)``.
    """
    g = unpack(law)
    e, alpha, theta_a = aicardi_errors(x, y, theta, x_r, y_r, theta_r)
    v_k, omega_k = aicardi_law(e, alpha, theta_a, g.gamma, g.k, g.h)
    u1, u2 = velocity_loop(v_k, omega_k, v, omega, g.kv)
    return u1, u2, 0.0


def applies(case) -> bool:
    """Whether the law is defined for ``case``: it stabilises a posture, so only a
    reference that never moves (``v_r = omega_r = 0`` in every segment; Scenario 2 of
    Table II).

    Parameters
    ----------
    case : Case
        The run.

    Returns
    -------
    bool
    """
    ref = case.reference
    return all(v == 0.0 for v in ref.v) and all(w == 0.0 for w in ref.omega)
