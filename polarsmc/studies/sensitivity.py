"""Sensitivity maps: the six scenarios re-run over a grid of two design parameters.

Each point of a map is one batch of the six scenarios with two parameters changed and
everything else at the package's defaults.  A point reports how many of the six converge
(:data:`~polarsmc.studies.experiments.CONVERGED`), the largest settling time among them and a
chattering index: the total variation of ``v`` and ``omega`` per second over the last part
of the run, from every control sample (:func:`chattering_index`).

The parameters are the gains of :class:`~polarsmc.sim.params.Gains` by name, ``"q"`` and
``"p"`` for ``Q = q I`` and ``P = p I`` (both diagonal entries at once), and
``"boundary_layer"`` for the saturation's width (:class:`~polarsmc.sim.params.Options`).
"""

from __future__ import annotations

from dataclasses import fields, replace

import numpy as np

from .experiments import CONVERGED, Tolerance, run_tasks
from ..sim.params import Disturbance, Gains, Options
from ..model.scenarios import scenarios
from ..sim.simulate import simulate
from .store import recheck_sample, stored

__all__ = ["PARAMETERS", "with_parameters", "chattering_index", "sensitivity_map"]

_PAIRS = {"q": ("q1", "q2"), "p": ("p1", "p2")}
#: The names a map can vary.
PARAMETERS = tuple(f.name for f in fields(Gains)) + tuple(_PAIRS) + ("boundary_layer",)


def with_parameters(values: dict, gains: Gains | None = None,
                    options: Options | None = None) -> tuple[Gains, Options]:
    """``gains`` and ``options`` with the named parameters replaced.

    Parameters
    ----------
    values : dict
        Name (one of :data:`PARAMETERS`) -> value.
    gains : Gains, optional
        Default ``Gains()``.
    options : Options, optional
        Default ``Options()``.

    Returns
    -------
    tuple
        ``(gains, options)``, validated.

    Examples
    --------
    >>> g, o = with_parameters({"q": 5.0, "boundary_layer": 0.1})
    >>> (g.q1, g.q2, o.boundary_layer)
    (5.0, 5.0, 0.1)
    """
    g = Gains() if gains is None else gains
    o = Options() if options is None else options
    for name, value in values.items():
        if name not in PARAMETERS:
            raise ValueError(f"parameter must be one of {', '.join(PARAMETERS)}, got {name!r}")
        if name == "boundary_layer":
            o = replace(o, boundary_layer=value)
        else:
            g = replace(g, **{n: value for n in _PAIRS.get(name, (name,))})
    return g, o


def chattering_index(result, *, after: float) -> np.ndarray:
    """Total variation of ``v`` plus that of ``omega``, per second, over ``t >= after``.

    The variation is summed over every control sample, so the result must have been
    recorded at the control period (``record_interval=dt``): coarser records would
    under-count a switching input.

    Parameters
    ----------
    result : SimResult
        Recorded at the control period.
    after : float
        Start of the window (s); the end is the horizon.

    Returns
    -------
    ndarray
        One value per run, (m/s + rad/s) per second.
    """
    t = result.time
    if len(t) < 2 or not np.isclose(t[1] - t[0], result.options.dt):
        raise ValueError("result must be recorded at the control period "
                         "(record_interval=dt) for its chattering index")
    late = t >= after
    if late.sum() < 2:
        raise ValueError(f"after must leave at least two samples before the horizon, "
                         f"got {after}")
    span = t[late][-1] - t[late][0]
    tv = (np.abs(np.diff(result["v"][:, late], axis=1)).sum(axis=1)
          + np.abs(np.diff(result["omega"][:, late], axis=1)).sum(axis=1))
    return tv / span


#: Verify mode's share of a stored sensitivity map's points run again, and the fewest.
RECHECK_SHARE = 0.1
RECHECK_MIN = 3


