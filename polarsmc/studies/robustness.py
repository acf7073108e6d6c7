"""The paper's controller and a baseline pushed past the paper's conditions (the book's
chapter "Beyond the paper").

* :func:`late_rms`, the RMS distance after the transient, and :func:`controller_table`,
  several controllers on the same cases under several disturbances;
* :func:`negative_determinant_share`, how often ``D < 0`` just before runs fail (or early
  in runs that converge);
* :func:`disturbance_classes`, the final errors under each class of disturbance, and
  :func:`held_gaussian_rms`, the error as the Gaussian is held for longer;
* :func:`converged_grid`, scenarios converged per value of one option and controller.
"""

from __future__ import annotations

import numpy as np

from .experiments import CONVERGED, determinant_along, sweep
from ..model.scenarios import scenarios
from ..sim.params import Disturbance, Options
from ..sim.simulate import simulate

__all__ = ["CONT", "TABLE_COLUMNS", "MEETS", "late_rms", "controller_table",
           "negative_determinant_share", "disturbance_classes", "held_gaussian_rms",
           "converged_grid"]

CONT = Options(system="continuous")
#: The columns of :func:`controller_table`.
TABLE_COLUMNS = ["converged", "settling_time", "iae", "peak_v", "peak_omega", "rms"]
#: The verdict column of :func:`disturbance_classes`.
MEETS = "meets 5 cm / 0.02 rad"


def late_rms(result, after: float = 20.0, axis: int | None = 1):
    """RMS of the recorded distance from ``t = after`` on (NaN samples skipped).

    Parameters
    ----------
    result : SimResult
        A recorded batch.
    after : float
        Start of the window (s).
    axis : int or None
        1: one value per run; None: one over the whole batch.

    Returns
    -------
    ndarray or float
    """
    late = result.time >= after
    return np.sqrt(np.nanmean(result["distance"][:, late] ** 2, axis=axis))


def controller_table(controllers: dict, disturbances: dict, cases, *, seed=0,
                     after: float = 20.0, record_interval: float = 0.01,
                     tolerance=CONVERGED):
    """Each controller on ``cases`` under each disturbance: verdicts and metrics.

    Parameters
    ----------
    controllers : dict
        Name -> Options.
    disturbances : dict
        Name -> Disturbance.
    cases : list of Case
        The runs of every batch.
    seed : int
        Root seed of every batch.
    after : float
        Start (s) of the window of :func:`late_rms`.
    record_interval : float
        Recording interval of the runs (s).
    tolerance : Tolerance
        What counts as converged.

    Returns
    -------
    DataFrame
        Indexed by ``(f, controller, label)``, sorted by ``f`` then controller, with the
        columns :data:`TABLE_COLUMNS` (``rms``: :func:`late_rms`).
    """
    import pandas as pd

    rows = {}
    for dist_name, dist in disturbances.items():
        for name, opt in controllers.items():
            res = simulate(cases, seed=seed, options=opt, disturbance=dist,
                           record_interval=record_interval)
            f = res.summary().set_index("label")
            f["rms"] = late_rms(res, after)
            f["converged"] = tolerance.met(f)
            rows[(dist_name, name)] = f[TABLE_COLUMNS]
    return pd.concat(rows, names=["f", "controller"]).sort_index(
        level=["f", "controller"], sort_remaining=False)


