"""Why Scenario 2 misses the point under persistent disturbances at the bound (the book's
chapter "Beyond the paper", section "Bounded disturbances at the bound").

In the heading mode of Table I the linear input only brakes,
``u1 = -q1 v_c - p1 sat(v_c / w)`` (:func:`polarsmc.laws.sliding.heading_control`): a
velocity loop with no position feedback.  A disturbance ``f1`` with a non-zero mean holds
the speed at ``f1 / (q1 + p1 / w)`` (:func:`drift_speed`), and the position integrates it
until the distance reaches ``Switching.exit_distance``, where the position controller
takes over, brings the robot back within ``enter_distance`` and hands over again.

* :func:`drift_speed`, the speed the braking heading mode settles at under a constant
  ``f1``;
* :func:`heading_episodes`, the supervisor's heading-mode stretches along one recorded
  run: time spent in them, where the position mode was last left, the peak distance
  after the first one, the drift's direction in each;
* :func:`exit_sweep`, those figures for each disturbance kind, system and exit
  threshold.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..base.enums import Mode
from ..model.scenarios import scenario
from ..sim.params import Disturbance, Gains, Options, Switching
from ..sim.simulate import simulate

__all__ = ["KINDS", "SYSTEMS", "EPISODE_COLUMNS", "drift_speed", "heading_episodes",
           "exit_sweep"]

#: The disturbance kinds of the sweep: none, Section IV's Gaussian and the three
#: bounded classes of Assumption 1 at its bound.
KINDS = ("none", "gaussian", "constant", "sine", "worst")
#: The two closed loops.
SYSTEMS = ("continuous", "sampled")
#: The columns of :func:`heading_episodes` (and of :func:`exit_sweep`).
EPISODE_COLUMNS = ("final_distance", "peak_distance", "mean_distance", "heading_time",
                   "episodes", "reversals", "last_entry_time", "last_entry_distance",
                   "drift_speed")


def drift_speed(bound: float = 0.5, *, gains: Gains | None = None,
                width: float | None = None) -> float:
    """Speed of the braking heading mode under a constant ``f1 = bound``.

    With ``v_r = 0`` the heading mode gives ``dv/dt = -q1 v - p1 sat(v / w) - f1``; for
    ``|v| < w`` this is linear and settles at ``|v| = f1 / (q1 + p1 / w)``, the finite
    gain of the saturated law turned into a speed, which nothing in the mode turns back.

    Parameters
    ----------
    bound : float
        ``|f1|`` (m/s²).
    gains : Gains, optional
        ``q1`` and ``p1``; default the paper's.
    width : float, optional
        Saturation width ``w``; default ``Options().boundary_layer``.

    Returns
    -------
    float
        The steady speed (m/s), valid while it is below ``w``.

    Examples
    --------
    >>> round(drift_speed(0.5), 6)            # 0.5 / (10 + 1 / 0.05)
    0.016667
    """
    g = Gains() if gains is None else gains
    w = Options().boundary_layer if width is None else width
    return bound / (g.q1 + g.p1 / w)


def _stretches(heading):
    """(start, stop) index pairs of the True runs of a boolean array."""
    edges = np.diff(np.concatenate(([0], heading.astype(np.int8), [0])))
    return list(zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)))


def _filled(values):
    """``values`` with each NaN replaced by the last finite value before it."""
    finite = np.isfinite(values)
    last = np.maximum.accumulate(np.where(finite, np.arange(len(values)), 0))
    return np.where(finite[last], values[last], np.nan)


def heading_episodes(result, run: int = 0) -> dict:
    """The heading-mode stretches of one recorded run and what the distance did in them.

    Samples the recording leaves NaN while the run is ``ok`` are skipped (the mode is
    carried over them); ``heading_time`` is the run's own tally, not the recording's.

    Parameters
    ----------
    result : SimResult
        A batch recorded with a ``record_interval`` (the mode, distance and ``v``).
    run : int
        Index of the run in the batch.

    Returns
    -------
    dict
        Keyed by :data:`EPISODE_COLUMNS`: ``final_distance`` (m); ``peak_distance`` and
        ``mean_distance``, the largest and the time-averaged distance from the first
        entry into the heading mode to the end (NaN if it is never entered);
        ``heading_time``, the time spent in the heading mode (s); ``episodes``, the
        number of heading-mode stretches in the recording; ``reversals``, how many of
        them drift (sign of ``v`` at their end) the other way from the one before;
        ``last_entry_time`` and ``last_entry_distance``, when and how far from the point
        the position mode was last left (NaN if never); ``drift_speed``, ``|v|`` at the
        end of the longest stretch (m/s).

    Examples
    --------
    >>> from polarsmc import Disturbance, scenario, simulate
    >>> r = simulate(scenario(2), disturbance=Disturbance(kind="none"), duration=8.0)
    >>> e = heading_episodes(r)
    >>> e["episodes"], e["final_distance"] < 0.05
    (1, True)
    """
    t = result.time
    distance = result["distance"][run]
    heading = _filled(result["mode"][run]) == Mode.HEADING
    out = dict.fromkeys(EPISODE_COLUMNS, float("nan"))
    out.update(final_distance=float(result.final_value("distance")[run]),
               heading_time=float(result.summary_records()[run]["time_heading_mode"]),
               episodes=0, reversals=0)
    runs = _stretches(heading)
    if not runs:
        return out
    first, last = runs[0][0], runs[-1][0]
    v = _filled(result["v"][run])
    signs = [np.sign(v[stop - 1]) for _, stop in runs]
    longest = max(runs, key=lambda r: r[1] - r[0])[1]
    keep = np.isfinite(distance[first:])
    late, when = distance[first:][keep], t[first:][keep]
    span = when[-1] - when[0]
    out.update(peak_distance=float(late.max()),
               mean_distance=float(np.trapezoid(late, when) / span if span > 0
                                   else late[0]),
               episodes=len(runs),
               reversals=int(sum(a != b for a, b in zip(signs, signs[1:]))),
               last_entry_time=float(t[last]), last_entry_distance=float(distance[last]),
               drift_speed=float(abs(v[longest - 1])))
    return out


def exit_sweep(exit_distances, kinds=KINDS, *, systems=SYSTEMS, cases=None,
               duration: float | None = None, bound: float = 0.5,
               switching: Switching | None = None, seed=0,
               record_interval: float = 0.01):
    """Scenario 2 (or ``cases``) under each disturbance kind, system and exit threshold.

    Parameters
    ----------
    exit_distances : sequence of float
        Values of ``Switching.exit_distance`` (m), each above ``enter_distance``.
    kinds : sequence of str
        Disturbance kinds (:data:`KINDS` by default), the bounded ones at ``bound``.
    systems : sequence of str
        ``Options.system`` values.
    cases : list of Case, optional
        The runs of every batch; default ``[scenario(2)]``.
    duration : float, optional
        Horizon (s); default the cases' own.
    bound : float
        ``Disturbance.bound`` (m/s², rad/s²): ``f_m`` of Assumption 1.
    switching : Switching, optional
        The other thresholds (``enter_distance`` etc.); default the package's.
    seed : int
        Root seed of every batch (the Gaussian's draws).
    record_interval : float
        Recording interval (s), the resolution of the heading-mode times.

    Returns
    -------
    DataFrame
        Indexed by ``(system, kind, exit_distance, label)``, sorted: ``status`` and the
        columns of :func:`heading_episodes`.

    Examples
    --------
    >>> t = exit_sweep([0.25], ["none"], systems=["continuous"], duration=6.0)
    >>> t.index.names
    FrozenList(['system', 'kind', 'exit_distance', 'label'])
    """
    import pandas as pd

    runs = [scenario(2)] if cases is None else list(cases)
    base = Switching() if switching is None else switching
    rows = {}
    for system in systems:
        options = Options(system=system)
        for kind in kinds:
            dist = Disturbance(kind=kind, bound=bound)
            for exit_distance in exit_distances:
                r = simulate(runs, options=options, disturbance=dist, seed=seed,
                             switching=replace(base, exit_distance=exit_distance),
                             duration=duration, record_interval=record_interval)
                for i, case in enumerate(runs):
                    rows[(system, kind, float(exit_distance), case.label)] = {
                        "status": r.status[i], **heading_episodes(r, i)}
    table = pd.DataFrame.from_dict(rows, orient="index")
    table.index.names = ["system", "kind", "exit_distance", "label"]
    return table.sort_index()
