"""The velocity-surface controller's proof pieces in sympy, and two independent forms of
its ``z_d_dot`` (:mod:`polarsmc.laws.velocity`).

* :func:`kanayama_lyapunov`: Kanayama et al.'s ``V = (e_x^2 + e_y^2) / 2 + (1 - cos
  e_theta) / ky`` differentiated along the error kinematics with ``z = z_d + s``;
  :func:`kanayama_decrease` states the identity ``V_dot = -kx e_x^2 - (kth / ky) c(v_r)
  sin^2 e_theta - e_x s1 - sin(e_theta) s2 / ky`` and returns the residual sympy leaves,
  with ``c(v_r) = |v_r|`` for the law the controller uses and ``c(v_r) = v_r`` for
  Kanayama's own.
* :func:`aicardi_lyapunov`, :func:`aicardi_decrease`: the same for Aicardi et al.'s
  ``V = (e^2 + alpha^2 + h theta^2) / 2``.
* :func:`reaching_decrease`: ``d/dt |s|^2 / 2 = -s^T Q s - s^T P sat(s) - s^T f`` and
  the bound it gives.
* :func:`symbolic_rates`: ``z_d_dot`` by sympy's differentiation of ``z_d`` written
  in Cartesian coordinates, lambdified; :func:`difference_rates`: a central difference
  of the compiled ``z_d`` along the exact flow of the kinematics.  Neither uses the
  law's own rates (:func:`~polarsmc.laws.velocity.desired_rates`).

Needs sympy (the ``book`` extra).
"""

from __future__ import annotations

import numpy as np

from ..laws.velocity import desired_velocities
from ..model.reference import reference_step

__all__ = ["kanayama_lyapunov", "kanayama_decrease", "aicardi_lyapunov",
           "aicardi_decrease", "reaching_decrease", "symbolic_rates", "difference_rates"]


def kanayama_lyapunov(heading: str = "abs"):
    """``V`` and ``V_dot`` of Kanayama et al.'s law with ``z = z_d + s``, in sympy.

    Parameters
    ----------
    heading : {"abs", "signed", "turn"}
        ``"abs"``: the heading term ``kth |v_r| sin e_theta`` (the controller's tracking
        law); ``"signed"``: Kanayama's own ``kth v_r sin e_theta``; ``"turn"``: a gain
        ``k_turn > 0`` of its own, ``k_turn sin e_theta`` (Table I's heading row, where
        ``v_r = omega_r = 0`` and ``k_turn = k3_heading``; the identity holds for any
        ``v_r``, ``omega_r``).

    Returns
    -------
    tuple
        ``(symbols, V, V_dot)``; ``symbols`` is a dict of the sympy symbols by name
        (``e_x, e_y, e_theta, v_r, omega_r, kx, ky, kth, k_turn, s1, s2``).
    """
    import sympy as sp

    e_x, e_y, e_th, v_r, w_r, s1, s2 = sp.symbols("e_x e_y e_theta v_r omega_r s1 s2",
                                                  real=True)
    kx, ky, kth, k_turn = sp.symbols("kx ky kth k_turn", positive=True)
    gains = {"abs": kth * sp.Abs(v_r), "signed": kth * v_r, "turn": k_turn}
    if heading not in gains:
        raise ValueError(f"heading must be 'abs', 'signed' or 'turn', got {heading!r}")
    v_d = v_r * sp.cos(e_th) + kx * e_x
    w_d = w_r + ky * v_r * e_y + gains[heading] * sp.sin(e_th)
    v, w = v_d + s1, w_d + s2
    e_x_dot = w * e_y - v + v_r * sp.cos(e_th)
    e_y_dot = -w * e_x + v_r * sp.sin(e_th)
    e_th_dot = w_r - w
    V = (e_x ** 2 + e_y ** 2) / 2 + (1 - sp.cos(e_th)) / ky
    V_dot = (sp.diff(V, e_x) * e_x_dot + sp.diff(V, e_y) * e_y_dot
             + sp.diff(V, e_th) * e_th_dot)
    names = dict(e_x=e_x, e_y=e_y, e_theta=e_th, v_r=v_r, omega_r=w_r, kx=kx, ky=ky,
                 kth=kth, k_turn=k_turn, s1=s1, s2=s2)
    return names, V, V_dot


