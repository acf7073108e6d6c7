"""Unicycle kinematics in Cartesian (10) and polar (11) coordinates, and the matrices M, N.

The rates and the angle wrap are compiled with numba and are the only definitions of these
formulas: the simulator's loop, the laws, the tests and the book all call them (a numba
function is callable from Python too).  ``M``, ``N`` and their rates are the matrix form
used by the test oracle :mod:`polarsmc.oracles.matrix_form` and by the book's derivations.
"""

from __future__ import annotations

import numpy as np
from numba import njit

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


@njit(cache=True)
def wrap_angle(a):
    """Wrap an angle (rad) into the half-open interval (-pi, pi].

    The project's one angle-wrapping helper, compiled; it takes a float or an array.

    Parameters
    ----------
    a : float or ndarray
        Angle(s) in rad.

    Returns
    -------
    float or ndarray
        ``a`` plus the multiple of 2 pi that puts it in (-pi, pi].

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
    if isinstance(a, float):
        r = np.pi - a
        if 0.0 <= r < 2.0 * np.pi:    # np.mod(r, 2 pi) is r here, exactly: no fmod call
            return np.pi - r
    return np.pi - np.mod(np.pi - a, 2.0 * np.pi)


@njit(cache=True)
def cartesian_rates(x, y, theta, v, omega):
    """Unicycle kinematics in Cartesian coordinates, equation (10).

    Parameters
    ----------
    x, y : float
        Position (m); they do not enter, and are accepted so that the signature matches
        :func:`polar_rates`.
    theta : float
        Heading (rad).
    v, omega : float
        Linear (m/s) and angular (rad/s) velocity.

    Returns
    -------
    tuple of float
        ``(x_dot, y_dot, theta_dot)``.
    """
    return v * np.cos(theta), v * np.sin(theta), omega


@njit(cache=True)
def polar_rates(rho, phi, theta, v, omega):
    """Unicycle kinematics in polar coordinates, equation (11) (and (12) for the reference).

    Parameters
    ----------
    rho, phi, theta : float
        Posture: distance from the origin (m), polar angle and heading (rad); ``rho > 0``.
    v, omega : float
        Linear (m/s) and angular (rad/s) velocity.

    Returns
    -------
    tuple of float
        ``(rho_dot, phi_dot, theta_dot)``; singular at ``rho = 0``.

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
    phi = np.where(rho > 0.0, ref + wrap_angle(np.asarray(phi - ref, dtype=float)), ref)
    if np.ndim(phi) == 0:
        phi = float(phi)
    return rho, phi, theta


def M_matrix(m1, m2, m3):
    """The 2x3 matrix M of (15)-(16), for which ``M(q) q_dot = z``.

    With array arguments the result has shape ``(2, 3) + shape``.
    """
    m1, c, s = np.broadcast_arrays(*(np.asarray(x, float) for x in
                                     (m1, np.cos(m2 - m3), np.sin(m2 - m3))))
    return np.array([[c, -m1 * s, np.zeros_like(c)], [s, m1 * c, np.ones_like(c)]])


#: N is M with the first two entries of its second row negated (compare (15) and (32)).
_N_SIGNS = np.array([[1.0, 1.0, 1.0], [-1.0, -1.0, 1.0]])


def _signs(a):
    return _N_SIGNS.reshape((2, 3) + (1,) * (np.ndim(a) - 2))


def N_matrix(m1, m2, m3):
    """The 2x3 matrix N of (32), the v_r < 0 counterpart of M (also ``N(q) q_dot = z``)."""
    M = M_matrix(m1, m2, m3)
    return _signs(M) * M


def M_dot(m, m_dot):
    """Time derivative of :func:`M_matrix` along ``m(t)`` with rate ``m_dot``."""
    m1, m2, m3 = m
    d1, d2, d3 = m_dot
    c, s = np.cos(m2 - m3), np.sin(m2 - m3)
    a = d2 - d3
    return np.array([[-s * a, -d1 * s - m1 * c * a, 0.0], [c * a, d1 * c - m1 * s * a, 0.0]])


def N_dot(m, m_dot):
    """Time derivative of :func:`N_matrix` along ``m(t)`` with rate ``m_dot``."""
    Md = M_dot(m, m_dot)
    return _signs(Md) * Md
