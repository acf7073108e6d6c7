"""A classical baseline to compare with: Kanayama et al.'s tracking law.

:cite:t:`kanayama1990` track a reference robot with the errors expressed in the robot's
frame.  On the velocity-level plant (22) we add a first-order velocity loop,
``u = kv (z_k - z)``, so both controllers drive the same plant with the same inputs.  The
compiled kernel evaluates the same formulas (``kernel.kanayama_control``); select it with
``Options(controller="kanayama")``.
"""

from __future__ import annotations

import numpy as np

from .kinematics import wrap_angle
from .params import Kanayama

__all__ = ["robot_frame_errors", "kanayama_law"]


def robot_frame_errors(x, y, theta, x_r, y_r, theta_r):
    """Position error rotated into the robot's frame, and the heading error (wrapped).

    Examples
    --------
    >>> [round(float(e), 12) for e in robot_frame_errors(0, 0, np.pi / 2, 0, 1, np.pi / 2)]
    [1.0, 0.0, 0.0]
    """
    dx, dy = x_r - x, y_r - y
    c, s = np.cos(theta), np.sin(theta)
    return c * dx + s * dy, -s * dx + c * dy, wrap_angle(theta_r - theta)


def kanayama_law(x, y, theta, v, omega, x_r, y_r, theta_r, v_r, omega_r, gains: Kanayama):
    """Velocity-level input ``(u1, u2)`` of the baseline.

    ``v_k = v_r cos e_theta + kx e_x``, ``omega_k = omega_r + v_r (ky e_y + kth sin e_theta)``,
    ``u = kv (z_k - z)``.
    """
    e_x, e_y, e_th = robot_frame_errors(x, y, theta, x_r, y_r, theta_r)
    v_k = v_r * np.cos(e_th) + gains.kx * e_x
    omega_k = omega_r + v_r * (gains.ky * e_y + gains.kth * np.sin(e_th))
    return gains.kv * (v_k - v), gains.kv * (omega_k - omega)