def kanayama_decrease(heading: str = "abs"):
    """The residual of ``V_dot = -kx e_x^2 - (K / ky) sin^2 e_theta - e_x s1 -
    sin(e_theta) s2 / ky`` with ``K = kth |v_r|`` (``heading="abs"``), ``kth v_r``
    (``"signed"``) or ``k_turn`` (``"turn"``).

    Parameters
    ----------
    heading : {"abs", "signed", "turn"}
        As in :func:`kanayama_lyapunov`.

    Returns
    -------
    tuple
        ``(claimed, residual)``: the claimed ``V_dot`` and ``simplify(V_dot - claimed)``
        (0 where the identity holds).

    Examples
    --------
    >>> kanayama_decrease("abs")[1]
    0
    """
    import sympy as sp

    n, _, V_dot = kanayama_lyapunov(heading)
    K = {"abs": n["kth"] * sp.Abs(n["v_r"]), "signed": n["kth"] * n["v_r"],
         "turn": n["k_turn"]}[heading]
    claimed = (-n["kx"] * n["e_x"] ** 2
               - K / n["ky"] * sp.sin(n["e_theta"]) ** 2
               - n["e_x"] * n["s1"] - sp.sin(n["e_theta"]) * n["s2"] / n["ky"])
    return claimed, sp.simplify(sp.expand(V_dot - claimed))


def aicardi_lyapunov():
    """``V`` and ``V_dot`` of Aicardi et al.'s law with ``z = z_d + s``, in sympy.

    Returns
    -------
    tuple
        ``(symbols, V, V_dot)``; ``symbols`` by name (``e, alpha, theta, gamma, k, h,
        s1, s2``).
    """
    import sympy as sp

    e, gamma, k, h = sp.symbols("e gamma k h", positive=True)
    alpha, theta, s1, s2 = sp.symbols("alpha theta s1 s2", real=True)
    v = gamma * sp.cos(alpha) * e + s1
    w = k * alpha + gamma * sp.cos(alpha) * sp.sin(alpha) / alpha * (alpha + h * theta) + s2
    e_dot = -v * sp.cos(alpha)
    theta_dot = v * sp.sin(alpha) / e
    alpha_dot = -w + theta_dot
    V = (e ** 2 + alpha ** 2 + h * theta ** 2) / 2
    V_dot = (sp.diff(V, e) * e_dot + sp.diff(V, alpha) * alpha_dot
             + sp.diff(V, theta) * theta_dot)
    names = dict(e=e, alpha=alpha, theta=theta, gamma=gamma, k=k, h=h, s1=s1, s2=s2)
    return names, V, V_dot


def aicardi_decrease():
    """The residual of ``V_dot = -gamma cos^2(alpha) e^2 - k alpha^2 + s1 (-e cos(alpha)
    + (alpha + h theta) sin(alpha) / e) - alpha s2``.

    Returns
    -------
    tuple
        ``(claimed, residual)``.

    Examples
    --------
    >>> aicardi_decrease()[1]
    0
    """
    import sympy as sp

    n, _, V_dot = aicardi_lyapunov()
    e, a, th = n["e"], n["alpha"], n["theta"]
    claimed = (-n["gamma"] * sp.cos(a) ** 2 * e ** 2 - n["k"] * a ** 2
               + n["s1"] * (-e * sp.cos(a) + (a + n["h"] * th) * sp.sin(a) / e)
               - a * n["s2"])
    return claimed, sp.simplify(sp.expand(V_dot - claimed))


def reaching_decrease():
    """``d/dt |s|^2 / 2`` along ``s_dot = -Q s - P sat(s) - f`` outside the layer
    (``sat(s_i) = sgn(s_i)``), against the bound ``-sum q_i s_i^2 - sum (p_i - fm_i)
    |s_i|`` for ``|f_i| <= fm_i``.

    Returns
    -------
    tuple
        ``(rate, slack)``: the sympy rate with ``sgn(s_i) s_i = |s_i|``, and ``bound -
        rate`` written as ``sum (fm_i |s_i| + f_i s_i)``, a sum of terms each >= 0 for
        ``|f_i| <= fm_i``.

    Examples
    --------
    >>> rate, slack = reaching_decrease()
    >>> str(slack)
    'f1*s1 + f2*s2 + fm1*Abs(s1) + fm2*Abs(s2)'
    """
    import sympy as sp

    s1, s2, f1, f2 = sp.symbols("s1 s2 f1 f2", real=True)
    q1, q2, p1, p2, fm1, fm2 = sp.symbols("q1 q2 p1 p2 fm1 fm2", positive=True)
    s_dot = (-q1 * s1 - p1 * sp.sign(s1) - f1, -q2 * s2 - p2 * sp.sign(s2) - f2)
    rate = sp.expand(s1 * s_dot[0] + s2 * s_dot[1]).subs(
        {s1 * sp.sign(s1): sp.Abs(s1), s2 * sp.sign(s2): sp.Abs(s2)})
    bound = -q1 * s1 ** 2 - q2 * s2 ** 2 - (p1 - fm1) * sp.Abs(s1) - (p2 - fm2) * sp.Abs(s2)
    return rate, sp.expand(bound - rate)


