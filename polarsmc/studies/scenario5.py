"""Scenario 5 read four ways (:doc:`06_scenarios`): Table II prints a reference that
recedes from the origin, while the text says the distance from the origin becomes small.
:func:`reading_table` tabulates, for each reading of the table, where the reference
starts, when it comes within ``rho_eps`` of the origin, whether the robot follows it
there over several seeds, which controller tracks it and with what sign of ``v_c``.
"""

from __future__ import annotations

import numpy as np

from ..base.enums import Mode
from ..sim.metrics import converged

__all__ = ["reading_table"]


def reading_table(runs, names, n_seeds: int, *, windows: dict, rho_eps: float):
    """One row per reading of Scenario 5.

    Parameters
    ----------
    runs : SimResult
        The readings' runs, ``n_seeds`` consecutive runs (seeds) per reading, in the
        order of ``names``.
    names : list of str
        The readings.
    n_seeds : int
        Runs per reading.
    windows : dict
        Per reading, the end of its first run's transient (s): "while tracking" means
        after it and before the reference comes within ``rho_eps``.
    rho_eps : float
        The supervisor's radius (``Options.rho_eps``).

    Returns
    -------
    DataFrame
        Columns ``reference start x, y (m)``, ``reference within rho_eps from (s)``
        (NaN if never), ``largest final rho_c (m)``, ``seeds converged (count)``,
        ``latest settling (s)``, ``controller while tracking`` (the mode's label at the
        first instant), ``v_c while tracking`` (``negative``, ``positive`` or ``both
        signs``) and ``peak wheel torque (N m)``; all but the counts and the largest
        values are of the first seed's run.
    """
    import pandas as pd

    summary = runs.summary()
    summary["reading"] = np.repeat(names, n_seeds)
    summary["ok"] = converged(summary)
    rows = {}
    for j, name in enumerate(names):
        first, g = j * n_seeds, summary[summary["reading"] == name]
        t, inside = runs.time, runs["rho_r"][first] < rho_eps
        t_in = t[np.argmax(inside)] if inside.any() else np.nan
        k = (t >= windows[name]) & ~inside
        v = runs["v"][first][k]
        rows[name] = {
            "reference start x, y (m)": np.round(
                runs.cases[first].reference.start.cartesian()[:2], 1).tolist(),
            "reference within rho_eps from (s)": t_in,
            "largest final rho_c (m)": runs.final_value("rho")[g.index].max(),
            "seeds converged (count)": int(g["ok"].sum()),
            "latest settling (s)": g[["settling_time",
                                      "heading_settling_time"]].max().max(),
            "controller while tracking": Mode(int(runs["mode"][first][k][0])).label,
            "v_c while tracking": "negative" if (v < 0).all() else "positive"
                                  if (v > 0).all() else "both signs",
            "peak wheel torque (N m)": g["peak_torque"].max()}
    return pd.DataFrame.from_dict(rows, orient="index")
