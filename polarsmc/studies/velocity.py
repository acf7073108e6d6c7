"""The velocity-surface controller's chapter as functions (:mod:`polarsmc.laws.velocity`).

* the reaching argument's numbers: the ultimate bound of ``|s_i|`` inside the layer
  (:func:`layer_bound`), the time by which the layer (or, with the signum, ``s = 0``) is
  reached (:func:`reaching_time`) and the comparison solution that bounds ``|s_i(t)|``
  along a run (:func:`envelope`, :func:`envelope_excess`);
* the kinematic loop's Lyapunov function along a run (:func:`kinematic_lyapunov`) and the
  reference's hypotheses of the convergence theorem (:func:`reference_class`);
* the laws the chapter compares (:func:`laws`) and their table of costs
  (:func:`cost_table`).
"""

from __future__ import annotations

import math

import numpy as np

from ..laws.aicardi import aicardi_errors
from ..laws.kanayama import robot_frame_errors
from ..sim.params import Disturbance, Gains, Options, Velocity
from .scenario_runs import six_scenarios

__all__ = ["layer_bound", "reaching_time", "envelope", "envelope_excess",
           "kinematic_lyapunov", "reference_class", "laws", "cost_table"]


def layer_bound(gains: Gains = Gains(), width: float = Options().boundary_layer):
    """The ultimate bound of ``|s_i|`` with the saturation: inside the layer ``|s_i| <=
    w``, ``s_i_dot = -(q_i + p_i / w) s_i - f_i``, so ``|s_i| -> fm_i / (q_i + p_i / w)``,
    which is below ``w`` because ``p_i > fm_i``.

    Parameters
    ----------
    gains : Gains
        ``q_i``, ``p_i`` and ``fm_i``.
    width : float
        The layer's width ``w``.

    Returns
    -------
    tuple of float
        ``(b1, b2)``.

    Examples
    --------
    >>> [round(b, 6) for b in layer_bound()]
    [0.016667, 0.016667]
    """
    return tuple(fm / (q + p / width) for q, p, fm in
                 ((gains.q1, gains.p1, gains.fm1), (gains.q2, gains.p2, gains.fm2)))


def reaching_time(s0, q: float, p: float, fm: float, width: float | None = None) -> float:
    """An upper bound of the time ``|s_i|`` takes from ``|s0|`` to the layer ``w`` (or to
    0 with the signum, ``width=None``), from ``d|s|/dt <= -q |s| - (p - fm)``.

    Parameters
    ----------
    s0 : float
        The initial ``s_i``.
    q, p, fm : float
        ``q_i``, ``p_i`` (> ``fm``) and ``fm_i``.
    width : float or None
        The layer; ``None``: the signum, the target ``s_i = 0``.

    Returns
    -------
    float
        ``(1/q) ln((q |s0| + c) / (q w + c))``, ``c = p - fm`` (0 if already inside).

    Examples
    --------
    >>> round(reaching_time(5.0, 10.0, 1.0, 0.5), 4)
    0.4615
    """
    c = p - fm
    target = 0.0 if width is None else width
    r = abs(s0)
    if r <= target:
        return 0.0
    return math.log((q * r + c) / (q * target + c)) / q


def envelope(t, s0, q: float, p: float, fm: float, width: float):
    """The comparison solution that bounds ``|s_i(t)|``: the solution of ``r_dot = -q r -
    p min(r / w, 1) + fm``, ``r(0) = |s0|``, an upper bound of ``|s_i|`` for every
    ``|f_i| <= fm`` (the comparison lemma).

    Parameters
    ----------
    t : array_like
        Times from the start (s).
    s0 : float
        The initial ``s_i``.
    q, p, fm, width : float
        ``q_i``, ``p_i``, ``fm_i`` and ``w``.

    Returns
    -------
    ndarray

    Examples
    --------
    >>> envelope([0.0, 10.0], 1.0, 10.0, 1.0, 0.5, 0.05).round(4).tolist()
    [1.0, 0.0167]
    """
    t = np.asarray(t, dtype=float)
    c = p - fm
    r0 = abs(s0)
    t1 = reaching_time(r0, q, p, fm, width)
    outside = (r0 + c / q) * np.exp(-q * t) - c / q
    a = q + p / width
    b = fm / a
    start = min(r0, width)
    inside = b + (start - b) * np.exp(-a * np.maximum(t - t1, 0.0))
    return np.where(t < t1, outside, inside)


def envelope_excess(result, gains: Gains = Gains(), width: float = 0.05,
                    run: int = 0) -> float:
    """The most that ``|s_i|`` along a recorded run exceeds its :func:`envelope` (<= 0
    where the reaching bound holds), over both components.

    ``z_d`` jumps where Table I's mode or the reference's velocities change, and ``s``
    with it: the envelope starts again from the first record after each change.

    Parameters
    ----------
    result : SimResult
        A run of the velocity controller (``s1``, ``s2`` recorded).
    gains : Gains
        Its gains.
    width : float
        Its layer.
    run : int
        Which run.

    Returns
    -------
    float
    """
    ok = ~np.isnan(result["s1"][run])
    t = result.time[ok]
    keys = np.stack([result[n][run][ok] for n in ("mode", "v_r", "omega_r")], axis=1)
    starts = np.r_[0, np.flatnonzero(np.any(keys[1:] != keys[:-1], axis=1)) + 1, len(t)]
    worst = -np.inf
    for name, q, p, fm in (("s1", gains.q1, gains.p1, gains.fm1),
                           ("s2", gains.q2, gains.p2, gains.fm2)):
        s = result[name][run][ok]
        for a, b in zip(starts[:-1], starts[1:]):
            bound = envelope(t[a:b] - t[a], s[a], q, p, fm, width)
            worst = max(worst, float(np.max(np.abs(s[a:b]) - bound)))
    return worst


