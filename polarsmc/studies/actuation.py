"""Studies of the closed loop under actuator bounds (the book's chapter on actuators).

* :func:`settled`, the later of the position and heading settling times of a summary, and
  :func:`initial_distance` of a case;
* :func:`scaled_bounds`, the one-parameter class of bounds ``(s m/s, 2s rad/s, 5s N m)``,
  and :func:`scale_sweep`, the six scenarios at every scale of a grid;
* :func:`scale_edges`, where each scenario stops converging on the grid, and
  :func:`edge_refinement`, the runs on both sides of each edge again with other options;
* :func:`bound_study`, the six scenarios under each of several bounds;
* :func:`posture_share`, one reference from many initial postures under bounds, and
  :func:`held_at_speed` and :func:`describe_share`, how its runs ended.
"""

from __future__ import annotations

import math

import numpy as np

from .experiments import CONVERGED
from ..model.case import Case
from ..model.scenarios import scenario, scenarios
from ..sim.params import Actuators, Disturbance, Options
from ..sim.simulate import simulate

__all__ = ["SCALES", "settled", "initial_distance", "scaled_bounds", "scale_sweep",
           "scale_edges", "edge_refinement", "bound_study", "posture_share",
           "held_at_speed", "describe_share"]

#: The grid of scales, from generous (200) to tight (0.5), 25 values evenly in log.
SCALES = np.geomspace(200.0, 0.5, 25)

_NO_DISTURBANCE = Disturbance(kind="none")


def settled(summary):
    """The later of the position and heading settling times (s) of each run.

    Parameters
    ----------
    summary : DataFrame
        With ``settling_time`` and ``heading_settling_time`` columns.

    Returns
    -------
    Series
        Row-wise maximum (NaN where neither settles).
    """
    return summary[["settling_time", "heading_settling_time"]].max(axis=1)


def initial_distance(case: Case) -> float:
    """Distance (m) between the robot and the reference point at ``t = 0``.

    Parameters
    ----------
    case : Case
        The run.

    Returns
    -------
    float
        ``hypot(x - x_r, y - y_r)`` at the start.

    Examples
    --------
    >>> round(initial_distance(scenario(1)), 6) >= 0
    True
    """
    x, y, _ = case.robot.cartesian()
    xr, yr, _ = case.reference.start.cartesian()
    return math.hypot(x - xr, y - yr)


def scaled_bounds(s: float) -> Actuators:
    """Bounds of scale ``s``: speed ``s`` m/s, turn rate ``2 s`` rad/s, torque ``5 s`` N m.

    Parameters
    ----------
    s : float
        The scale (> 0); ``s = 1`` is the class robot's bounds.

    Returns
    -------
    Actuators

    Examples
    --------
    >>> scaled_bounds(1.0) == Actuators(speed=1.0, turn_rate=2.0, torque=5.0)
    True
    """
    return Actuators(speed=s, turn_rate=2 * s, torque=5 * s)


def _summary(cases, options, actuators, tolerance, **kw):
    f = simulate(cases, options=options, disturbance=kw.pop("disturbance", _NO_DISTURBANCE),
                 record_interval=None, actuators=actuators, **kw).summary()
    return f, tolerance.met(f)


def scale_sweep(options: Options | None = None, scales=SCALES, *, tolerance=CONVERGED):
    """The six scenarios without disturbance under :func:`scaled_bounds` of every scale.

    Parameters
    ----------
    options : Options, optional
        Controller and system.
    scales : array_like
        The grid of ``s``.
    tolerance : Tolerance
        What counts as converged.

    Returns
    -------
    DataFrame
        The summaries, indexed by ``(s, label)`` and sorted, with the columns ``s``,
        ``settled`` (:func:`settled`) and ``converged`` added.
    """
    import pandas as pd

    rows = []
    for s in scales:
        f, ok = _summary(scenarios(), options, scaled_bounds(s), tolerance)
        f["s"], f["settled"], f["converged"] = s, settled(f), ok
        rows.append(f)
    return pd.concat(rows).set_index(["s", "label"]).sort_index()


def scale_edges(conv, scales=SCALES):
    """Per scenario, the lowest scale that converges and the highest below it that fails.

    Parameters
    ----------
    conv : DataFrame
        Boolean, scales by scenarios (``scale_sweep(...)["converged"].unstack("label")``).
    scales : array_like
        The grid the sweep ran on.

    Returns
    -------
    (dict, dict)
        Scenario label -> lowest converging ``s``; label -> highest grid ``s`` below it.
    """
    scales = np.asarray(scales)
    low = {lab: float(conv.index[conv[lab]].min()) for lab in conv}
    return low, {lab: float(scales[scales < low[lab]].max()) for lab in conv}


