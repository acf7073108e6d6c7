"""Tracking errors (13), sliding variables (14) and the sliding surfaces (17), (32), (34).

These are the plain NumPy (matrix) forms, written as the paper writes them; the compiled
kernel evaluates the same quantities in expanded scalar form and is tested against them.
"""

from __future__ import annotations

import numpy as np

from .kinematics import M_matrix, N_matrix, wrap_angle

__all__ = ["switch", "switch_rate", "tracking_errors", "sliding_variables", "surface"]


def switch(x, signum: str = "sat", width: float = 0.05):
    """The discontinuity of the laws: ``sgn(x)``, or ``sat(x / width)`` when ``signum="sat"``.

    Examples
    --------
    >>> float(switch(0.025, "sat", 0.05)), float(switch(0.01, "sign"))
    (0.5, 1.0)
    """
    if signum == "sign":
        return np.sign(x)
    return np.clip(x / width, -1.0, 1.0)


def switch_rate(x, x_dot, signum: str = "sat", width: float = 0.05):
    """Time derivative of :func:`switch` along ``x(t)`` (zero for the signum, off ``x = 0``)."""
    if signum == "sign":
        return 0.0 * x
    return np.where(np.abs(x) < width, x_dot / width, 0.0)


def tracking_errors(q_c, q_r, wrap: bool = True):
    """Tracking errors (13): ``(rho_e, phi_e, theta_e) = q_c - q_r``.

    With ``wrap=True`` (what the controllers use) the two angle errors are wrapped into
    (-pi, pi], so that a whole turn is not an error.
    """
    e = np.asarray(q_c, dtype=float) - np.asarray(q_r, dtype=float)
    if wrap:
        e = np.array([e[0], wrap_angle(e[1]), wrap_angle(e[2])])
    return e


def sliding_variables(e, e_dot, k1, k2, k3):
    """Sliding variables (14): ``s_rho, s_phi, s_theta = e_dot + diag(k1, k2, k3) e``."""
    return np.asarray(e_dot, dtype=float) + np.array([k1, k2, k3]) * np.asarray(e, dtype=float)


def surface(q_c, e, e_dot, gains, *, kind: str = "M", signum: str = "sat", width: float = 0.05):
    """Sliding surface (17) (``kind="M"``), (32) (``kind="N"``) or (34) (``kind="heading"``).

    ``q_c`` is the robot's posture, ``e`` and ``e_dot`` the errors (13) and their rates.  For
    ``kind="M"``/``"N"`` it needs ``rho_c > 0`` (the matrix form divides by ``rho_c``; the
    kernel's expanded form does not).  For ``"heading"`` the gain is ``gains.k3_heading``.
    """
    if kind == "heading":
        s_theta = e_dot[2] + gains.k3_heading * e[2]
        return np.array([0.0, s_theta])
    s_rho, s_phi, s_theta = sliding_variables(e, e_dot, gains.k1, gains.k2, gains.k3)
    rho_c = q_c[0]
    vec = np.array([
        s_rho + gains.k0 * switch(e[0], signum, width) * abs(s_theta),
        s_phi + gains.k0 / rho_c * switch(e[1], signum, width) * abs(s_theta),
        s_theta,
    ])
    mat = M_matrix(*q_c) if kind == "M" else N_matrix(*q_c)
    return mat @ vec
