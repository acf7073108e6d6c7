
"""Studies built on :func:`~polarsmc.sim.simulate.simulate`: the book's evidence as tested
functions.

* convergence criteria (:data:`CONVERGED`, :data:`AT_POINT`), shared by the tests and the book;
* random initial postures and the study of a controller from them
  (:func:`random_postures`, :func:`initial_posture_study`);
* a sweep over variants of the parameters (:func:`sweep`, :func:`verdict`);
* the determinant ``D`` along a recorded run (:func:`determinant_along`) and
  :func:`remark3_margin`;
* the claims of the paper as checks that return their evidence (:mod:`polarsmc.studies.claims`
  assembles them into the book's ledger).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model.case import Case
from ..laws.sliding import determinant, g_of_errors
from ..base.enums import Mode, Signum
from ..model.kinematics import wrap_angle
from ..sim.packing import law_gains
from ..sim.params import Disturbance, Options, ParameterError
from ..model.reference import Posture
from ..model.scenarios import scenarios
from ..sim.simulate import simulate
from .store import recheck_sample, stored

__all__ = ["Tolerance", "CONVERGED", "AT_POINT", "SCENARIO4_SPEED", "random_postures",
           "initial_posture_study", "sweep", "verdict", "determinant_along", "g_along",
           "remark3_margin", "follows_negative_speed", "run_tasks", "parallel_summary", "lyapunov_along", "lyapunov_rises", "stays_bounded"]


@dataclass(frozen=True)
class Tolerance:
    """A convergence criterion on the final errors.

    The defaults are the settling tolerances of :class:`~polarsmc.sim.params.Options`
    (``settle_distance``, ``settle_heading``), so "converged" and "settled" share one
    definition of 5 cm and 0.02 rad.

    Parameters
    ----------
    distance : float
        Largest final planar distance to the reference (m).
    heading : float
        Largest final ``|theta_e|`` (rad).

    Examples
    --------
    >>> Tolerance() == CONVERGED, CONVERGED.distance == Options().settle_distance
    (True, True)
    """

    distance: float = Options().settle_distance
    heading: float = Options().settle_heading

    def met(self, summary):
        """Which runs of a summary ended ``ok`` within the tolerance (see
        :func:`polarsmc.sim.metrics.converged`)."""
        from ..sim.metrics import converged

        return converged(summary, self.distance, self.heading)


#: The book's criterion for "converged": within 5 cm and 0.02 rad at the end.
CONVERGED = Tolerance()
#: For the fixed point of Scenario 2, where the heading controller has the last word.
AT_POINT = Tolerance(heading=0.01)
#: Scenario 4's check that v_c follows the negative v_r: after ``t_after`` s v_c < 0, and
#: at the end within ``tolerance`` m/s of v_r.
SCENARIO4_SPEED = {"t_after": 5.0, "tolerance": 0.05}


def random_postures(n: int, *, seed: int, rho_max: float = 60.0) -> list[Posture]:
    """``n`` robot postures, ``rho`` uniform on [0, rho_max], both angles on [-pi, pi).

    Parameters
    ----------
    n : int
        How many.
    seed : int
        Seed of the NumPy generator that draws them.
    rho_max : float
        Largest distance from the origin (m).

    Returns
    -------
    list of Posture
    """
    rng = np.random.default_rng(seed)
    return [Posture(rng.uniform(0.0, rho_max), rng.uniform(-np.pi, np.pi),
                    rng.uniform(-np.pi, np.pi)) for _ in range(n)]


#: Verify mode's share of a stored initial-posture study's runs run again, and the fewest.
RECHECK_SHARE = 0.05
RECHECK_MIN = 16


def _posture_cases(reference, postures, label, which):
    return [Case(reference=reference, robot=postures[i], label=f"{label}{i}") for i in which]


def _recheck_postures(arguments: dict, stored):
    """Verify mode's check of a stored :func:`initial_posture_study`: a seeded sample of
    its runs run again, each from its own posture with its own stream of the batch's
    seed (:func:`~polarsmc.sim.arguments.as_seed_sequences`: run ``i`` draws from the
    root's ``i``-th child whatever the batch), and compared with the stored rows."""
    from ..sim.arguments import as_seed_sequences

    n = len(arguments["postures"])
    sample = recheck_sample(n, RECHECK_SHARE, RECHECK_MIN)
    size = len(sample)
    streams = as_seed_sequences(arguments["seed"], n)
    cases = _posture_cases(arguments["reference"], arguments["postures"],
                           arguments["label"], sample)
    result = simulate(cases, seed=[streams[i] for i in sample],
                      options=arguments["options"], disturbance=arguments["disturbance"],
                      record_interval=None)
    fresh = result.summary()
    fresh["converged"] = arguments["tolerance"].met(fresh)
    kept = stored["summary"].iloc[sample].reset_index(drop=True)
    same = fresh.drop(columns="run").equals(kept.drop(columns="run"))
    return same, f"{size} of its {n} runs re-run"


@stored("initial_posture_study", check=_recheck_postures)
def initial_posture_study(reference, postures, *, options: Options | None = None,
                          disturbance: Disturbance | None = None, seed=0,
                          tolerance: Tolerance = CONVERGED, label: str = "run"):
    """Run a reference from every posture and summarise.

    Parameters
    ----------
    reference : Reference
        The reference all runs track.
    postures : list of Posture
        The robot's initial postures (e.g. :func:`random_postures`).
    options : Options, optional
        Simulator options (e.g. the controller).
    disturbance : Disturbance, optional
        Default: Section IV's Gaussian.
    seed : int
        Root seed of the batch.
    tolerance : Tolerance
        What counts as converged.
    label : str
        Prefix of the runs' labels.

    Returns
    -------
    dict
        ``cases`` and ``result`` (summary only), ``summary`` (DataFrame, with a boolean
        ``converged`` column), and the shares ``converged``, ``failed`` (diverged or
        singular) and the ``median_settling_time`` of the converged runs.
    """
    cases = _posture_cases(reference, postures, label, range(len(postures)))
    result = simulate(cases, seed=seed, options=options, disturbance=disturbance,
                      record_interval=None)
    summary = result.summary()
    ok = tolerance.met(summary)
    summary["converged"] = ok
    return {"cases": cases, "result": result, "summary": summary,
            "converged": float(ok.mean()), "failed": float((summary.status != "ok").mean()),
            "median_settling_time": float(summary.loc[ok, "settling_time"].median())}


def verdict(summary, tolerance: Tolerance = CONVERGED) -> dict:
    """One row on a batch: did every run finish, how far from converged is the worst.

    Parameters
    ----------
    summary : DataFrame
        :meth:`SimResult.summary`.
    tolerance : Tolerance
        For the ``converged`` count.

    Returns
    -------
    dict
        ``all ok`` (every run finished, converged or not), ``converged`` (how many met the
        tolerance), the largest final distance (m), final ``|theta_e|`` (rad) and settling
        time (s).
    """
    return {"all ok": bool((summary["status"] == "ok").all()),
            "converged": int(tolerance.met(summary).sum()),
            "max final distance (m)": float(summary["position_error"].max()),
            "max final |theta_e| (rad)": float(summary["heading_error"].abs().max()),
            "max settling time (s)": float(summary["settling_time"].max())}


def sweep(variants: dict, *, cases=None, seed=0, tolerance: Tolerance = CONVERGED):
    """Re-run a batch once per variant and tabulate :func:`verdict`.

    Parameters
    ----------
    variants : dict
        Name -> keyword arguments of :func:`~polarsmc.sim.simulate.simulate` (``options``,
        ``switching``, ``disturbance``, ``gains``, ``seed``, ``cases``...).
    cases : list of Case, optional
        Default: the six scenarios.
    seed : int
        Seed unless a variant gives its own.
    tolerance : Tolerance
        What counts as converged.

    Returns
    -------
    DataFrame
        One row per variant.
    """
    import pandas as pd

    base = scenarios() if cases is None else cases
    rows = {}
    for name, kw in variants.items():
        kw = dict(kw)
        res = simulate(kw.pop("cases", base), seed=kw.pop("seed", seed), record_interval=None,
                       **kw)
        rows[name] = verdict(res.summary(), tolerance)
    return pd.DataFrame(rows).T


def determinant_along(result, run: int = 0, k0: float | None = None) -> np.ndarray:
    """``D = 1 + k0 sgn(s_theta) g2`` at each recorded instant of a run (``sgn`` replaced
    by ``h'`` of the smoothed surface, ``Repaired.smooth_width``).

    In the exact reading the law divides by ``D``; in the kinematic reading ``D``
    multiplies ``u2`` in ``ds2/dt``, so where ``D < 0`` the reaching law of ``s2`` is
    reversed.  The switch values are those of the run's options.

    Parameters
    ----------
    result : SimResult
        A recorded result.
    run : int
        Which run.
    k0 : float, optional
        Default: the run's own gain (the repaired controller's, with
        ``controller="repaired"``).

    Returns
    -------
    ndarray
        One value per recorded instant (NaN after the run stopped).
    """
    lg = law_gains(result.gains[run], result.options)
    k0 = lg.k0 if k0 is None else k0
    g, s_theta, mode = g_along(result, run)
    out = np.full(result.time.size, np.nan)
    for j in np.flatnonzero(np.isfinite(mode)):
        out[j] = determinant(k0, s_theta[j], g[j, 1], lg.w_theta)
    return out


def g_along(result, run: int = 0):
    """``g`` of the surface in force (the switches of the run's options, the row sign of
    its mode), ``s_theta`` and the mode at each recorded instant of a run.

    Parameters
    ----------
    result : SimResult
        A recorded result.
    run : int
        Which run.

    Returns
    -------
    tuple of ndarray
        ``g`` (shape ``(n, 2)``), ``s_theta`` and ``mode`` (shape ``(n,)``); NaN after
        the run stopped.
    """
    signum = Signum.from_name(result.options.signum)
    width = result.options.boundary_layer
    cols = [result[n][run] for n in ("phi", "theta", "rho_e", "phi_e", "mode")]
    g = np.full((result.time.size, 2), np.nan)
    for j, (phi, theta, rho_e, phi_e, mode) in enumerate(zip(*cols)):
        if np.isfinite(mode):
            g[j] = g_of_errors(phi - theta, rho_e, phi_e, signum, width, int(mode))
    return g, np.asarray(result["s_theta"][run], float), np.asarray(result["mode"][run], float)


def lyapunov_along(result, run: int = 0):
    """The proof's ``V = s^T s / 2`` (27) along a recorded run and its rate.

    ``dV`` is the forward difference of ``V`` over each record interval, taken only where
    the position law (17)/(20) or (32)/(33) is in force at both ends (the heading mode has
    another ``s``); elsewhere it is NaN.  A rise that the rounding of ``V`` cannot explain
    is ``dV > 0`` with ``V(t + h) - V(t) > 1e-12 (1 + V(t))``.

    Parameters
    ----------
    result : SimResult
        A recorded result.
    run : int
        Which run.

    Returns
    -------
    DataFrame
        Columns ``t`` (s), ``V``, ``dV`` (1/s), ``rises`` (bool), ``s_max`` (``max |s_i|``).
    """
    import pandas as pd

    s1, s2, mode = (np.asarray(result[n][run], float) for n in ("s1", "s2", "mode"))
    V = 0.5 * (s1 * s1 + s2 * s2)
    h = np.diff(result.time)
    position = (mode == Mode.POSITION) | (mode == Mode.REVERSE)
    both = position[:-1] & position[1:] & (mode[:-1] == mode[1:])
    step = np.where(both, np.diff(V), np.nan)
    dV = np.append(step / h, np.nan)
    rises = np.append(both & (step > 1e-12 * (1.0 + V[:-1])), False)
    return pd.DataFrame({"t": result.time, "V": V, "dV": dV, "rises": rises,
                         "s_max": np.maximum(np.abs(s1), np.abs(s2))})


def lyapunov_rises(result, run: int = 0, *, outside: float = 0.0) -> dict:
    """How often and how much ``V`` of (27) rises along a run, where (28) says it falls.

    Parameters
    ----------
    result : SimResult
        A recorded result.
    run : int
        Which run.
    outside : float
        Count only the instants with ``max |s_i| > outside`` (e.g. the boundary layer's
        width, inside which saturation does not promise ``dV < 0``).

    Returns
    -------
    dict
        ``share`` of the position-law intervals (with ``max |s_i| > outside``) on which
        ``V`` rises, ``first`` rise (s, NaN if none), ``decades``: the largest rise of
        ``log10 V`` above its running minimum (``V`` floored at 1e-10).
    """
    lv = lyapunov_along(result, run)
    counted = lv["dV"].notna() & (lv["s_max"] > outside)
    rises = lv["rises"] & counted
    logv = np.log10(np.maximum(lv["V"].to_numpy(), 1e-10))   # below 1e-10: rounding
    ok = np.isfinite(logv)
    decades = float(np.max(logv[ok] - np.minimum.accumulate(logv[ok]))) if ok.any() else 0.0
    return {"share": float(rises.sum() / max(int(counted.sum()), 1)),
            "first": float(lv["t"][rises].iloc[0]) if rises.any() else float("nan"),
            "decades": decades}


@stored("stays_bounded")
def stays_bounded(options: Options, disturbance: Disturbance, *, horizon: float = 120.0,
                  split: float = 30.0, seed=0) -> dict:
    """Remark 2's boundedness over a whole run: for each of the six scenarios run to
    ``horizon``, whether it ends ``ok`` and its distance and ``|theta_e|`` after ``split``
    never exceed their largest values before it.

    Parameters
    ----------
    options : Options
        The system and law.
    disturbance : Disturbance
        The disturbance.
    horizon, split : float
        Length of the runs and the end of their first part (s).
    seed : int
        Seed of the disturbance.

    Returns
    -------
    dict
        Scenario label -> bool.
    """
    res = simulate(scenarios(duration=horizon), options=options, disturbance=disturbance,
                   record_interval=0.01, seed=seed)
    late = res.time > split
    out = {}
    for i, lab in enumerate(res.labels):
        d, h = res["distance"][i], np.abs(res["theta_e"][i])
        out[lab] = bool(res.status[i] == "ok"
                        and np.nanmax(d[late]) <= np.nanmax(d[~late])
                        and np.nanmax(h[late]) <= np.nanmax(h[~late]))
    return out


def remark3_margin(result) -> float:
    """Smallest ``| |phi_c - theta_c| - pi/2 |`` over every recorded instant of every run:
    how close the runs pass to the posture that the constraint of the paper's [14]
    excludes (Remark 3).

    Parameters
    ----------
    result : SimResult
        A recorded result.

    Returns
    -------
    float
        The margin (rad).
    """
    alpha = wrap_angle(np.asarray(result["phi"] - result["theta"], dtype=float))
    return float(np.nanmin(np.abs(np.abs(alpha) - np.pi / 2)))


def follows_negative_speed(result, run: int, *, t_after: float = SCENARIO4_SPEED["t_after"],
                           tolerance: float = SCENARIO4_SPEED["tolerance"]) -> dict:
    """Scenario 4's claim that ``v_c`` follows the negative ``v_r``.

    Parameters
    ----------
    result : SimResult
        A recorded result.
    run : int
        Which run.
    t_after : float
        From when on ``v_c`` must be negative (s).
    tolerance : float
        Largest final ``|v_c - v_r|`` (m/s).

    Returns
    -------
    dict
        ``negative_after`` (bool), ``final_gap`` (m/s) and ``holds`` (bool).
    """
    v = result["v"][run]
    late = result.time > t_after
    negative = bool(np.all(v[late] < 0))
    gap = float(abs(v[-1] - result["v_r"][run][-1]))
    return {"negative_after": negative, "final_gap": gap, "holds": negative and gap < tolerance}


def run_tasks(function, tasks, *, executor=None, done=None) -> list:
    """``[function(*task) for task in tasks]``, each task on ``executor`` if one is given.

    The results come back in the order of ``tasks`` whoever computes them, so a study
    that splits its work into seeded tasks gets the same table in-process, on a process
    pool or on a dask cluster.

    Parameters
    ----------
    function : callable
        A module-level function (so that a process pool can pickle it).
    tasks : list of tuple
        The positional arguments of each call.
    executor : concurrent.futures.Executor, optional
        Runs every task at once (``submit``); default: one after the other, here.
    done : callable, optional
        Called with each task once its result is in, in the order of ``tasks`` (e.g. to
        advance a progress bar).

    Returns
    -------
    list
        The results, in the order of ``tasks``.

    Examples
    --------
    >>> from concurrent.futures import ThreadPoolExecutor
    >>> with ThreadPoolExecutor(2) as pool:
    ...     run_tasks(pow, [(2, 3), (3, 2)], executor=pool)
    [8, 9]
    """
    out = []
    if executor is None:
        for task in tasks:
            out.append(function(*task))
            if done is not None:
                done(task)
        return out
    futures = [executor.submit(function, *task) for task in tasks]
    for future, task in zip(futures, tasks):
        out.append(future.result())
        if done is not None:
            done(task)
    return out


def _summary_chunk(cases, seeds, kwargs):
    """One task of :func:`parallel_summary` (a module-level function, so it pickles)."""
    res = simulate(cases, seed=list(seeds), record_interval=None, **kwargs)
    return res.summary_records()


def parallel_summary(cases, *, executor=None, chunk: int = 2000, seed=0, progress=None,
                     **kwargs):
    """Summaries of many runs, computed in chunks by any ``concurrent.futures.Executor``.

    Each run draws from the ``i``-th child of ``SeedSequence(seed)`` whatever chunk or
    worker runs it, so the table is bit-identical to one :func:`simulate` call over all
    the cases, in-process or on a process pool or a dask cluster.  Only summaries come
    back (no time series): memory stays small.

    Parameters
    ----------
    cases : list of Case
        The runs.
    executor : concurrent.futures.Executor, optional
        ``ProcessPoolExecutor`` (with ``mp_context=multiprocessing.get_context("spawn")``
        or ``"forkserver"``: numba's worker threads make a forked child unsafe, and a
        pool that forks is refused with a ParameterError),
        ``distributed.Client.get_executor()``...; default: run the chunks here, one after
        the other (each one uses numba's threads).
    chunk : int
        Runs per task.
    seed : int or SeedSequence
        Root of the runs' seeds.
    progress : callable, optional
        Called with the number of runs finished after each chunk (e.g. a tqdm bar's
        ``update``).
    **kwargs
        Passed to :func:`~polarsmc.sim.simulate.simulate` (``options``, ``gains``,
        ``disturbance``, ``switching``, ``duration``).

    Returns
    -------
    DataFrame
        One row per case, in the order of ``cases``; ``run`` is the case's index.
    """
    import pandas as pd

    from ..sim.arguments import as_cases, as_seed_sequences

    start = getattr(getattr(executor, "_mp_context", None), "get_start_method", None)
    if start is not None and start() == "fork":
        raise ParameterError("executor: a process pool that forks its workers is unsafe "
                             "here (numba's threads do not survive a fork); create it with "
                             "mp_context=multiprocessing.get_context('spawn') or "
                             "'forkserver'")
    cases = as_cases(cases)
    seeds = as_seed_sequences(seed, len(cases))
    bounds = [(a, min(a + chunk, len(cases))) for a in range(0, len(cases), chunk)]
    tasks = [(cases[a:b], seeds[a:b], kwargs) for a, b in bounds]
    done = None if progress is None else (lambda task: progress(len(task[0])))
    chunks = run_tasks(_summary_chunk, tasks, executor=executor, done=done)
    frame = pd.DataFrame([row for rows in chunks for row in rows])
    frame["run"] = np.arange(len(frame))
    return frame
