"""Dixon et al.'s unified tracking and regulation controller, the paper's reference [9].

Dixon, Dawson, Zergeroglu and Behal, *Nonlinear Control of Wheeled Mobile Robots*
(Springer LNCIS 262, 2001), and Dixon et al., IEEE Trans. Systems, Man, and Cybernetics
B 30(1), 2000: one kinematic law for tracking and regulation, a dynamic oscillator ``z_d``
kept persistently exciting, the ultimate error bound ``eps1`` a gain chosen with the
reference in mind -- the three points by which the paper describes its [9].
:func:`polarsmc.laws.kanayama.dixon_control` closes the velocity loop on it.

As implemented, with the world-frame errors ``x~ = x_c - x_r``, ``y~ = y_c - y_r``,
``theta~ = theta_c - theta_r`` (not wrapped: the transformation is a diffeomorphism of
R^3, and a wrap would make the law jump):

* transformed errors (:func:`dixon_errors`): ``z1 = theta~``,
  ``z2 = x~ cos theta_c + y~ sin theta_c``, ``w = -z1 z2 + 2 p`` with
  ``p = x~ sin theta_c - y~ cos theta_c``;
* they obey ``z_dot = mu``, ``w_dot = mu^T J^T z + f`` with ``J = [[0, -1], [1, 0]]``,
  ``f = 2 (omega_r z2 - v_r sin z1)`` and the auxiliary input ``mu1 = omega_c - omega_r``,
  ``mu2 = v_c - v_r cos z1 - omega_c p`` (the authors' ``u``; ``u`` is the plant's input
  here), so the velocities are ``omega_c = omega_r + mu1``,
  ``v_c = v_r cos z1 + mu2 + omega_c p``;
* the oscillator's radius (:func:`dixon_radius`): ``delta_d = alpha0 exp(-alpha1 t) +
  eps1``;
* the law (:func:`dixon_law`): ``mu = Omega1 z_d + a J z_d - k2 z`` with
  ``a = (k1 w + f) / delta_d^2`` and ``Omega1 = k2 + delta_d_dot / delta_d + w a``;
* the oscillator (:func:`oscillator_rate`): ``z_d_dot = (delta_d_dot / delta_d) z_d +
  beta J z_d``, ``beta = a + w Omega1``, started with ``|z_d(0)| = delta_d(0)`` along
  ``z(0)`` (:func:`dixon_start`), so that ``|z_d| = delta_d`` at all times.

With ``z~ = z_d - z`` and the velocities applied exactly, ``V = (w^2 + |z~|^2) / 2`` has
``V_dot = -k1 w^2 - k2 |z~|^2`` (``tests/test_baselines.py`` checks it at random states),
so ``w, z~ -> 0`` and ``|z| -> eps1``: the errors are ultimately bounded by ``eps1`` (a
uniformly ultimately bounded result, for tracking and regulation alike), and the
oscillator keeps ``z`` turning on the way there.

*Reconstructed.*  Neither the book nor the papers were at hand.  The transformation, the
form ``u_a = Omega1 z_d + a J z_d`` of the law and ``Omega1`` are as we remember them;
the oscillator's rotation rate ``beta = a + w Omega1`` is derived here as the one that
cancels the cross term in ``w z~^T J z_d`` of ``V_dot`` for that law; the signs
follow our convention of errors (robot minus reference).  ``alpha0`` is left free by the
design; by default we take the size of the initial error ``|(w, z1, z2)(0)|``
(:func:`dixon_start`), since with ``delta_d(0)`` of order 1 and Table II's errors of tens
of metres ``a`` and ``Omega1`` reach thousands and the law asks for thousands of m/s.
The authors close the loop at the torque level by backstepping; we use the velocity
loop of the other baselines.

The oscillator is state of the controller (``STATE.zd1``, ``zd2``, ``alpha0``).  In the
sampled system it is integrated by the controller, once per control period, exactly for
the rate held over the period (:func:`oscillator_step`: a rotation by ``beta dt`` and the
radius ``delta_d(t + dt)``), as a digital controller would; integrating it with the plant
would need the law between samples, which a sampled controller does not evaluate.  In
the continuous system it is integrated with the plant by the adaptive solver
(:func:`oscillator_rate`), its radius put back on ``delta_d`` after each step.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from .kanayama import velocity_loop

__all__ = ["DixonLaw", "pack", "unpack", "dixon_errors", "dixon_radius", "dixon_law",
           "control", "oscillator_rate", "oscillator_step", "state_rate", "state_step",
           "state_project", "dixon_start"]


class DixonLaw(NamedTuple):
    """The gains as the compiled law reads them (:func:`unpack`)."""

    k1: float
    k2: float
    alpha1: float
    eps1: float
    kv: float


def pack(gains) -> tuple:
    """The gains record (:class:`~polarsmc.sim.params.Dixon`) as the floats of
    ``KernelOptions.law``, in :class:`DixonLaw`'s order."""
    return (gains.k1, gains.k2, gains.alpha1, gains.eps1, gains.kv)


