"""The position law in the paper's matrix form: the deliberate second form, a test oracle.

The simulator evaluates the surfaces (17), (32) and the laws (20), (33) as compiled scalar
formulas (:mod:`polarsmc.laws.sliding`).  This module writes the same law as the paper
writes it, with the matrices ``M`` (15), ``N`` (32) and their rates, ``g`` as ``M`` applied to
the switching vector, and the exact reading's 2x2 system solved by ``numpy.linalg``; also
the repaired controller's (``Options(controller="repaired")``: its ``k0``, the smoothed
``h(s_theta)``, always solved).  It is
slower and divides by ``rho_c``; it exists so that the compiled law can be tested against an
independent derivation (``tests/test_laws.py``), and both against sympy
(``tests/test_symbolic.py``).  The small compiled building blocks (the kinematics, the
switch, the angle wrap) are shared: they are tested on their own.
"""

from __future__ import annotations

import numpy as np

from ..base.enums import Derivative, Signum
from ..model.kinematics import M_dot, M_matrix, N_dot, N_matrix, polar_rates, wrap_angle
from ..sim.packing import law_gains
from ..sim.params import Options
from ..sim.registry import spec
from ..model.reference import reference_accelerations, reference_rates
from ..laws.surfaces import abs_smooth, switch, switch_rate

__all__ = ["tracking_errors", "surface", "g_vector", "determinant", "position_law"]

_switch = np.vectorize(switch, otypes=[float])


def _codes(options):
    return Signum.from_name(options.signum), options.boundary_layer


def _weight(gains, options):
    """``(k0, w)``: the weight of ``|s_theta|`` and the width of its smoothing ``h`` (0:
    ``|s_theta|`` itself), the paper's or the repaired controller's, as the compiled law
    takes them (:func:`~polarsmc.sim.packing.law_gains`)."""
    lg = law_gains(gains, options)
    return lg.k0, lg.w_theta


def tracking_errors(q_c, q_r):
    """Errors (13) as an array ``q_c - q_r`` with the two angles wrapped."""
    e = np.asarray(q_c, dtype=float) - np.asarray(q_r, dtype=float)
    return np.array([e[0], wrap_angle(e[1]), wrap_angle(e[2])])


def _matrix(q, kind):
    return M_matrix(*q) if kind == "M" else N_matrix(*q)


def surface(q_c, e, e_dot, gains, options=Options(), kind="M"):
    """Surface (17) (``kind="M"``) or (32) (``kind="N"``) as ``M(q_c)`` times a vector.

    Needs ``rho_c > 0``: the second entry of the vector divides by ``rho_c``.  With
    ``Options(controller="repaired")``, its ``k0`` and ``h(s_theta)`` for ``|s_theta|``.
    """
    signum, width = _codes(options)
    k0, w_theta = _weight(gains, options)
    s_rho, s_phi, s_theta = np.asarray(e_dot, float) + np.array(
        [gains.k1, gains.k2, gains.k3]) * np.asarray(e, float)
    h = abs_smooth(s_theta, w_theta)[0]
    vec = np.array([
        s_rho + k0 * switch(e[0], signum, width) * h,
        s_phi + k0 / q_c[0] * switch(e[1], signum, width) * h,
        s_theta,
    ])
    return _matrix(q_c, kind) @ vec


def g_vector(q_c, e, options=Options(), kind="M"):
    """``g`` with ``s = M(q_c)(e_dot + K e) + k0 |s_theta| g``: ``M(q_c)`` applied to
    ``(sgn rho_e, sgn(phi_e) / rho_c, 0)``.  Takes arrays of states (``rho_c > 0``)."""
    signum, width = _codes(options)
    q_c = [np.asarray(x, float) for x in q_c]
    vec = np.array([_switch(e[0], signum, width), _switch(e[1], signum, width) / q_c[0],
                    np.zeros_like(q_c[0])])
    return np.einsum("ij...,j...->i...", _matrix(q_c, kind), vec)


