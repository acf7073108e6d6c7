"""Tracking errors (13), sliding variables (14) and the sliding surfaces (17), (32), (34).

Compiled scalar functions, one formula per line with the paper's symbols; the simulator's
loop, the tests and the book call these same definitions.  The matrix form of (17)/(32),
``s = M(q_c) [...]``, is kept apart as the test oracle in :mod:`polarsmc.oracles.matrix_form`.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..base.enums import Signum
from ..model.kinematics import wrap_angle

__all__ = ["sgn", "abs_smooth", "switch", "switch_rate", "tracking_errors", "sliding_variable",
           "position_surface", "heading_surface"]


@njit(cache=True)
def sgn(x):
    """The signum: -1, 0 or 1 as a float.

    Examples
    --------
    >>> sgn(-0.3), sgn(0.0), sgn(2.0)
    (-1.0, 0.0, 1.0)
    """
    return (x > 0.0) - (x < 0.0) + 0.0


@njit(cache=True)
def abs_smooth(x, width):
    """``|x|`` of the surfaces (17)/(32), or its smoothing ``h``, with its derivative:
    ``(h, h')``.

    ``width <= 0`` gives the paper's ``(|x|, sgn x)``.  For ``width = w > 0``, ``h``
    equals ``|x|`` for ``|x| >= w`` and is ``x^2 / (2 w) + w / 2`` inside (the Huber
    function), so ``h' = sat(x / w)``: continuous, with ``|h'| <= 1`` (the repaired
    controller's ``Repaired.smooth_width``).  ``x sat(x / w)`` would not do: its slope
    ``2 x / w`` reaches 2 at ``|x| = w`` and jumps to 1 there.

    Parameters
    ----------
    x : float
        Argument (``s_theta``).
    width : float
        Width of the quadratic band; 0 for ``|x|``.

    Returns
    -------
    tuple of float
        ``(h, h')``.

    Examples
    --------
    >>> abs_smooth(-0.3, 0.0), abs_smooth(0.025, 0.05), abs_smooth(-0.2, 0.05)
    ((0.3, -1.0), (0.03125, 0.5), (0.2, -1.0))
    """
    if width <= 0.0 or abs(x) >= width:
        return abs(x), sgn(x)
    return 0.5 * (x * x / width + width), x / width


@njit(cache=True)
def switch(x, signum, width):
    """The discontinuity of the laws: ``sgn(x)``, or ``sat(x / width)`` for ``Signum.SAT``.

    Parameters
    ----------
    x : float
        Argument.
    signum : int
        :class:`~polarsmc.base.enums.Signum` code.
    width : float
        Boundary-layer width of the saturation.

    Returns
    -------
    float

    Examples
    --------
    >>> switch(0.025, Signum.SAT, 0.05), switch(0.01, Signum.SIGN, 0.05)
    (0.5, 1.0)
    """
    if signum == Signum.SIGN:
        return sgn(x)
    r = x / width
    return min(1.0, max(-1.0, r))


@njit(cache=True)
def switch_rate(x, x_dot, signum, width):
    """Time derivative of :func:`switch` along ``x(t)`` (zero for the signum, off ``x = 0``).

    Parameters
    ----------
    x, x_dot : float
        Argument and its rate.
    signum : int
        :class:`~polarsmc.base.enums.Signum` code.
    width : float
        Boundary-layer width.

    Returns
    -------
    float
    """
    if signum == Signum.SIGN or abs(x) >= width:
        return 0.0
    return x_dot / width


@njit(cache=True)
def tracking_errors(rho_c, phi_c, theta_c, rho_r, phi_r, theta_r):
    """Tracking errors (13), ``(rho_e, phi_e, theta_e) = q_c - q_r``, angles wrapped.

    The two angle errors are wrapped into (-pi, pi], so that a whole turn is not an error
    (a choice the paper does not discuss).

    Parameters
    ----------
    rho_c, phi_c, theta_c : float
        Robot posture.
    rho_r, phi_r, theta_r : float
        Reference posture.

    Returns
    -------
    tuple of float
    """
    rho_e = rho_c - rho_r
    phi_e = wrap_angle(phi_c - phi_r)
    theta_e = wrap_angle(theta_c - theta_r)
    return rho_e, phi_e, theta_e


@njit(cache=True)
def sliding_variable(e, e_dot, k):
    """One sliding variable of (14): ``s = e_dot + k e``."""
    return e_dot + k * e


@njit(cache=True)
def position_surface(rho_c, alpha_c, rho_e, phi_e, theta_e, rho_e_dot, phi_e_dot,
                     theta_e_dot, gains, signum, width, row_sign):
    """Surface (17) (``row_sign = 1``) or (32) (``row_sign = -1``), expanded.

    Multiplying out ``M(q_c)`` against the bracketed vector, the ``k0 / rho_c`` of its second
    entry meets the ``rho_c`` of M's second column, so the expanded form never divides by
    ``rho_c`` (Remark 1).

    Parameters
    ----------
    rho_c, alpha_c : float
        Robot distance and ``alpha_c = phi_c - theta_c``.
    rho_e, phi_e, theta_e : float
        Errors (13).
    rho_e_dot, phi_e_dot, theta_e_dot : float
        Their rates.
    gains : LawGains
        Uses ``k0, k1, k2, k3`` and ``w_theta`` (``|s_theta|``, or its smoothing
        :func:`abs_smooth`).
    signum : int
        :class:`~polarsmc.base.enums.Signum` code.
    width : float
        Boundary-layer width.
    row_sign : float
        1 for M, -1 for N (N negates the first two entries of M's second row).

    Returns
    -------
    tuple of float
        ``(s1, s2, s_theta)``.
    """
    c = np.cos(alpha_c)
    s = np.sin(alpha_c)
    s_rho = sliding_variable(rho_e, rho_e_dot, gains.k1)
    rho_s_phi = rho_c * sliding_variable(phi_e, phi_e_dot, gains.k2)
    s_theta = sliding_variable(theta_e, theta_e_dot, gains.k3)
    abs_st = abs_smooth(s_theta, gains.w_theta)[0]   # |s_theta| (17), or smoothed
    sig_rho = switch(rho_e, signum, width)
    sig_phi = switch(phi_e, signum, width)
    a = s_rho + gains.k0 * sig_rho * abs_st       # first entry of the bracketed vector
    b = rho_s_phi + gains.k0 * sig_phi * abs_st   # rho_c times its second entry
    s1 = c * a - s * b
    s2 = row_sign * (s * a + c * b) + s_theta
    return s1, s2, s_theta


@njit(cache=True)
def heading_surface(theta_e, theta_e_dot, k3_heading):
    """Surface (34): ``s = (0, s_theta)`` with its own gain; returns ``s_theta``."""
    return sliding_variable(theta_e, theta_e_dot, k3_heading)