@njit(cache=True, inline="always")
def unpack(law):
    """``KernelOptions.law`` as a :class:`DixonLaw`."""
    return DixonLaw(law[0], law[1], law[2], law[3], law[4])


@njit(cache=True)
def dixon_errors(x, y, theta, x_r, y_r, theta_r):
    """Dixon et al.'s transformed errors ``(w, z1, z2)`` and ``p``.

    ``z1 = theta~``, ``z2 = x~ cos theta + y~ sin theta``, ``p = x~ sin theta - y~ cos
    theta``, ``w = -z1 z2 + 2 p``, with ``(x~, y~, theta~)`` the robot's posture minus the
    reference's (``theta~`` not wrapped).

    Parameters
    ----------
    x, y, theta : float
        Robot posture (Cartesian).
    x_r, y_r, theta_r : float
        Reference posture.

    Returns
    -------
    tuple of float
        ``(w, z1, z2, p)``.

    Examples
    --------
    >>> [round(e, 12) for e in dixon_errors(1.0, 2.0, 0.0, 0.0, 0.0, 0.5)]
    [-3.5, -0.5, 1.0, -2.0]
    """
    x_t = x - x_r
    y_t = y - y_r
    z1 = theta - theta_r
    c = math.cos(theta)
    s = math.sin(theta)
    z2 = x_t * c + y_t * s
    p = x_t * s - y_t * c
    w = -z1 * z2 + 2.0 * p
    return w, z1, z2, p


@njit(cache=True)
def dixon_radius(t, alpha0, p):
    """The oscillator's radius ``delta_d = alpha0 exp(-alpha1 t) + eps1`` and its rate.

    Parameters
    ----------
    t : float
        Time (s).
    alpha0 : float
        The run's ``alpha0`` (:func:`dixon_start`).
    p : DixonLaw
        Uses ``alpha1, eps1``.

    Returns
    -------
    tuple of float
        ``(delta_d, delta_d_dot)``.
    """
    decay = alpha0 * math.exp(-p.alpha1 * t)
    return decay + p.eps1, -p.alpha1 * decay


@njit(cache=True)
def dixon_law(w, z1, z2, zd1, zd2, alpha0, t, v_r, omega_r, p):
    """Dixon et al.'s auxiliary input ``mu = Omega1 z_d + a J z_d - k2 z`` and the
    oscillator's rotation rate ``beta = a + w Omega1``.

    ``a = (k1 w + f) / delta_d^2``, ``f = 2 (omega_r z2 - v_r sin z1)``,
    ``Omega1 = k2 + delta_d_dot / delta_d + w a``, ``J = [[0, -1], [1, 0]]``.

    Parameters
    ----------
    w, z1, z2 : float
        Transformed errors (:func:`dixon_errors`).
    zd1, zd2 : float
        The oscillator ``z_d``.
    alpha0 : float
        The run's ``alpha0``.
    t : float
        Time (s), for ``delta_d``.
    v_r, omega_r : float
        Reference velocities.
    p : DixonLaw
        The gains.

    Returns
    -------
    tuple of float
        ``(mu1, mu2, beta)``.

    Examples
    --------
    At rest on the reference with the oscillator at ``(delta_d, 0)``, the law pulls ``z``
    toward ``z_d`` at the rate ``k2 + delta_d_dot / delta_d``:

    >>> p = DixonLaw(k1=1.0, k2=2.0, alpha1=0.5, eps1=1.0, kv=10.0)
    >>> dixon_law(0.0, 0.0, 0.0, 2.0, 0.0, 1.0, 0.0, 0.0, 0.0, p)
    (3.5, 0.0, 0.0)
    """
    delta, delta_dot = dixon_radius(t, alpha0, p)
    f = 2.0 * (omega_r * z2 - v_r * math.sin(z1))
    a = (p.k1 * w + f) / (delta * delta)
    omega_1 = p.k2 + delta_dot / delta + w * a
    mu1 = omega_1 * zd1 - a * zd2 - p.k2 * z1
    mu2 = omega_1 * zd2 + a * zd1 - p.k2 * z2
    return mu1, mu2, a + w * omega_1


@njit(cache=True)
def oscillator_rate(zd1, zd2, alpha0, beta, t, p):
    """``z_d_dot = (delta_d_dot / delta_d) z_d + beta J z_d``: the oscillator of Dixon et
    al.'s controller, which keeps ``|z_d| = delta_d``.

    Parameters
    ----------
    zd1, zd2 : float
        The oscillator.
    alpha0 : float
        The run's ``alpha0``.
    beta : float
        Its rotation rate (:func:`dixon_law`).
    t : float
        Time (s).
    p : DixonLaw
        The gains.

    Returns
    -------
    tuple of float
        ``(zd1_dot, zd2_dot)``.
    """
    delta, delta_dot = dixon_radius(t, alpha0, p)
    radial = delta_dot / delta
    return radial * zd1 - beta * zd2, radial * zd2 + beta * zd1


