"""Actuator bounds (:class:`~polarsmc.sim.params.Actuators`), compiled: the wheel torques (19)
of an input, the input that given torques produce, and the saturation the loop applies
to every controller's input.

The robot's constants come in :class:`~polarsmc.sim.layout.KernelOptions` (``tau_m = r m / 2``,
``tau_i = r I0 / (2 b)``, ``tau_f = r m d / 2``, ``tau_b = b``, ``wheel_r = r``), so that
with ``z_r_dot = 0`` (between the reference's breaks) the computed torque (19) reads

    tau_l = tau_m u1 - tau_i u2 + F_l,    F_l = -tau_f omega^2 - tau_f v omega / b,
    tau_r = tau_m u1 + tau_i u2 + F_r,    F_r = -tau_f omega^2 + tau_f v omega / b,

which is ``H u + F(z)`` of :mod:`polarsmc.model.dynamics` written out, once, in
:func:`~polarsmc.model.dynamics.torque_pair`.
"""

from __future__ import annotations

import math

from numba import njit

from ..model.dynamics import torque_pair

__all__ = ["torques", "input_from_torques", "bounded_rate", "clamp", "actuate",
           "saturated"]


@njit(cache=True)
def torques(v, omega, u1, u2, opt):
    """Wheel torques (19), ``(tau_l, tau_r) = H u + F(z)`` with ``z_r_dot = 0``: the
    formula :func:`polarsmc.model.dynamics.torque_pair` with the robot's constants.

    Parameters
    ----------
    v, omega : float
        Robot velocities ``z = (v_c, omega_c)``.
    u1, u2 : float
        Velocity-level input of (22).
    opt : KernelOptions
        Uses ``tau_m, tau_i, tau_f, tau_b``.

    Returns
    -------
    tuple of float
        ``(tau_l, tau_r)`` (N m).

    Examples
    --------
    >>> from polarsmc.sim.packing import kernel_options
    >>> [round(t, 6) for t in torques(0.0, 0.0, 1.0, 0.0, kernel_options())]
    [0.25, 0.25]
    """
    return torque_pair(v, omega, u1, u2, opt.tau_m, opt.tau_i, opt.tau_f, opt.tau_b)


@njit(cache=True)
def input_from_torques(v, omega, tau_l, tau_r, opt):
    """The input the torques produce, ``u = H^{-1} (tau - F(z))``: (19) solved for ``u``.

    Parameters
    ----------
    v, omega : float
        Robot velocities.
    tau_l, tau_r : float
        Wheel torques (N m).
    opt : KernelOptions
        Uses ``tau_m, tau_i, tau_f, tau_b``.

    Returns
    -------
    tuple of float
        ``(u1, u2)``.

    Examples
    --------
    >>> from polarsmc.sim.packing import kernel_options
    >>> opt = kernel_options()
    >>> [round(u, 12) for u in input_from_torques(0.5, 1.0, *torques(0.5, 1.0, 2.0, -3.0, opt),
    ...                                           opt)]
    [2.0, -3.0]
    """
    f_common = -opt.tau_f * omega * omega
    f_turn = opt.tau_f * v * omega / opt.tau_b
    a_l = tau_l - (f_common - f_turn)
    a_r = tau_r - (f_common + f_turn)
    return 0.5 * (a_l + a_r) / opt.tau_m, 0.5 * (a_r - a_l) / opt.tau_i


@njit(cache=True)
def clamp(x, bound):
    """``x`` clipped to ``[-bound, bound]`` (``bound = inf``: ``x`` itself).

    Parameters
    ----------
    x, bound : float
        Value and bound (> 0).

    Returns
    -------
    float

    Examples
    --------
    >>> clamp(3.0, 2.0), clamp(-3.0, 2.0), clamp(1.5, math.inf)
    (2.0, -2.0, 1.5)
    """
    return min(bound, max(-bound, x))