def symbolic_rates():
    """``z_d_dot`` of both kinematic laws by sympy's differentiation of ``z_d`` in
    Cartesian coordinates along (10), (12) (the reference's velocities constant).

    Returns
    -------
    tuple of callable
        ``(kanayama, aicardi)``: ``kanayama(x, y, theta, v, omega, x_r, y_r, theta_r,
        v_r, omega_r, kx, ky, k_turn)`` (the heading gain ``k_turn``, constant:
        ``kth |v_r|`` or ``k3_heading``) and ``aicardi(x, y, theta, v, omega, x_r, y_r,
        theta_r, gamma, k, h)``, each returning ``(v_d_dot, omega_d_dot)`` (numpy;
        Aicardi's away from the goal and from ``alpha = 0``, where ``sin(alpha) /
        alpha`` is written as it stands).
    """
    import sympy as sp

    x, y, th, v, w, x_r, y_r, th_r, v_r, w_r = sp.symbols(
        "x y theta v omega x_r y_r theta_r v_r omega_r", real=True)
    kx, ky, k_turn, gamma, k, h = sp.symbols("kx ky k_turn gamma k h", positive=True)
    flow = {x: v * sp.cos(th), y: v * sp.sin(th), th: w,
            x_r: v_r * sp.cos(th_r), y_r: v_r * sp.sin(th_r), th_r: w_r}

    def rate(expr):
        return sum(sp.diff(expr, q) * q_dot for q, q_dot in flow.items())

    e_x = sp.cos(th) * (x_r - x) + sp.sin(th) * (y_r - y)
    e_y = -sp.sin(th) * (x_r - x) + sp.cos(th) * (y_r - y)
    e_th = th_r - th
    kan = (v_r * sp.cos(e_th) + kx * e_x,
           w_r + ky * v_r * e_y + k_turn * sp.sin(e_th))
    args = (x, y, th, v, w, x_r, y_r, th_r, v_r, w_r, kx, ky, k_turn)
    kanayama = sp.lambdify(args, [rate(z) for z in kan], "numpy")

    x_g = sp.cos(th_r) * (x - x_r) + sp.sin(th_r) * (y - y_r)
    y_g = -sp.sin(th_r) * (x - x_r) + sp.cos(th_r) * (y - y_r)
    e = sp.sqrt(x_g ** 2 + y_g ** 2)
    theta_a = sp.atan2(-y_g, -x_g)
    turn = theta_a - (th - th_r)
    alpha = sp.atan2(sp.sin(turn), sp.cos(turn))      # wrapped as the law wraps it
    aic = (gamma * sp.cos(alpha) * e,
           k * alpha + gamma * sp.cos(alpha) * sp.sin(alpha) / alpha * (alpha + h * theta_a))
    still = {v_r: 0, w_r: 0}
    args = (x, y, th, v, w, x_r, y_r, th_r, gamma, k, h)
    aicardi = sp.lambdify(args, [rate(z).subs(still) for z in aic], "numpy")
    return kanayama, aicardi


def difference_rates(x, y, theta, v, omega, x_r, y_r, theta_r, v_r, omega_r, law,
                     still_speed=1e-9, step=1e-5, turning=0.0):
    """``z_d_dot`` as a central difference of the compiled ``z_d``
    (:func:`~polarsmc.laws.velocity.desired_velocities`) along the exact flow of the
    kinematics, robot and reference each on its arc for ``+-step``.

    Parameters
    ----------
    x, y, theta, v, omega : float
        Robot posture and velocities.
    x_r, y_r, theta_r, v_r, omega_r : float
        Reference posture and velocities.
    law : ndarray of float
        ``KernelOptions.law`` of the velocity controller.
    still_speed : float
        As in :func:`~polarsmc.laws.velocity.desired_velocities`.
    step : float
        Half-width of the difference (s).
    turning : float
        As in :func:`~polarsmc.laws.velocity.desired_velocities`.

    Returns
    -------
    ndarray
        ``(v_d_dot, omega_d_dot)``, with an error of order ``step^2``.

    Examples
    --------
    >>> from polarsmc.sim.packing import kernel_options
    >>> from polarsmc.sim.params import Options
    >>> law = kernel_options(Options(controller="velocity")).law
    >>> difference_rates(0, 0, 0, 1.0, 0, 0, 0, 0, 1.0, 0, law).round(9).tolist()
    [0.0, 0.0]
    """
    def z_d(h):
        q = reference_step(x, y, theta, v, omega, h)
        q_r = reference_step(x_r, y_r, theta_r, v_r, omega_r, h)
        return np.array(desired_velocities(*q, *q_r, v_r, omega_r, law, still_speed,
                                           turning))

    return (z_d(step) - z_d(-step)) / (2.0 * step)