@njit(cache=True)
def oscillator_step(zd1, zd2, alpha0, beta, t, dt, p):
    """:func:`oscillator_rate` over ``[t, t + dt]`` with ``beta`` held (the sampled
    controller): rotation by ``beta dt``, radius ``delta_d(t + dt)``, exactly.

    Parameters
    ----------
    zd1, zd2 : float
        The oscillator at ``t``.
    alpha0 : float
        The run's ``alpha0``.
    beta : float
        Rotation rate held over the period.
    t, dt : float
        Start and length of the period (s).
    p : DixonLaw
        The gains.

    Returns
    -------
    tuple of float
        ``(zd1, zd2)`` at ``t + dt``.
    """
    scale = dixon_radius(t + dt, alpha0, p)[0] / dixon_radius(t, alpha0, p)[0]
    c = math.cos(beta * dt)
    s = math.sin(beta * dt)
    return scale * (c * zd1 - s * zd2), scale * (s * zd1 + c * zd2)


@njit(cache=True)
def control(x, y, theta, v, omega, x_r, y_r, theta_r, v_r, omega_r, zd1, zd2, alpha0, t,
            law):
    """Velocity-level input of Dixon et al.'s controller and the oscillator's rotation rate.

    ``omega_k = omega_r + mu1``, ``v_k = v_r cos z1 + mu2 + omega_k p``
    (:func:`dixon_law`), ``u = kv (z_k - z)``.

    Parameters
    ----------
    x, y, theta, v, omega : float
        Robot posture and velocities.
    x_r, y_r, theta_r, v_r, omega_r : float
        Reference posture and velocities.
    zd1, zd2 : float
        The oscillator ``z_d`` (the controller's state).
    alpha0 : float
        The run's ``alpha0`` (its constant).
    t : float
        Time (s).
    law : ndarray of float
        ``KernelOptions.law`` (:func:`pack`).

    Returns
    -------
    tuple of float
        ``(u1, u2, beta)``.
    """
    g = unpack(law)
    w, z1, z2, p = dixon_errors(x, y, theta, x_r, y_r, theta_r)
    mu1, mu2, beta = dixon_law(w, z1, z2, zd1, zd2, alpha0, t, v_r, omega_r, g)
    omega_k = omega_r + mu1
    v_k = v_r * np.cos(z1) + mu2 + omega_k * p
    u1, u2 = velocity_loop(v_k, omega_k, v, omega, g.kv)
    return u1, u2, beta


@njit(cache=True, inline="always")
def state_rate(zd1, zd2, alpha0, beta, t, law):
    """The continuous system's rate of the controller's state: :func:`oscillator_rate`."""
    return oscillator_rate(zd1, zd2, alpha0, beta, t, unpack(law))


@njit(cache=True, inline="always")
def state_step(zd1, zd2, alpha0, beta, t, dt, law):
    """The sampled controller's state one period on: :func:`oscillator_step`."""
    return oscillator_step(zd1, zd2, alpha0, beta, t, dt, unpack(law))


@njit(cache=True, inline="always")
def state_project(zd1, zd2, alpha0, t, law):
    """The continuous system's state after a step, put back on its radius ``delta_d``."""
    scale = dixon_radius(t, alpha0, unpack(law))[0] / math.hypot(zd1, zd2)
    return scale * zd1, scale * zd2


def dixon_start(case, gains) -> tuple[float, float, float]:
    """The oscillator's start: ``alpha0`` and ``z_d(0)``.

    ``alpha0`` is the gain's, or with ``alpha0=None`` the size of the initial error,
    ``|(w, z1, z2)(0)|``, which keeps ``a = (k1 w + f) / delta_d^2`` of the order of
    ``k1 / |w|`` at the start rather than ``k1 |w|`` (with ``delta_d(0)`` of order 1 and
    errors of tens of metres the law asks for thousands of m/s).  ``z_d(0)`` has the
    radius ``delta_d(0) = alpha0 + eps1`` and points along ``z(0) = (z1, z2)`` (along the
    first axis if ``z(0) = 0``), so that ``z~(0) = z_d(0) - z(0)`` is as small as the
    radius allows.

    Parameters
    ----------
    case : Case
        The run.
    gains : Dixon
        The controller's gains.

    Returns
    -------
    tuple of float
        ``(zd1, zd2, alpha0)``.
    """
    x, y, theta = case.robot.cartesian()
    x_r, y_r, theta_r = case.reference.start.cartesian()
    w, z1, z2, _ = dixon_errors(x, y, theta, x_r, y_r, theta_r)
    alpha0 = math.sqrt(w * w + z1 * z1 + z2 * z2) if gains.alpha0 is None else gains.alpha0
    radius = alpha0 + gains.eps1
    norm = math.hypot(z1, z2)
    if norm == 0.0:
        return radius, 0.0, alpha0
    return radius * z1 / norm, radius * z2 / norm, alpha0
