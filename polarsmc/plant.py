"""The plant over one control period: kinematics (10) or (11) driven by (22), and one
generic explicit Runge-Kutta step.

Within a control period the input ``u`` and the disturbance ``f`` are held (zero-order
hold), so (22) gives constant accelerations ``a = g u - f`` and the velocities are exact,
``v(t) = v + a1 t``; the posture follows the kinematics with those velocities.

:func:`explicit_rk` builds the step of any Butcher tableau for a right-hand side
``fun(t, y, args, k, i)``, in the manner of SciPy's ``rk_step``: a new method is a new
tableau, a new plant a new function.  (numba cannot cache a compiled function that takes
another as an argument, so the step is specialised per right-hand side by this factory.)
"""

from __future__ import annotations

from typing import NamedTuple

from numba import njit

from .kinematics import cartesian_rates, polar_rates

__all__ = ["Tableau", "RK4", "explicit_rk", "cartesian_rhs", "polar_rhs", "rk4_cartesian",
           "rk4_polar"]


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


rk4_cartesian = explicit_rk(cartesian_rhs, RK4)
rk4_polar = explicit_rk(polar_rhs, RK4)
