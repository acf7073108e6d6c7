"""A classical baseline to compare with: Kanayama et al.'s tracking law.

:cite:t:`kanayama1990` track a reference robot with the errors expressed in the robot's
frame.  On the velocity-level plant (22) we add a first-order velocity loop,
``u = kv (z_k - z)``, so both controllers drive the same plant with the same inputs.
Select it with ``Options(controller="kanayama")``; the simulator's loop calls
:func:`kanayama_control`.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .kinematics import wrap_angle

__all__ = ["robot_frame_errors", "kanayama_control"]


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
def kanayama_control(x, y, theta, v, omega, x_r, y_r, theta_r, v_r, omega_r, opt):
    """Velocity-level input ``(u1, u2)`` of the baseline.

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
    return opt.kv * (v_k - v), opt.kv * (omega_k - omega)