def determinant(q_c, e, s_theta, gains, options=Options(), kind="M"):
    """Determinant of ``I + k0 sgn(s_theta) g e_2^T``, the exact reading's system matrix,
    by ``numpy.linalg.det``; takes arrays of states (the repaired controller: its ``k0``
    and ``h'(s_theta)`` for ``sgn(s_theta)``)."""
    g = g_vector(q_c, e, options, kind)
    k0, w_theta = _weight(gains, options)
    slope = np.vectorize(lambda x: abs_smooth(x, w_theta)[1], otypes=[float])
    scale = k0 * slope(s_theta)
    A = np.zeros(np.shape(g[0]) + (2, 2))
    A[..., 0, 0] = 1.0
    A[..., 0, 1] = scale * g[0]
    A[..., 1, 1] = 1.0 + scale * g[1]
    return np.linalg.det(A)


def position_law(q_c, z_c, q_r, z_r, gains, options=Options(), kind="M"):
    """Position-controller input in matrix form: law (20) with surface (17) (``kind="M"``),
    or the reconstructed law (33) with (32) (``kind="N"``).

    Returns ``(u, s, det)``.  With ``options.derivative == "exact"`` the ``omega_c_dot``
    inside ``d/dt |s_theta|`` is the unknown ``u2`` and ``(I + k0 sgn(s_theta) g e_2^T) u = r``
    is solved; the disturbance, being unknown, is left out.  ``Options(controller=
    "repaired")``: its ``k0``, ``h(s_theta)`` and ``h'`` for ``|s_theta|`` and
    ``sgn(s_theta)``, always solved exactly.
    """
    signum, width = _codes(options)
    k0, w_theta = _weight(gains, options)
    q_c = np.asarray(q_c, float)
    q_r = np.asarray(q_r, float)
    rho_t = max(q_c[0], options.rho_eps)
    qc_dot = np.array(polar_rates(rho_t, q_c[1], q_c[2], z_c[0], z_c[1]))
    qr_dot = np.array(reference_rates(*q_r, *z_r))
    qr_ddot = np.array(reference_accelerations(*q_r, *z_r))
    e = tracking_errors(q_c, q_r)
    e_dot = qc_dot - qr_dot
    K = np.array([gains.k1, gains.k2, gains.k3])
    dot = M_dot if kind == "M" else N_dot
    Mc, Mc_dot = _matrix(q_c, kind), dot(q_c, qc_dot)
    Mr, Mr_dot = _matrix(q_r, kind), dot(q_r, qr_dot)
    s = surface(q_c, e, e_dot, gains, options, kind)
    s_theta = e_dot[2] + gains.k3 * e[2]
    # g = Mc w with w = (sgn rho_e, sgn phi_e / rho_c, 0); d/dt g = Mc_dot w + Mc w_dot
    w = np.array([switch(e[0], signum, width), switch(e[1], signum, width) / q_c[0], 0.0])
    w_dot = np.array([switch_rate(e[0], e_dot[0], signum, width),
                      switch_rate(e[1], e_dot[1], signum, width) / q_c[0]
                      - w[1] * qc_dot[0] / q_c[0], 0.0])
    g = Mc @ w
    g_dot = Mc_dot @ w + Mc @ w_dot
    h, h_dash = abs_smooth(s_theta, w_theta)
    bracket_kin = k0 * (h_dash * gains.k3 * e_dot[2] * g + h * g_dot)
    P = np.array([gains.p1, gains.p2])
    Q = np.array([gains.q1, gains.q2])
    # Mr_dot qr_dot + Mr qr_ddot = z_r_dot, zero for piecewise-constant (v_r, omega_r)
    r = (Mc_dot @ (qr_dot - K * e) + Mc @ (qr_ddot - K * e_dot)
         - (Mr_dot @ qr_dot + Mr @ qr_ddot) - bracket_kin
         - Q * s - P * _switch(s, signum, width))
    if Derivative.from_name(spec(options.controller).derivative(options)) \
            == Derivative.KINEMATIC:
        return r, s, 1.0
    A = np.eye(2) + k0 * h_dash * np.outer(g, [0.0, 1.0])
    return np.linalg.solve(A, r), s, float(np.linalg.det(A))
