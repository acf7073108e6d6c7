"""Unicycle kinematics in Cartesian (10) and polar (11) coordinates, and the matrices M, N.

Every function here is a pure function of its arguments, written with scalar-friendly
NumPy operations so that it works on floats and on arrays alike.  The compiled simulator
(:mod:`polarsmc.kernel`) re-implements the same formulas in scalar form and is tested
against these.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "wrap_angle",
    "cartesian_rates",
    "polar_rates",
    "polar_to_cartesian",
    "cartesian_to_polar",
    "M_matrix",
    "N_matrix",
    "M_dot",
    "N_dot",
]


def wrap_angle(a):
    """Wrap an angle (rad) into the half-open interval (-pi, pi].

    The project's one angle-wrapping helper; the compiled kernel compiles this same
    function with numba.

    Examples
    --------
    >>> float(wrap_angle(np.pi))
    3.141592653589793
    >>> float(wrap_angle(-np.pi))
    3.141592653589793
    >>> float(wrap_angle(3 * np.pi / 2))
    -1.5707963267948966
    >>> wrap_angle(np.array([0.0, 2 * np.pi, -0.5])).round(12).tolist()
    [0.0, 0.0, -0.5]
    """
    return np.pi - np.mod(np.pi - a, 2.0 * np.pi)


def cartesian_rates(x, y, theta, v, omega):
    """Unicycle kinematics in Cartesian coordinates, equation (10).

    Returns ``(x_dot, y_dot, theta_dot)``.  The position does not enter; ``x`` and ``y``
    are accepted so that the signature matches :func:`polar_rates`.
    """
    return v * np.cos(theta), v * np.sin(theta), omega + 0.0 * (x + y)


def polar_rates(rho, phi, theta, v, omega):
    """Unicycle kinematics in polar coordinates, equation (11).

    Returns ``(rho_dot, phi_dot, theta_dot)``; singular at ``rho = 0``.

    Examples
    --------
    A robot at (1, 0) heading along +y turns about the origin at unit rate:

    >>> [round(float(r), 12) for r in polar_rates(1.0, 0.0, np.pi / 2, 1.0, 0.0)]
    [0.0, 1.0, 0.0]
    """
    alpha = phi - theta
    return v * np.cos(alpha), -v * np.sin(alpha) / rho, omega


def polar_to_cartesian(rho, phi, theta):
    """Posture ``(rho, phi, theta)`` to ``(x, y, theta)``; theta is unchanged."""
    return rho * np.cos(phi), rho * np.sin(phi), theta


def cartesian_to_polar(x, y, theta, phi_prev=None):
    """Posture ``(x, y, theta)`` to ``(rho, phi, theta)``.

    ``phi`` is ``atan2(y, x)``; when ``phi_prev`` is given, ``phi`` is the branch closest to it,
    so that a trajectory's polar angle stays continuous.  At ``rho = 0`` the angle is
    undefined and ``phi_prev`` (or, without it, ``theta``: the direction a forward-moving
    robot leaves the origin in) is returned.
    """
    rho = np.hypot(x, y)
    phi = np.arctan2(y, x)
    ref = theta if phi_prev is None else phi_prev
    phi = np.where(rho > 0.0, ref + wrap_angle(phi - ref), ref)
    if np.ndim(phi) == 0:
        phi = float(phi)
    return rho, phi, theta


def M_matrix(m1, m2, m3):
    """The 2x3 matrix M of (15)-(16), for which ``M(q) q_dot = z``."""
    c, s = np.cos(m2 - m3), np.sin(m2 - m3)
    return np.array([[c, -m1 * s, 0.0], [s, m1 * c, 1.0]])


#: N is M with the first two entries of its second row negated (compare (15) and (32)).
_N_SIGNS = np.array([[1.0, 1.0, 1.0], [-1.0, -1.0, 1.0]])


def N_matrix(m1, m2, m3):
    """The 2x3 matrix N of (32), the v_r < 0 counterpart of M (also ``N(q) q_dot = z``)."""
    return _N_SIGNS * M_matrix(m1, m2, m3)


def M_dot(m, m_dot):
    """Time derivative of :func:`M_matrix` along ``m(t)`` with rate ``m_dot``."""
    m1, m2, m3 = m
    d1, d2, d3 = m_dot
    c, s = np.cos(m2 - m3), np.sin(m2 - m3)
    a = d2 - d3
    return np.array([[-s * a, -d1 * s - m1 * c * a, 0.0], [c * a, d1 * c - m1 * s * a, 0.0]])


def N_dot(m, m_dot):
    """Time derivative of :func:`N_matrix` along ``m(t)`` with rate ``m_dot``."""
    return _N_SIGNS * M_dot(m, m_dot)
