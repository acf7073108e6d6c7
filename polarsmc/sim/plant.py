"""The plant over one control period: kinematics (10) or (11) driven by (22), and one
generic explicit Runge-Kutta step.

Within a control period the input ``u`` and the disturbance ``f`` are held (zero-order
hold), so (22) gives constant accelerations ``a = g u - f`` and the velocities are exact,
``v(t) = v + a1 t``; the posture follows the kinematics with those velocities.  With bounds
on ``|v|`` or ``|omega|`` (:class:`~polarsmc.sim.params.Actuators`) the velocities are those of
a saturated integrator, ``v(t) = clamp(v + a1 t, v_max)``, still exact under the hold.

:func:`explicit_rk` builds the step of any Butcher tableau for a right-hand side
``fun(t, y, args, k, i)``, in the manner of SciPy's ``rk_step``: a new method is a new
tableau, a new plant a new function.  (numba cannot cache a compiled function that takes
another as an argument, so the step is specialised per right-hand side by this factory.)
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from .actuators import clamp
from ..model.kinematics import cartesian_rates, polar_rates

__all__ = ["Tableau", "RK4", "explicit_rk", "cartesian_rhs", "polar_rhs", "rk4_cartesian",
           "rk4_polar", "bounded_cartesian_rhs", "bounded_polar_rhs", "rk4_cartesian_bounded",
           "rk4_polar_bounded", "EmbeddedTableau", "DOPRI5", "embedded_rk"]


class Tableau(NamedTuple):
    """An explicit Butcher tableau with weights ``b = b_num / b_den``.

    Keeping the weights as integers over one denominator lets RK4 sum
    ``k1 + 2 k2 + 2 k3 + k4`` and scale by ``h / 6`` once, the classical way.
    """

    a: tuple          #: stage coefficients, square, strictly lower-triangular
    c: tuple          #: stage times as fractions of the step
    b_num: tuple      #: weight numerators
    b_den: float      #: weight denominator


#: The classical fourth-order method.
RK4 = Tableau(a=((0.0, 0.0, 0.0, 0.0),
                 (0.5, 0.0, 0.0, 0.0),
                 (0.0, 0.5, 0.0, 0.0),
                 (0.0, 0.0, 1.0, 0.0)),
              c=(0.0, 0.5, 0.5, 1.0), b_num=(1.0, 2.0, 2.0, 1.0), b_den=6.0)


def explicit_rk(fun, tableau: Tableau):
    """Compile one step of the explicit method ``tableau`` for the right-hand side ``fun``.

    Parameters
    ----------
    fun : numba dispatcher
        Right-hand side ``fun(t, y, args, k, i)``; writes ``dy/dt`` at time ``t`` (from the
        start of the step) and state ``y`` into row ``i`` of ``k``.
    tableau : Tableau
        The method.

    Returns
    -------
    numba dispatcher
        ``step(y, h, args, k, y_stage)``: advances ``y`` (a float array, in place) by
        ``h``; ``k`` (stages x len(y)) and ``y_stage`` (len(y)) are scratch arrays.
    """
    a, c, b_num, b_den = tableau
    n_stages = len(c)

    @njit(cache=True, inline="always")
    def step(y, h, args, k, y_stage):
        n = y.shape[0]
        fun(c[0] * h, y, args, k, 0)
        for i in range(1, n_stages):
            row = a[i]
            for m in range(n):
                acc = 0.0
                for j in range(i):
                    acc += row[j] * k[j, m]
                y_stage[m] = y[m] + h * acc
            fun(c[i] * h, y_stage, args, k, i)
        for m in range(n):
            acc = 0.0
            for i in range(n_stages):
                acc += b_num[i] * k[i, m]
            y[m] = y[m] + h / b_den * acc

    return step


@njit(cache=True, inline="always")
def cartesian_rhs(t, y, args, k, i):
    """(10) with the velocities of (22) under held accelerations.

    ``y = (x, y, theta)``; ``args = (v, omega, a1, a2)``, the velocities at the start of the
    step and the accelerations.
    """
    v = args[0] + t * args[2]
    omega = args[1] + t * args[3]
    k[i, 0], k[i, 1], k[i, 2] = cartesian_rates(y[0], y[1], y[2], v, omega)


@njit(cache=True, inline="always")
def polar_rhs(t, y, args, k, i):
    """(11) with the velocities of (22) under held accelerations; ``y = (rho, phi, theta)``,
    ``args`` as for :func:`cartesian_rhs`.  Singular at ``rho = 0``."""
    v = args[0] + t * args[2]
    omega = args[1] + t * args[3]
    k[i, 0], k[i, 1], k[i, 2] = polar_rates(y[0], y[1], y[2], v, omega)


@njit(cache=True, inline="always")
def bounded_cartesian_rhs(t, y, args, k, i):
    """:func:`cartesian_rhs` for a saturated integrator: the velocities are
    ``clamp(v + a t, v_max)``; ``args = (v, omega, a1, a2, v_max, w_max)``."""
    v = clamp(args[0] + t * args[2], args[4])
    omega = clamp(args[1] + t * args[3], args[5])
    k[i, 0], k[i, 1], k[i, 2] = cartesian_rates(y[0], y[1], y[2], v, omega)


@njit(cache=True, inline="always")
def bounded_polar_rhs(t, y, args, k, i):
    """:func:`polar_rhs` for a saturated integrator, ``args`` as for
    :func:`bounded_cartesian_rhs`."""
    v = clamp(args[0] + t * args[2], args[4])
    omega = clamp(args[1] + t * args[3], args[5])
    k[i, 0], k[i, 1], k[i, 2] = polar_rates(y[0], y[1], y[2], v, omega)


rk4_cartesian = explicit_rk(cartesian_rhs, RK4)
rk4_polar = explicit_rk(polar_rhs, RK4)
rk4_cartesian_bounded = explicit_rk(bounded_cartesian_rhs, RK4)
rk4_polar_bounded = explicit_rk(bounded_polar_rhs, RK4)


class EmbeddedTableau(NamedTuple):
    """An explicit embedded pair: weights ``b`` of the propagated solution and ``e``, the
    difference to the embedded one, whose norm estimates the local error."""

    a: tuple          #: stage coefficients, square, strictly lower-triangular
    c: tuple          #: stage times as fractions of the step
    b: tuple          #: weights of the solution carried on (order p)
    e: tuple          #: b minus the weights of the embedded solution (order p - 1)
    order: int        #: p, for the step-size control


#: Dormand and Prince's 5(4) pair (the method of MATLAB's ode45 and SciPy's RK45).
DOPRI5 = EmbeddedTableau(
    a=((0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
       (1 / 5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
       (3 / 40, 9 / 40, 0.0, 0.0, 0.0, 0.0, 0.0),
       (44 / 45, -56 / 15, 32 / 9, 0.0, 0.0, 0.0, 0.0),
       (19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729, 0.0, 0.0, 0.0),
       (9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656, 0.0, 0.0),
       (35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84, 0.0)),
    c=(0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0, 1.0),
    b=(35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84, 0.0),
    e=(71 / 57600, 0.0, -71 / 16695, 71 / 1920, -17253 / 339200, 22 / 525, -1 / 40),
    order=5)


def embedded_rk(fun, tableau: EmbeddedTableau):
    """Compile one trial step of an embedded pair for the right-hand side ``fun``.

    Parameters
    ----------
    fun : numba dispatcher
        ``fun(t, y, args, k, i)`` as for :func:`explicit_rk`.
    tableau : EmbeddedTableau
        The pair.

    Returns
    -------
    numba dispatcher
        ``step(y, h, args, k, y_stage, y_new, atol, rtol, first_known) -> err``: writes
        the trial solution into ``y_new`` (``y`` is left as it was) and returns the RMS
        norm of the error estimate scaled by ``atol + rtol max(|y|, |y_new|)``; the step
        is acceptable when ``err <= 1``.  The first stage is ``fun`` at the step's start
        (``c[0] = 0``), which does not depend on ``h``: ``first_known=True`` takes it
        from ``k[0]`` as the last trial from the same ``y`` and ``args`` left it, so a
        retry with a smaller ``h`` gives the same bits and costs one evaluation less.
    """
    a, c, b, e, _ = tableau
    n_stages = len(c)

    @njit(cache=True)
    def step(y, h, args, k, y_stage, y_new, atol, rtol, first_known):
        n = y.shape[0]
        if not first_known:
            fun(c[0] * h, y, args, k, 0)
        for i in range(1, n_stages):
            row = a[i]
            for m in range(n):
                acc = 0.0
                for j in range(i):
                    acc += row[j] * k[j, m]
                y_stage[m] = y[m] + h * acc
            fun(c[i] * h, y_stage, args, k, i)
        err = 0.0
        for m in range(n):
            acc = 0.0
            est = 0.0
            for i in range(n_stages):
                acc += b[i] * k[i, m]
                est += e[i] * k[i, m]
            y_new[m] = y[m] + h * acc
            scale = atol + rtol * max(abs(y[m]), abs(y_new[m]))
            err += (h * est / scale) ** 2
        return np.sqrt(err / n)

    return step
