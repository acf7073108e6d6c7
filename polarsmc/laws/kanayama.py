"""Kanayama et al.'s tracking law, and the velocity loop every comparison controller shares.

The controllers the paper is compared with are each a kinematic law with a velocity loop:
they compute the velocities ``z_k = (v_k, omega_k)`` the kinematic law asks for and drive
the velocity-level plant (22) to them with one first-order loop, ``u = kv (z_k - z)``
(:func:`velocity_loop`), so that all controllers drive the same plant with the same
inputs, disturbance and step.  They bypass Table I's supervisor (``Mode.BASELINE``), are
selected by ``Options(controller=...)`` and are plugged into the loops by their entries
in :data:`polarsmc.sim.registry.REGISTRY`.

* ``"kanayama"``: the tracking law of :cite:t:`kanayama1990` with the errors in the
  robot's frame (:func:`robot_frame_errors`), ``v_k = v_r cos e_theta + kx e_x``,
  ``omega_k = omega_r + v_r (ky e_y + kth sin e_theta)`` (:func:`kanayama_control`).
* ``"dixon"``: Dixon et al.'s unified tracking and regulation controller with its
  oscillator ``z_d``, the paper's [9] (:mod:`polarsmc.laws.dixon`).
* ``"aicardi"``: Aicardi et al.'s polar posture stabiliser (:mod:`polarsmc.laws.aicardi`); it
  applies only to a reference that never moves
  (:func:`polarsmc.sim.registry.applies`).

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

from typing import NamedTuple

from ..model.kinematics import wrap_angle

__all__ = ["KanayamaLaw", "pack", "unpack", "robot_frame_errors", "velocity_loop",
           "kanayama_control", "control"]


class KanayamaLaw(NamedTuple):
    """The gains as the compiled law reads them (:func:`unpack`)."""

    kx: float
    ky: float
    kth: float
    kv: float


def pack(gains) -> tuple:
    """The gains record (:class:`~polarsmc.sim.params.Kanayama`) as the floats of
    ``KernelOptions.law``, in :class:`KanayamaLaw`'s order."""
    return (gains.kx, gains.ky, gains.kth, gains.kv)


@njit(cache=True, inline="always")
def unpack(law):
    """``KernelOptions.law`` as a :class:`KanayamaLaw`."""
    return KanayamaLaw(law[0], law[1], law[2], law[3])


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
def kanayama_control(x, y, theta, v, omega, x_r, y_r, theta_r, v_r, omega_r, law):
    """Velocity-level input ``(u1, u2)`` of Kanayama et al.'s law.

    ``v_k = v_r cos e_theta + kx e_x``, ``omega_k = omega_r + v_r (ky e_y + kth sin e_theta)``,
    ``u = kv (z_k - z)``.

    Parameters
    ----------
    x, y, theta, v, omega : float
        Robot posture and velocities.
    x_r, y_r, theta_r, v_r, omega_r : float
        Reference posture and velocities.
    law : ndarray of float
        ``KernelOptions.law``: ``kx, ky, kth, kv`` (:func:`pack`).

    Returns
    -------
    tuple of float
        ``(u1, u2)``.
    """
    g = unpack(law)
    e_x, e_y, e_theta = robot_frame_errors(x, y, theta, x_r, y_r, theta_r)
    v_k = v_r * np.cos(e_theta) + g.kx * e_x
    omega_k = omega_r + v_r * (g.ky * e_y + g.kth * np.sin(e_theta))
    return velocity_loop(v_k, omega_k, v, omega, g.kv)


@njit(cache=True)
def control(x, y, theta, v, omega, x_r, y_r, theta_r, v_r, omega_r, xc1, xc2, pc1, t, law):
    """:func:`kanayama_control` with the registry's common arguments
    (:mod:`polarsmc.sim.registry`): it carries no state, so ``xc1, xc2, pc1, t`` are
    unused.

    Parameters
    ----------
    x, y, theta, v, omega : float
        Robot posture and velocities.
    x_r, y_r, theta_r, v_r, omega_r : float
        Reference posture and velocities.
    xc1, xc2, pc1 : float
        The controller's state and constant (unused).
    t : float
        Time (s; unused).
    law : ndarray of float
        ``KernelOptions.law`` (:func:`pack`).

    Returns
    -------
    tuple of float
        ``(u1, u2, 0.0)``.
    """
    u1, u2 = kanayama_control(x, y, theta, v, omega, x_r, y_r, theta_r, v_r, omega_r, law)
    return u1, u2, 0.0
