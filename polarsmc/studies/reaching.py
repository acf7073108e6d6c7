"""Does a law meet the reaching law (26) along its runs?  The check of
:doc:`13_repaired` and of ``tests/test_repaired.py``, in one place.

Along recorded runs of the continuous system, :func:`~polarsmc.studies.repair.
reaching_residual` compares the recorded ``ds/dt`` with ``-Q s - P sat(s) - A f``;
:func:`reaching_summary` turns one run's comparison into the numbers a verdict rests on
(the largest relative error, the same for the foil that leaves ``A`` out, how often ``V =
|s|^2 / 2`` rises), and :func:`reaching_table` runs Scenarios 1 and 4 under each kind of
disturbance and tabulates them.  :func:`reaching_escape` reads a run that stopped during
reaching: did ``s`` still follow ``-Q s`` while the angular velocity escaped?
"""

from __future__ import annotations

import numpy as np

from ..model.scenarios import scenario
from ..sim.params import Disturbance
from ..sim.simulate import simulate
from .repair import reaching_residual

__all__ = ["reaching_summary", "reaching_table", "reaching_escape"]


def _relative_error(res) -> float:
    rate = res[["rate1", "rate2"]].to_numpy()
    err = np.abs(res[["ds1", "ds2"]].to_numpy() - rate)
    return float((err / (1 + np.abs(rate))).max()) if len(res) else np.nan


def reaching_summary(result, run: int = 0) -> dict:
    """The reaching check along one recorded run, as numbers.

    Parameters
    ----------
    result : SimResult
        A run of the continuous system recorded at a fine interval.
    run : int
        Which run.

    Returns
    -------
    dict
        ``status``; ``instants`` (how many instants the check uses, see
        :func:`~polarsmc.studies.repair.reaching_residual`); ``error``, the largest
        ``|ds/dt - r| / (1 + |r|)`` for the formula's rate ``r``; ``error without A``, the
        same for the foil ``-Q s - P sat(s) - f``; ``V rises``, the share of those instants
        where ``dV/dt > 0``; ``V falls``, whether ``dV/dt < 0`` at every one; ``bound
        negative``, whether the proof's bound on ``dV/dt`` is negative at every one; and
        ``within bound``, whether ``dV/dt`` stays below that bound (to ``1e-3`` relative).
    """
    res = reaching_residual(result, run)
    foil = reaching_residual(result, run, amplify=False)
    dv, bound = res["dV"], res["bound_dV"]
    return {"status": result.status[run], "instants": len(res),
            "error": _relative_error(res), "error without A": _relative_error(foil),
            "V rises": (dv > 0).mean(), "V falls": bool((dv < 0).all()),
            "bound negative": bool((bound < 0).all()),
            "within bound": bool((dv <= bound + 1e-3 * (1 + bound.abs())).all())}


def reaching_table(options, kinds, *, runs=(1, 4), law: str | None = None,
                   bound: float = 0.5, sample_period: float = 0.01,
                   duration: float = 3.0, record_interval: float = 1e-3):
    """The reaching check along Scenarios ``runs`` under each kind of disturbance.

    Parameters
    ----------
    options : Options
        The law and system (the check is meant for ``system="continuous"``).
    kinds : iterable of str
        Disturbance kinds (``Disturbance(kind=...)``), each at ``bound`` and evaluated
        every ``sample_period``.
    runs : tuple of int
        Scenario numbers.
    law : str, optional
        A name for the law; if given, the table's first column.
    bound : float
        The disturbance's bound ``f_m``.
    sample_period : float
        How often the disturbance is drawn or evaluated (s).
    duration : float
        Length of each run (s).
    record_interval : float
        Recording interval, which is the central difference's step (s).

    Returns
    -------
    DataFrame
        One row per kind and scenario: ``f`` (the kind), ``scenario`` and the columns of
        :func:`reaching_summary`.

    Examples
    --------
    >>> from polarsmc import Options
    >>> t = reaching_table(Options(controller="repaired", system="continuous"),
    ...                    ["none"], runs=(1,), duration=0.5)
    >>> bool(t["error"].iloc[0] < 1e-3)
    True
    """
    import pandas as pd

    rows = []
    for kind in kinds:
        d = Disturbance(kind=kind, bound=bound, sample_period=sample_period)
        r = simulate([scenario(i) for i in runs], options=options, disturbance=d,
                     record_interval=record_interval, duration=duration)
        for i, n in enumerate(runs):
            head = {} if law is None else {"law": law}
            rows.append({**head, "f": kind, "scenario": n, **reaching_summary(r, i)})
    return pd.DataFrame(rows)


def reaching_escape(result, run: int = 0, q: float | None = None) -> dict:
    """A run that stopped: how ``|s|`` and ``|omega|`` moved until its last finite
    instant, against the decay ``|s(0)| exp(-q t)`` that ``-Q s`` alone would give.

    Parameters
    ----------
    result : SimResult
        A recorded run.
    run : int
        Which run.
    q : float, optional
        The decay rate (default: the run's ``q1``).

    Returns
    -------
    dict
        ``t_end`` (the last instant where ``|s|`` and ``omega`` are finite), ``s0``,
        ``s_end`` and ``s_min`` (``|s|`` at the start, at ``t_end`` and its least),
        ``predicted`` (``s0 exp(-q t_end)``), ``omega_max`` (the largest ``|omega|``) and
        ``min_det`` (the run's smallest ``D``).
    """
    q = result.gains[run].q1 if q is None else q
    s_abs = np.hypot(result["s1"][run], result["s2"][run])
    om = np.abs(result["omega"][run])
    live = np.isfinite(s_abs) & np.isfinite(om)
    t_live = result.time[live]
    return {"t_end": float(t_live[-1]), "s0": float(s_abs[live][0]),
            "s_end": float(s_abs[live][-1]), "s_min": float(s_abs[live].min()),
            "predicted": float(s_abs[live][0] * np.exp(-q * t_live[-1])),
            "omega_max": float(om[live].max()),
            "min_det": float(result.summary()["min_det"][run])}