def _recheck(arguments: dict, table):
    """Verify mode's check of a stored sensitivity map: a seeded sample of its points run
    again, each as a one-point map (every point runs the same cases with the same seed),
    and compared with the stored rows."""
    picks = recheck_sample(len(table), RECHECK_SHARE, RECHECK_MIN)
    size = len(picks)
    (xn, xs), (yn, ys) = arguments["x"], arguments["y"]
    points = [(xv, yv) for xv in xs for yv in ys]          # the map's own order
    for i in picks:
        xv, yv = points[i]
        fresh = sensitivity_map.uncached(**{**arguments, "x": (xn, [xv]), "y": (yn, [yv])})
        if not fresh.equals(table.iloc[[int(i)]]):
            return False, f"point {xn} = {xv}, {yn} = {yv} of {size} re-run"
    return True, f"{size} of its {len(table)} points re-run"


@stored("sensitivity_map", ignore=("executor",), check=_recheck)
def sensitivity_map(x: tuple[str, list], y: tuple[str, list], *,
                    options: Options | None = None, disturbance: Disturbance | None = None,
                    cases=None, seed: int = 0, after: float = 20.0,
                    tolerance: Tolerance = CONVERGED, executor=None):
    """The six scenarios (or ``cases``) at every point of the grid ``x`` by ``y``.

    Parameters
    ----------
    x, y : tuple
        ``(name, values)``: a name of :data:`PARAMETERS` and the values it takes.
    options : Options, optional
        Everything not on the grid; default ``Options()`` (the 1 kHz sampled system).
    disturbance : Disturbance, optional
        Default none (``Disturbance(kind="none")``): the chattering the switching causes,
        not the disturbance's own variation.
    cases : list of Case, optional
        Default: the six scenarios.
    seed : int
        Seed of every batch.
    after : float
        Start of the chattering window (s).
    tolerance : Tolerance
        What counts as converged.
    executor : concurrent.futures.Executor, optional
        Runs the points as tasks, as :func:`~polarsmc.studies.experiments.parallel_summary` does
        (a spawn process pool, a dask client's executor); default: one after the other
        here.  Each point is one batch with its own seed, so the table does not depend
        on the executor.

    Returns
    -------
    DataFrame
        Indexed by ``(x, y)``; columns ``converged`` (count), ``runs``, ``settling_time``
        (the largest among the converged runs, NaN if none), ``chattering`` (the largest
        :func:`chattering_index`) and ``statuses`` (the runs' statuses, joined).
    """
    import pandas as pd

    (xn, xs), (yn, ys) = x, y
    if xn == yn:
        raise ValueError(f"x and y must name different parameters, got {xn!r} twice")
    base = scenarios() if cases is None else cases
    dist = Disturbance(kind="none") if disturbance is None else disturbance
    points = [(xv, yv) for xv in xs for yv in ys]
    tasks = [(base, *with_parameters({xn: xv, yn: yv}, options=options), dist, seed, after,
              tolerance) for xv, yv in points]
    rows = run_tasks(_cell, tasks, executor=executor)
    frame = pd.DataFrame(rows, index=pd.MultiIndex.from_tuples(points, names=[xn, yn]))
    return frame.astype({"converged": int, "runs": int, "settling_time": float,
                         "chattering": float})


def _cell(cases, gains, options, disturbance, seed, after, tolerance) -> dict:
    """One point of :func:`sensitivity_map` (module level, so a process pool can run it)."""
    res = simulate(cases, gains=gains, options=options, disturbance=disturbance, seed=seed,
                   record_interval=options.dt)
    summary = res.summary()
    ok = tolerance.met(summary).to_numpy()
    settle = summary["settling_time"].to_numpy()[ok]
    chatter = chattering_index(res, after=after)
    return {"converged": int(ok.sum()), "runs": len(ok),
            "settling_time": float(settle.max()) if ok.any() else float("nan"),
            "chattering": (float(np.nanmax(chatter)) if np.isfinite(chatter).any()
                           else float("nan")),
            "statuses": ",".join(res.status)}