def negative_determinant_share(study: dict, runs, *, window: float, failing: bool,
                               options: Options = CONT, horizon: float = 2.0) -> float:
    """Mean share of the samples with ``D < 0`` over some runs of a posture study.

    Each run ``i`` is repeated alone from its own seed with records every 1 ms
    (:func:`~polarsmc.studies.experiments.determinant_along`).  A failing run is repeated
    to the whole second after it ended and examined over its last ``window`` s; a
    converging one is run for ``horizon`` s and examined over its first ``window`` s.

    Parameters
    ----------
    study : dict
        :func:`~polarsmc.studies.experiments.initial_posture_study`'s result.
    runs : iterable of int
        Indices of the runs.
    window : float
        Length of the window examined (s).
    failing : bool
        Whether the runs are failing ones.
    options : Options
        Options of the repeats (those of the study).
    horizon : float
        Duration of the repeat of a converging run (s).

    Returns
    -------
    float
        Mean over the runs of the share of their window's samples with ``D < 0``.
    """
    cases, res = study["cases"], study["result"]
    shares = []
    for i in runs:
        duration = float(np.ceil(res.t_end[i] + 1e-9)) if failing else horizon
        r = simulate(cases[i], seed=[res.seeds[i]], record_interval=1e-3,
                     duration=duration, options=options)
        D = determinant_along(r)
        end = r.t_end[0]
        if failing:
            k = (r.time <= end) & (r.time >= end - window)
        else:
            k = r.time <= window
        shares.append(float(np.mean(D[k] < 0)))
    return np.mean(shares)


def disturbance_classes(classes: dict, cases=None, *, options: Options = CONT, seed=0,
                        tolerance=CONVERGED):
    """Final status and errors of ``cases`` under each disturbance.

    Parameters
    ----------
    classes : dict
        Name -> Disturbance.
    cases : list of Case, optional
        Default: the six scenarios.
    options : Options
        Default: the continuous system.
    seed : int
        Root seed of each batch.
    tolerance : Tolerance
        The criterion of the :data:`MEETS` column.

    Returns
    -------
    DataFrame
        Indexed by ``(disturbance, label)``: ``status``, ``position_error``,
        ``heading_error`` and :data:`MEETS`.
    """
    import pandas as pd

    finals = {}
    for name, d in classes.items():
        f = simulate(scenarios() if cases is None else cases, options=options,
                     disturbance=d, seed=seed,
                     record_interval=None).summary().set_index("label")
        f[MEETS] = tolerance.met(f)
        finals[name] = f[["status", "position_error", "heading_error", MEETS]]
    return pd.concat(finals, names=["disturbance"])


def held_gaussian_rms(sample_periods, case, *, runs: int = 4, options: Options = CONT,
                      after: float = 20.0):
    """RMS distance after ``after`` of ``runs`` seeds of ``case`` as the Gaussian
    disturbance is held for each sample period.

    Parameters
    ----------
    sample_periods : iterable of float
        ``Disturbance(sample_period=...)`` of each batch (s).
    case : Case
        The run, repeated with seeds ``0 .. runs - 1``.
    runs : int
        Number of seeds.
    options : Options
        Default: the continuous system.
    after : float
        Start of the window (s).

    Returns
    -------
    Series
        Indexed by the sample period in ms: :func:`late_rms` over the whole batch.
    """
    import pandas as pd

    held = {}
    for T_f in sample_periods:
        res = simulate([case] * runs, seed=list(range(runs)), options=options,
                       disturbance=Disturbance(sample_period=T_f), record_interval=0.01)
        held[T_f * 1e3] = float(late_rms(res, after, axis=None))
    held = pd.Series(held, name=f"RMS distance, last {case.duration - after:g} s (m)")
    held.index.name = "sample period of the Gaussian (ms)"
    return held


def converged_grid(values, controllers: dict, cases, *, vary, key=None):
    """Number of ``cases`` converged for each value of one option and each controller.

    Parameters
    ----------
    values : iterable
        The values of the option.
    controllers : dict
        Name -> Options.
    cases : list of Case
        The runs.
    vary : callable
        ``vary(options, value)`` -> the options with the value set.
    key : callable, optional
        ``key(value)``, the row label (default: the value).

    Returns
    -------
    DataFrame
        Values by controllers, integers (:func:`~polarsmc.studies.experiments.sweep`'s
        ``converged``).
    """
    key = (lambda v: v) if key is None else key
    table = sweep({(key(v), name): dict(options=vary(opt, v))
                   for v in values for name, opt in controllers.items()}, cases=cases)
    return table["converged"].astype(int).unstack()