def kinematic_lyapunov(result, law: Velocity = Velocity(), run: int = 0):
    """The kinematic loop's Lyapunov function along a recorded run: Kanayama et al.'s
    ``V = (e_x^2 + e_y^2) / 2 + (1 - cos e_theta) / ky`` while the reference moves,
    Aicardi et al.'s ``V = (e^2 + alpha^2 + h theta^2) / 2`` while it is still.

    Parameters
    ----------
    result : SimResult
        A recorded run.
    law : Velocity
        The kinematic gains.
    run : int
        Which run.

    Returns
    -------
    tuple of ndarray
        ``(V, still)``: ``V`` at each record and whether the reference was still there.
    """
    cols = [result[n][run] for n in ("x", "y", "theta", "x_r", "y_r", "theta_r")]
    still = result["v_r"][run] == 0.0
    V = np.full(len(result.time), np.nan)
    for j, q in enumerate(zip(*cols)):
        if np.isnan(q[0]):
            continue
        if still[j]:
            e, alpha, th = aicardi_errors(*q)
            V[j] = (e * e + alpha * alpha + law.h * th * th) / 2
        else:
            e_x, e_y, e_th = robot_frame_errors(*q)
            V[j] = (e_x * e_x + e_y * e_y) / 2 + (1 - math.cos(e_th)) / law.ky
    return V, still


def reference_class(result, run: int = 0) -> dict:
    """The hypotheses of the kinematic convergence theorem, read off a recorded run.

    Parameters
    ----------
    result : SimResult
        A recorded run.
    run : int
        Which run.

    Returns
    -------
    dict
        ``v_r_min``, ``v_r_max`` (over the records where the reference moves; NaN if it
        never does), ``omega_r_max``, ``still_from`` (first record time from which the
        reference is still to the end; NaN if it ends moving) and ``class``:
        ``"tracking"``, ``"posture"`` or ``"tracking, then posture"``.
    """
    v = result["v_r"][run]
    w = result["omega_r"][run]
    ok = ~np.isnan(v)
    v, w, t = v[ok], w[ok], result.time[ok]
    moving = v != 0.0
    still_end = not moving[-1]
    first_still = t[np.flatnonzero(moving)[-1] + 1] if moving.any() and still_end else (
        t[0] if still_end else np.nan)
    kind = ("posture" if not moving.any() else
            "tracking, then posture" if still_end else "tracking")
    speed = np.abs(v[moving])
    return {"v_r_min": float(speed.min()) if moving.any() else np.nan,
            "v_r_max": float(speed.max()) if moving.any() else np.nan,
            "omega_r_max": float(np.max(np.abs(w))), "still_from": float(first_still),
            "class": kind}


def laws(system: str = "continuous", **options) -> dict:
    """The chapter's laws on one system: the paper's, the repaired and the velocity
    surface.

    Parameters
    ----------
    system : str
        ``"sampled"`` or ``"continuous"``.
    **options
        Further :class:`~polarsmc.sim.params.Options` fields, shared.

    Returns
    -------
    dict
        Name -> Options.

    Examples
    --------
    >>> list(laws())
    ['paper', 'repaired', 'velocity']
    """
    return {name: Options(controller=c, system=system, **options) for name, c in
            (("paper", "chwa"), ("repaired", "repaired"), ("velocity", "velocity"))}


def cost_table(system: str = "continuous", disturbance: Disturbance | None = None,
               comparison: bool = True):
    """Peak torque, effort, settling time and verdict on the six scenarios, for the
    chapter's laws (and the comparison controllers, ``comparison=True``; Aicardi et
    al.'s on Scenario 2 only, the one it applies to).

    Parameters
    ----------
    system : str
        ``"sampled"`` or ``"continuous"``.
    disturbance : Disturbance, optional
        Default none.
    comparison : bool
        Add Kanayama et al.'s, Dixon et al.'s and Aicardi et al.'s controllers.

    Returns
    -------
    DataFrame
        Indexed by ``law`` and ``scenario``: ``status``, ``converged``,
        ``settling_time``, ``peak_torque``, ``effort``, ``peak_v``, ``peak_omega``.
    """
    import pandas as pd

    cols = ["status", "converged", "settling_time", "peak_torque", "effort", "peak_v",
            "peak_omega"]
    variants = laws(system)
    if comparison:
        variants.update({c: Options(controller=c, system=system)
                         for c in ("kanayama", "dixon")})
    parts = [six_scenarios(variants, names=("law",), disturbance=disturbance)[cols]]
    if comparison:
        parts.append(six_scenarios({"aicardi": Options(controller="aicardi",
                                                       system=system)},
                                   names=("law",), disturbance=disturbance,
                                   numbers=[2])[cols])
    return pd.concat(parts)
