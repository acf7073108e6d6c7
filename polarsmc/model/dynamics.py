"""Torque-level model (8)/(18) of a differential-drive robot and the computed torque (19).

The robot: mass ``m``, inertia ``I_c`` about its centre of mass, which lies a distance ``d``
ahead of the wheel-axle midpoint, wheels of radius ``r`` at ``+-b`` from it.  Reducing the
Euler-Lagrange equations (1) with the rolling constraint (9) by ``S(q)`` (4) gives (8),
``H(q) z_dot + F(q, z) = tau`` with ``tau = (tau_l, tau_r)`` and

    H = (r / 2) [[m, -I0 / b], [m, I0 / b]],          I0 = I_c + m d**2
    F = (r / 2) [[-m d w**2 - m d v w / b], [-m d w**2 + m d v w / b]],

the structure of :cite:t:`fierro1997`'s model (the book derives it with sympy).  The
numbers in :class:`Robot` are our choice, of the size of a laboratory robot; the paper
gives none, and with (19) the closed loop does not depend on them.

With ``z_r_dot = 0`` (between the reference's breaks) the computed torque (19) is written
out once, in :func:`torque_pair` (compiled), with the constants of :func:`torque_constants`:
the simulator's loop (:func:`polarsmc.sim.actuators.torques`) and :func:`wheel_torques`
both call it.  :func:`computed_torque` keeps the matrix form ``H z_r_dot + F + H u``, the
model (8) itself, which the tests use as the oracle of the written-out formula.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numba import njit

from ..base.enums import Provenance as _P
from ..base.enums import about as _about
from ..base.validation import _coerce, check_nonnegative, check_positive

__all__ = ["Robot", "H_matrix", "F_vector", "computed_torque", "torque_constants",
           "torque_pair", "torque_plant", "wheel_torques"]


@dataclass(frozen=True)
class Robot:
    """Physical parameters of the differential-drive robot (SI units).

    Each field is checked on construction; a bad value raises
    :class:`polarsmc.sim.params.ParameterError` (a :class:`ValueError`) naming it.

    Parameters
    ----------
    m : float
        Mass (kg, > 0).
    I_c : float
        Yaw inertia about the centre of mass (kg m^2, > 0).
    r : float
        Wheel radius (m, > 0).
    b : float
        Half the axle length: the wheels are at ``+-b`` from the axle midpoint (m, > 0).
    d : float
        Distance of the centre of mass ahead of the axle midpoint (m, >= 0).

    Examples
    --------
    >>> Robot().I0
    0.525
    >>> Robot(m=0.0)
    Traceback (most recent call last):
    ...
    polarsmc.ParameterError: m must be > 0, got 0.0
    """

    m: float = field(default=10.0, metadata=_about(
        'mass', 'kg', _P.UNSPECIFIED, '(19) cancels H and F; torques only'))
    I_c: float = field(default=0.5, metadata=_about(
        'yaw inertia I_c', 'kg m²', _P.UNSPECIFIED, '(19) cancels H and F; torques only'))
    r: float = field(default=0.05, metadata=_about(
        'wheel radius', 'm', _P.UNSPECIFIED, '(19) cancels H and F; torques only'))
    b: float = field(default=0.25, metadata=_about(
        'half axle length', 'm', _P.UNSPECIFIED, '(19) cancels H and F; torques only'))
    d: float = field(default=0.05, metadata=_about(
        'centre of mass ahead of axle', 'm', _P.UNSPECIFIED,
        '(19) cancels H and F; torques only'))

    def __post_init__(self):
        _coerce(self, {"m": check_positive, "I_c": check_positive, "r": check_positive,
                       "b": check_positive, "d": check_nonnegative})

    @property
    def I0(self) -> float:
        """Yaw inertia about the axle midpoint, ``I_c + m d^2``."""
        return self.I_c + self.m * self.d**2


def H_matrix(robot: Robot) -> np.ndarray:
    """``H(q)`` of (8); for this robot it does not depend on ``q``."""
    r, m, b, I0 = robot.r, robot.m, robot.b, robot.I0
    return 0.5 * r * np.array([[m, -I0 / b], [m, I0 / b]])


def F_vector(z, robot: Robot) -> np.ndarray:
    """``F(q, z)`` of (8): the Coriolis and centripetal terms, ``z = (v, omega)``."""
    v, w = z
    r, m, b, d = robot.r, robot.m, robot.b, robot.d
    return 0.5 * r * np.array([-m * d * w**2 - m * d * v * w / b,
                               -m * d * w**2 + m * d * v * w / b])


def computed_torque(z, zr_dot, u, robot: Robot) -> np.ndarray:
    """Computed-torque law (19): ``tau = H z_r_dot + F(q, z) + H u``.

    Parameters
    ----------
    z : array_like
        Velocities ``(v, omega)``.
    zr_dot : array_like
        Reference accelerations.
    u : array_like
        Velocity-level input of (22).
    robot : Robot
        Physical parameters.

    Returns
    -------
    ndarray
        Wheel torques ``(tau_l, tau_r)`` (N m).
    """
    H = H_matrix(robot)
    return H @ np.asarray(zr_dot, float) + F_vector(z, robot) + H @ np.asarray(u, float)


def torque_constants(robot: Robot) -> tuple[float, float, float, float]:
    """The constants of :func:`torque_pair`: ``H = [[tau_m, -tau_i], [tau_m, tau_i]]`` and
    ``F = -tau_f omega^2 -+ tau_f v omega / b``.

    Parameters
    ----------
    robot : Robot
        Physical parameters.

    Returns
    -------
    tuple of float
        ``(tau_m, tau_i, tau_f, b)`` = ``(r m / 2, r I0 / (2 b), r m d / 2, b)``.

    Examples
    --------
    >>> [round(c, 12) for c in torque_constants(Robot())]
    [0.25, 0.0525, 0.0125, 0.25]
    """
    r = robot
    return 0.5 * r.r * r.m, 0.5 * r.r * r.I0 / r.b, 0.5 * r.r * r.m * r.d, r.b


@njit(cache=True)
def torque_pair(v, omega, u1, u2, tau_m, tau_i, tau_f, b):
    """Computed torque (19) with ``z_r_dot = 0``, written out: ``(tau_l, tau_r) = H u + F(z)``,

    ``tau_l = tau_m u1 - tau_i u2 + F_l``, ``F_l = -tau_f omega^2 - tau_f v omega / b``;
    ``tau_r = tau_m u1 + tau_i u2 + F_r``, ``F_r = -tau_f omega^2 + tau_f v omega / b``.

    Scalars in the compiled loop, or arrays of equal shape (elementwise, the same
    operations in the same order).

    Parameters
    ----------
    v, omega : float or ndarray
        Robot velocities ``z = (v_c, omega_c)``.
    u1, u2 : float or ndarray
        Velocity-level input of (22).
    tau_m, tau_i, tau_f, b : float
        :func:`torque_constants`.

    Returns
    -------
    tuple
        ``(tau_l, tau_r)`` (N m).

    Examples
    --------
    >>> torque_pair(0.0, 0.0, 1.0, 0.0, *torque_constants(Robot()))
    (0.25, 0.25)
    """
    common = tau_m * u1 - tau_f * omega * omega
    turn = tau_i * u2 + tau_f * v * omega / b
    return common - turn, common + turn


def torque_plant(z, tau, f, robot: Robot) -> np.ndarray:
    """``z_dot`` of the disturbed dynamics (18), ``H z_dot + F + tau_d = tau``, ``tau_d = H f``.

    Parameters
    ----------
    z : array_like
        Velocities ``(v, omega)``.
    tau : array_like
        Wheel torques (N m).
    f : array_like
        Disturbance of Assumption 1 (an acceleration, since ``tau_d = H f``).
    robot : Robot
        Physical parameters.

    Returns
    -------
    ndarray
        ``(v_dot, omega_dot)``.
    """
    H = H_matrix(robot)
    return np.linalg.solve(H, np.asarray(tau, float) - F_vector(z, robot) - H @ np.asarray(f, float))


def wheel_torques(result, run: int = 0, robot: Robot | None = None) -> np.ndarray:
    """Wheel torques ``(tau_l, tau_r)`` that (19) computes for the *commanded* input.

    The reference velocities are piecewise constant, so ``z_r_dot = 0`` between their
    breaks; the torques are :func:`torque_pair`'s, the formula of the loop.  Without actuator bounds these are the torques applied; with
    :class:`~polarsmc.sim.params.Actuators` the applied ones are the records ``tau_left``
    and ``tau_right``.

    Parameters
    ----------
    result : SimResult
        A recorded result.
    run : int
        Which run.
    robot : Robot, optional
        Physical parameters; default :class:`Robot`.

    Returns
    -------
    ndarray, shape (n_time, 2)
        Torques (N m).
    """
    robot = Robot() if robot is None else robot
    v, w, u1, u2 = (np.asarray(result[n][run], float) for n in ("v", "omega", "u1", "u2"))
    return np.stack(torque_pair.py_func(v, w, u1, u2, *torque_constants(robot)), axis=-1)