@njit(cache=True)
def bounded_rate(z, a, bound):
    """The rate of a saturated integrator: ``a``, or 0 where ``|z|`` is at (or beyond)
    ``bound`` and ``a`` pushes it further out.

    The plant's velocities obey it: ``z_dot_i = bounded_rate(z_i, g_i u_i - f_i, bound_i)``
    with ``u`` the applied input, so that nothing (the input, the disturbance) pushes
    ``|v_c|`` or ``|omega_c|`` beyond its bound.  The rate is discontinuous only at the
    bound and only on one side (it is zeroed where it points out), so a trajectory that
    reaches the bound stays on it, exactly, until the rate turns inward: no chattering
    across it.

    Parameters
    ----------
    z : float
        The integrated velocity.
    a : float
        Its rate (acceleration).
    bound : float
        Bound on ``|z|`` (``inf``: none).

    Returns
    -------
    float

    Examples
    --------
    >>> bounded_rate(1.0, 0.5, 1.0), bounded_rate(1.0, -0.5, 1.0), bounded_rate(0.9, 0.5, 1.0)
    (0.0, -0.5, 0.5)
    """
    if abs(z) >= bound and a * z > 0.0:
        return 0.0
    return a


@njit(cache=True)
def actuate(u1, u2, v, omega, opt):
    """The input the actuators deliver for the commanded ``(u1, u2)``
    (:class:`~polarsmc.sim.params.Actuators`).

    In order: the torques (19) are clipped per wheel to ``tau_max`` and the input is the
    one the clipped torques produce; then, if a wheel's angular acceleration
    ``(u1 -+ b u2) / r`` exceeds ``alpha_max``, the input is scaled down so that the
    larger one equals it.  A stage whose bound is slack leaves the input as it was, bit
    for bit.  The bounds on ``|v|`` and ``|omega|`` act on the plant, after this: see
    :func:`bounded_rate`.

    Parameters
    ----------
    u1, u2 : float
        Commanded input.
    v, omega : float
        Robot velocities.
    opt : KernelOptions
            Uses ``tau_max, alpha_max`` (``inf``: no bound) and the robot's constants.

    Returns
    -------
    tuple of float
        ``(u1_applied, u2_applied)``.

    Examples
    --------
    >>> from polarsmc.sim.packing import kernel_options
    >>> from polarsmc.sim.params import Actuators
    >>> opt = kernel_options(actuators=Actuators(torque=5.0))
    >>> actuate(3.0, 0.0, 1.0, 0.0, opt)         # 0.75 N m: within the bound
    (3.0, 0.0)
    >>> [round(u, 12) for u in actuate(30.0, 0.0, 0.0, 0.0, opt)]   # 7.5 N m clipped to 5
    [20.0, 0.0]
    """
    a1 = u1
    a2 = u2
    if opt.tau_max < math.inf:
        tau_l, tau_r = torques(v, omega, a1, a2, opt)
        c_l = clamp(tau_l, opt.tau_max)
        c_r = clamp(tau_r, opt.tau_max)
        if c_l != tau_l or c_r != tau_r:
            a1, a2 = input_from_torques(v, omega, c_l, c_r, opt)
    if opt.alpha_max < math.inf:
        alpha_l = (a1 - opt.tau_b * a2) / opt.wheel_r
        alpha_r = (a1 + opt.tau_b * a2) / opt.wheel_r
        peak = max(abs(alpha_l), abs(alpha_r))
        if peak > opt.alpha_max:
            scale = opt.alpha_max / peak
            a1 = scale * a1
            a2 = scale * a2
    return a1, a2


@njit(cache=True)
def saturated(u1, u2, u1_applied, u2_applied, v, omega, a1, a2, opt):
    """Whether a bound is active: the actuators changed the input (:func:`actuate`), or
    the saturated integrator holds ``v`` or ``omega`` at its bound against the plant's
    acceleration ``(a1, a2)``, which includes the disturbance (:func:`bounded_rate`).

    Parameters
    ----------
    u1, u2 : float
        Commanded input.
    u1_applied, u2_applied : float
        What :func:`actuate` delivers.
    v, omega : float
        Robot velocities.
    a1, a2 : float
        The plant's accelerations, ``diag(input_gain) u_applied - f``.
    opt : KernelOptions
        Uses ``v_max, w_max``.

    Returns
    -------
    bool
    """
    return (u1_applied != u1 or u2_applied != u2
            or bounded_rate(v, a1, opt.v_max) != a1
            or bounded_rate(omega, a2, opt.w_max) != a2)