def edge_refinement(options: Options, conv, lowest: dict, first_lost: dict, *,
                    tolerance=CONVERGED):
    """Re-run the two grid values around each scenario's edge with ``options``.

    Parameters
    ----------
    options : Options
        The options of the re-runs (e.g. the continuous system).
    conv : DataFrame
        The sweep's verdicts, scales by scenarios, columns in the order of the scenarios.
    lowest, first_lost : dict
        :func:`scale_edges` of ``conv``.
    tolerance : Tolerance
        What counts as converged.

    Returns
    -------
    DataFrame
        Indexed by ``(scenario, s (m/s))``: the sweep's verdict (``converged, 1 kHz``) and
        the re-run's (``converged, continuous``).
    """
    import pandas as pd

    rows = {}
    for n, lab in enumerate(conv.columns, start=1):
        for s in (lowest[lab], first_lost[lab]):
            _, ok = _summary(scenario(n), options, scaled_bounds(s), tolerance)
            rows[(lab, s)] = {"converged, 1 kHz": bool(conv.loc[s, lab]),
                              "converged, continuous": bool(ok.iloc[0])}
    rows = pd.DataFrame(rows).T
    rows.index.names = ["scenario", "s (m/s)"]
    return rows


def bound_study(bounds: dict, options: Options | None = None, *, tolerance=CONVERGED):
    """The six scenarios without disturbance under each of several bounds.

    Parameters
    ----------
    bounds : dict
        Name -> :class:`~polarsmc.sim.params.Actuators`.
    options : Options, optional
        Controller and system.
    tolerance : Tolerance
        What counts as converged.

    Returns
    -------
    dict
        Name -> summary indexed by label, with ``converged`` and ``settled`` columns.
    """
    out = {}
    for name, act in bounds.items():
        f = simulate(scenarios(), options=options, disturbance=_NO_DISTURBANCE,
                     record_interval=None, actuators=act).summary().set_index("label")
        f["converged"], f["settled"] = tolerance.met(f), settled(f)
        out[name] = f
    return out


def posture_share(reference, postures, actuators: Actuators | None = None, *,
                  options: Options = Options(early_exit=2.0), seed=0,
                  tolerance=CONVERGED, **kw):
    """Run ``reference`` from every posture (Section IV's Gaussian unless ``kw`` says).

    Unlike :func:`~polarsmc.studies.experiments.initial_posture_study` it takes bounds and
    any other keyword of :func:`~polarsmc.sim.simulate.simulate` (``duration``...) and
    returns the summary itself.

    Parameters
    ----------
    reference : Reference
        The reference of every run.
    postures : list of Posture
        The robot's initial postures.
    actuators : Actuators, optional
        The bounds (default: none).
    options : Options
        Default: the 1 kHz sampled system stopping 2 s after it settles.
    seed : int or list of int
        The batch's root seed, or one seed per run.
    tolerance : Tolerance
        What counts as converged.
    **kw
        Passed to :func:`~polarsmc.sim.simulate.simulate`.

    Returns
    -------
    DataFrame
        The summary with a ``converged`` column; ``attrs["seeds"]`` holds each run's seed,
        so that run ``i`` can be repeated alone (``seed=[f.attrs["seeds"][i]]``).
    """
    cases = [Case(reference=reference, robot=p, label=f"p{i}")
             for i, p in enumerate(postures)]
    res = simulate(cases, options=options, actuators=actuators, seed=seed,
                   record_interval=None, **kw)
    f = res.summary()
    f["converged"] = tolerance.met(f)
    f.attrs["seeds"] = res.seeds
    return f


def held_at_speed(summary, speed: float, *, atol: float = 1e-9):
    """Which runs failed while driving at the speed bound at the end.

    Parameters
    ----------
    summary : DataFrame
        With ``converged`` (e.g. :func:`posture_share`) and ``final_v`` columns.
    speed : float
        The speed bound (m/s).
    atol : float
        How close to the bound counts as at it.

    Returns
    -------
    Series of bool
    """
    return ~summary["converged"] & (summary["final_v"].abs() >= speed - atol)


def describe_share(summary, speed: float) -> dict:
    """How the runs of a posture study ended, for a table row.

    Parameters
    ----------
    summary : DataFrame
        :func:`posture_share`'s result.
    speed : float
        The speed bound of :func:`held_at_speed` (m/s).

    Returns
    -------
    dict
        ``converged (share)``, ``latest settled at (s)`` (:func:`settled`, converged
        runs), ``failed at the speed bound (count)``, ``failed, other (count)`` and
        ``peak wheel torque (N m)``.
    """
    f, at_bound = summary, held_at_speed(summary, speed)
    return {"converged (share)": f["converged"].mean(),
            "latest settled at (s)": settled(f[f["converged"]]).max(),
            "failed at the speed bound (count)": int(at_bound.sum()),
            "failed, other (count)": int((~f["converged"]).sum() - at_bound.sum()),
            "peak wheel torque (N m)": f["peak_torque"].max()}
