"""The controllers the paper is compared with, each a kinematic law with a velocity loop.

Every comparison controller computes the velocities ``z_k = (v_k, omega_k)`` a kinematic
law asks for and drives the velocity-level plant (22) to them with one first-order loop,
``u = kv (z_k - z)`` (:func:`velocity_loop`), so that all controllers drive the same plant
with the same inputs, disturbance and step.  They bypass Table I's supervisor
(``Mode.BASELINE``) and are selected by ``Options(controller=...)``; the loop calls
:func:`baseline_control`.

* ``"kanayama"``: the tracking law of :cite:t:`kanayama1990` with the errors in the
  robot's frame (:func:`robot_frame_errors`), ``v_k = v_r cos e_theta + kx e_x``,
  ``omega_k = omega_r + v_r (ky e_y + kth sin e_theta)`` (:func:`kanayama_control`).
* ``"dixon"``: Dixon et al.'s unified tracking and regulation controller with its
  oscillator ``z_d``, the paper's [9] (:mod:`polarsmc.laws.dixon`, :func:`dixon_control`).
* ``"aicardi"``: Aicardi et al.'s polar posture stabiliser (:mod:`polarsmc.laws.aicardi`,
  :func:`aicardi_control`); it applies only to a reference that never moves
  (:func:`applies`).

Gains: one rule per controller, the paper's controller keeping its defaults.  As the book
does for Kanayama's law, a one-parameter family is scaled by ``lambda`` until the settling
time (the distance stays within 5 cm; f = 0; continuous system) on the scenario the
controller is compared on equals the paper's controller's there, found by bisection and
rounded to two digits.

* Dixon et al.: ``k1 = k2 = alpha1 = lambda``, ``kv = 100 lambda``, ``eps1 = 0.02`` m,
  ``alpha0`` from the initial error; matched on Scenario 1, ``lambda = 2.55``.  Settling
  times (s; continuous, f = 0) on Scenarios 1, 3, 4, 5, 6: 2.99, 2.64, 3.00, 2.69, 2.97
  (the paper's controller: 2.99, 1.96, 1.39, 2.56, 3.08); the sampled system's within
  0.02 s of them.  Scenario 2 diverges in both systems (the law asks for ~7000 m/s and an
  input beyond ``diverge_bound`` within 0.3 s).  The oscillator's stiffness,
  ``|v_r| / eps1``, bounds ``eps1`` below in the sampled system (``eps1 > |v_r| dt``);
  ``kv = 100 lambda`` because with ``kv = 10 lambda`` the lag of the velocity loop
  destabilises the law on every scenario but 3 and 5.
* Aicardi et al.: ``gamma = lambda``, ``k = 2 lambda`` (the linearised ``(alpha, theta)``
  loop critically damped for ``h = 1``), ``kv = 10 lambda``, ``h = 1``; matched on
  Scenario 2, the one it applies to, ``lambda = 2.16``: settling 3.42 s (the paper's
  controller 3.41 s), the heading within 0.02 rad after 3.65 s (6.83 s).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .aicardi import aicardi_errors, aicardi_law
from .dixon import dixon_errors, dixon_law
from ..base.enums import Controller
from ..model.kinematics import wrap_angle

__all__ = ["robot_frame_errors", "velocity_loop", "kanayama_control", "dixon_control",
           "aicardi_control", "baseline_control", "applies"]


@njit(cache=True)
def robot_frame_errors(x, y, theta, x_r, y_r, theta_r):
    """Position error rotated into the robot's frame, and the heading error (wrapped).

    Parameters
    ----------
    x, y, theta : float
        Robot posture (Cartesian).
    x_r, y_r, theta_r : float
        Reference posture (Cartesian).

    Returns
    -------
    tuple of float
        ``(e_x, e_y, e_theta)``.

    Examples
    --------
    >>> [round(float(e), 12) for e in robot_frame_errors(0, 0, np.pi / 2, 0, 1, np.pi / 2)]
    [1.0, 0.0, 0.0]
    """
    c = np.cos(theta)
    s = np.sin(theta)
    e_x = c * (x_r - x) + s * (y_r - y)
    e_y = -s * (x_r - x) + c * (y_r - y)
    e_theta = wrap_angle(theta_r - theta)
    return e_x, e_y, e_theta


@njit(cache=True)
def velocity_loop(v_k, omega_k, v, omega, kv):
    """The first-order velocity loop of every comparison controller, ``u = kv (z_k - z)``.

    Parameters
    ----------
    v_k, omega_k : float
        Velocities the kinematic law asks for.
    v, omega : float
        Robot velocities.
    kv : float
        Gain of the loop (1/s).

    Returns
    -------
    tuple of float
        ``(u1, u2)``, the input of the velocity-level plant (22).

    Examples
    --------
    >>> velocity_loop(1.0, 0.5, 0.0, 1.0, 10.0)
    (10.0, -5.0)
    """
    return kv * (v_k - v), kv * (omega_k - omega)


@njit(cache=True)
def kanayama_control(x, y, theta, v, omega, x_r, y_r, theta_r, v_r, omega_r, opt):
    """Velocity-level input ``(u1, u2)`` of Kanayama et al.'s law.

    ``v_k = v_r cos e_theta + kx e_x``, ``omega_k = omega_r + v_r (ky e_y + kth sin e_theta)``,
    ``u = kv (z_k - z)``.

    Parameters
    ----------
    x, y, theta, v, omega : float
        Robot posture and velocities.
    x_r, y_r, theta_r, v_r, omega_r : float
        Reference posture and velocities.
    opt : KernelOptions
        Uses ``kx, ky, kth, kv``.

    Returns
    -------
    tuple of float
        ``(u1, u2)``.
    """
    e_x, e_y, e_theta = robot_frame_errors(x, y, theta, x_r, y_r, theta_r)
    v_k = v_r * np.cos(e_theta) + opt.kx * e_x
    omega_k = omega_r + v_r * (opt.ky * e_y + opt.kth * np.sin(e_theta))
    return velocity_loop(v_k, omega_k, v, omega, opt.kv)


@njit(cache=True)
def dixon_control(x, y, theta, v, omega, x_r, y_r, theta_r, v_r, omega_r, zd1, zd2, alpha0,
                  t, opt):
    """Velocity-level input of Dixon et al.'s controller and the oscillator's rotation rate.

    ``omega_k = omega_r + mu1``, ``v_k = v_r cos z1 + mu2 + omega_k p``
    (:func:`~polarsmc.laws.dixon.dixon_law`), ``u = kv (z_k - z)``.

    Parameters
    ----------
    x, y, theta, v, omega : float
        Robot posture and velocities.
    x_r, y_r, theta_r, v_r, omega_r : float
        Reference posture and velocities.
    zd1, zd2 : float
        The oscillator ``z_d``.
    alpha0 : float
        The run's ``alpha0``.
    t : float
        Time (s).
    opt : KernelOptions
        Uses the ``dixon_*`` gains and ``kv``.

    Returns
    -------
    tuple of float
        ``(u1, u2, beta)``.
    """
    w, z1, z2, p = dixon_errors(x, y, theta, x_r, y_r, theta_r)
    mu1, mu2, beta = dixon_law(w, z1, z2, zd1, zd2, alpha0, t, v_r, omega_r, opt)
    omega_k = omega_r + mu1
    v_k = v_r * np.cos(z1) + mu2 + omega_k * p
    u1, u2 = velocity_loop(v_k, omega_k, v, omega, opt.kv)
    return u1, u2, beta


@njit(cache=True)
def aicardi_control(x, y, theta, v, omega, x_r, y_r, theta_r, opt):
    """Velocity-level input of Aicardi et al.'s stabiliser
    (:func:`~polarsmc.laws.aicardi.aicardi_law`) with the
    velocity loop ``u = kv (z_k - z)``.

    Parameters
    ----------
    x, y, theta, v, omega : float
        Robot posture and velocities.
    x_r, y_r, theta_r : float
        Goal posture (the reference, which must not move).
    opt : KernelOptions
        Uses ``aicardi_gamma, aicardi_k, aicardi_h, kv``.

    Returns
    -------
    tuple of float
        ``(u1, u2)``.
    """
    e, alpha, theta_a = aicardi_errors(x, y, theta, x_r, y_r, theta_r)
    v_k, omega_k = aicardi_law(e, alpha, theta_a, opt.aicardi_gamma, opt.aicardi_k,
                               opt.aicardi_h)
    return velocity_loop(v_k, omega_k, v, omega, opt.kv)


# ------------------------------------------------------------------ the loop's entry


@njit(cache=True)
def baseline_control(x, y, theta, v, omega, x_r, y_r, theta_r, v_r, omega_r, zd1, zd2,
                     alpha0, t, opt):
    """The input of the comparison controller ``opt.controller``.

    Parameters
    ----------
    x, y, theta, v, omega : float
        Robot posture and velocities.
    x_r, y_r, theta_r, v_r, omega_r : float
        Reference posture and velocities.
    zd1, zd2 : float
        Dixon et al.'s oscillator (unused by the others).
    alpha0 : float
        Its ``alpha0``.
    t : float
        Time (s).
    opt : KernelOptions
        Uses ``controller`` and that controller's gains.

    Returns
    -------
    tuple of float
        ``(u1, u2, beta)``; ``beta``, the oscillator's rotation rate, is 0 but for Dixon
        et al.'s controller.
    """
    if opt.controller == Controller.DIXON:
        return dixon_control(x, y, theta, v, omega, x_r, y_r, theta_r, v_r, omega_r, zd1,
                             zd2, alpha0, t, opt)
    if opt.controller == Controller.AICARDI:
        u1, u2 = aicardi_control(x, y, theta, v, omega, x_r, y_r, theta_r, opt)
        return u1, u2, 0.0
    u1, u2 = kanayama_control(x, y, theta, v, omega, x_r, y_r, theta_r, v_r, omega_r, opt)
    return u1, u2, 0.0


def applies(controller: str, case) -> bool:
    """Whether ``controller`` is defined for ``case``.

    Aicardi et al.'s law stabilises a posture: it applies only to a reference that never
    moves (``v_r = omega_r = 0`` in every segment; Scenario 2 of Table II).  The other
    controllers apply to every case (whether they converge there is another matter: no
    smooth time-invariant law, Kanayama et al.'s included, stabilises a posture).

    Parameters
    ----------
    controller : str
        One of :data:`polarsmc.sim.params.CONTROLLERS`.
    case : Case
        The run.

    Returns
    -------
    bool

    Examples
    --------
    >>> from polarsmc import scenario
    >>> applies("aicardi", scenario(2)), applies("aicardi", scenario(1))
    (True, False)
    """
    if controller != "aicardi":
        return True
    ref = case.reference
    return all(v == 0.0 for v in ref.v) and all(w == 0.0 for w in ref.omega)
