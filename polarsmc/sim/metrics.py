"""Per-run metrics: the rows of :meth:`SimResult.summary`, and settling times from records."""

from __future__ import annotations

import math

import numpy as np

from .params import Options


__all__ = ["summary_records", "settling_time", "total_variation", "converged"]


def _settle(last_unsettled, t_end, status):
    if status != "ok" or last_unsettled > t_end + 1e-12:
        return math.nan
    return float(last_unsettled)


def summary_records(result) -> list[dict]:
    """One dict of metrics per run.

    Parameters
    ----------
    result : SimResult
        Any result, recorded or summary only.

    Returns
    -------
    list of dict

    Keys: ``run``, ``label``, ``status``, ``t_end``; final ``position_error`` (planar distance
    to the reference, m), ``rho_e``, ``phi_e``, ``heading_error`` (theta_e wrapped to
    (-pi, pi]), ``final_v``, ``final_omega``, ``final_mode``; ``peak_position_error``,
    ``peak_heading_error``; ``settling_time`` (position error, first instant after which it
    stays below ``options.settle_distance``; NaN if it never does) and
    ``heading_settling_time`` (likewise for ``|theta_e|``); ``iae`` and ``ise`` of the
    position error; ``effort`` = integral of ``u1**2 + u2**2``; ``tv_v`` and ``tv_omega``, the
    total variation of v and omega over the control samples (the chattering index);
    ``peak_u1``, ``peak_u2`` (m/s^2, rad/s^2, of the commanded input) and ``peak_v``,
    ``peak_omega`` over the run, so that a run that converges through huge inputs shows
    it, and ``peak_torque``, the largest wheel torque (N m) the computed torque (19) of the
    applied input gives the run's robot; ``saturated_time``, the fraction of the run's
    time (0 to 1) during which an actuator bound was active (see
    :func:`polarsmc.sim.actuators.saturated`; 0 without bounds);
    ``mode_switches``; ``time_heading_mode``; ``min_det`` (the
    smallest ``|det|`` of the ``exact`` reading met in a position mode); ``solver_steps``
    (the continuous system's steps tried; 0 for the sampled system).
    """
    rows = []
    for i in range(result.n_runs):
        a = result.tally[i]
        status = result.status[i]
        t_end = float(result.t_end[i])
        final = {name: float(result.final[i, j]) for j, name in enumerate(result.names)}
        rows.append({
            "run": i,
            "label": result.labels[i],
            "status": status,
            "t_end": t_end,
            "position_error": final["distance"],
            "rho_e": final["rho_e"],
            "phi_e": final["phi_e"],
            "heading_error": final["theta_e"],
            "final_v": final["v"],
            "final_omega": final["omega"],
            "final_mode": int(final["mode"]) if math.isfinite(final["mode"]) else -1,
            "peak_position_error": float(a["peak_distance"]),
            "peak_heading_error": float(a["peak_heading"]),
            "settling_time": _settle(a["unsettled_distance"], t_end, status),
            "heading_settling_time": _settle(a["unsettled_heading"], t_end, status),
            "iae": float(a["iae"]),
            "ise": float(a["ise"]),
            "effort": float(a["effort"]),
            "tv_v": float(a["tv_v"]),
            "tv_omega": float(a["tv_omega"]),
            "peak_u1": float(a["peak_u1"]),
            "peak_u2": float(a["peak_u2"]),
            "peak_v": float(a["peak_v"]),
            "peak_omega": float(a["peak_omega"]),
            "peak_torque": float(a["peak_torque"]),
            "mode_switches": int(a["switches"]),
            "time_heading_mode": float(a["time_heading"]),
            "min_det": float(a["min_det"]),
            "solver_steps": int(a["steps"]),
            # min: the running sum of the steps may pass t_end by its rounding
            "saturated_time": min(float(a["time_saturated"]) / t_end, 1.0) if t_end > 0
            else 0.0,
        })
    return rows


def settling_time(time, signal, tol):
    """First instant after which ``|signal|`` stays at or below ``tol``; NaN if it never does.

    Parameters
    ----------
    time : array_like
        Instants (s).
    signal : array_like
        Values at those instants.
    tol : float
        Tolerance.

    Returns
    -------
    float

    Examples
    --------
    >>> settling_time(np.arange(5.0), np.array([3.0, 2.0, 0.5, 0.1, 0.0]), 1.0)
    2.0
    """
    above = np.flatnonzero(~(np.abs(np.asarray(signal)) <= tol))
    if above.size == 0:
        return float(time[0])
    if above[-1] == len(time) - 1:
        return math.nan
    return float(time[above[-1] + 1])


def total_variation(signal) -> float:
    """Sum of ``|x[k+1] - x[k]|``: the chattering index of a sampled input.

    Parameters
    ----------
    signal : array_like
        Samples.

    Returns
    -------
    float
    """
    x = np.asarray(signal, dtype=float)
    return float(np.abs(np.diff(x)).sum())


def converged(summary, distance: float | None = None, heading: float | None = None):
    """Which runs of a summary ended ``ok`` within ``distance`` (m) and ``heading`` (rad).

    Parameters
    ----------
    summary : DataFrame or list of dict
        :meth:`SimResult.summary` or :meth:`SimResult.summary_records`.
    distance : float, optional
        Largest final distance (m); default ``Options().settle_distance``.
    heading : float, optional
        Largest final ``|theta_e|`` (rad); default ``Options().settle_heading``.

    Returns
    -------
    Series or ndarray of bool
        A boolean Series for a DataFrame, an array for a list.

    Examples
    --------
    >>> converged([{"status": "ok", "position_error": 0.01, "heading_error": -0.001},
    ...            {"status": "diverged", "position_error": 0.0, "heading_error": 0.0}]).tolist()
    [True, False]
    """
    if distance is None or heading is None:
        o = Options()
        distance = o.settle_distance if distance is None else distance
        heading = o.settle_heading if heading is None else heading
    if isinstance(summary, list):
        return np.array([r["status"] == "ok" and r["position_error"] < distance
                         and abs(r["heading_error"]) < heading for r in summary])
    return ((summary["status"] == "ok") & (summary["position_error"] < distance)
            & (summary["heading_error"].abs() < heading))
