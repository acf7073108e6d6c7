"""The paper's controller beside the controllers it sets itself against (the book's
chapter on the comparison).

* :func:`designed_for`, where each law is meant to run (:data:`KANAYAMA_CASES` for the
  tracker), on top of :func:`polarsmc.laws.kanayama.applies`;
* :func:`comparison_rows`, one controller on the scenarios it is designed for, and
  :func:`comparison_table`, every controller under every condition on one grid;
* :func:`early_variation`, the total variation of ``v`` during the transient;
* :func:`verdicts`, the convergence verdicts of each controller's runs.
"""

from __future__ import annotations

import numpy as np

from .experiments import CONVERGED
from .sensitivity import chattering_index
from ..sim.registry import applies
from ..model.scenarios import scenarios
from ..sim.params import Disturbance, Options
from ..sim.simulate import simulate
from .store import stored

__all__ = ["KANAYAMA_CASES", "COLUMNS", "designed_for", "comparison_rows",
           "comparison_table", "early_variation", "verdicts"]

#: The scenarios of Table II with a forward reference (v_r > 0), Kanayama's domain.
KANAYAMA_CASES = frozenset({1, 3, 5, 6})

#: Summary column -> heading of :func:`comparison_table`.
COLUMNS = {"status": "status", "converged": "converged",
           "position_error": "final distance (m)",
           "settling_time": "settling (s)",
           "iae": "IAE (m s)", "peak_v": "peak |v| (m/s)",
           "peak_omega": "peak |ω| (rad/s)", "peak_torque": "peak τ (N m)",
           "effort": "effort (m²/s³)", "tv_v": "TV v (m/s)",
           "tv_omega": "TV ω (rad/s)", "chattering": "chattering (per s)",
           "saturated_time": "saturated (share)"}

_NO_DISTURBANCE = Disturbance(kind="none")


def designed_for(options: Options, case) -> bool:
    """Whether the controller of ``options`` is designed for ``case``: Kanayama's tracker
    for the forward scenarios (:data:`KANAYAMA_CASES`), the others wherever they are
    defined (:func:`~polarsmc.laws.kanayama.applies`).

    Parameters
    ----------
    options : Options
        Its ``controller`` names the law.
    case : Case
        A scenario of Table II.

    Returns
    -------
    bool

    Examples
    --------
    >>> from polarsmc import scenario
    >>> designed_for(Options(controller="kanayama"), scenario(4))
    False
    """
    if options.controller == "kanayama":
        return case.number in KANAYAMA_CASES
    return applies(options.controller, case)


def comparison_rows(options: Options, *, seed=0, after: float = 20.0,
                    tolerance=CONVERGED, **kw):
    """One controller on the scenarios it is designed for, recorded every period.

    Parameters
    ----------
    options : Options
        The controller and system.
    seed : int
        Root seed of the batch.
    after : float
        Start (s) of the window of the chattering index.
    tolerance : Tolerance
        What counts as converged.
    **kw
        Passed to :func:`~polarsmc.sim.simulate.simulate` (``disturbance``,
        ``actuators``).

    Returns
    -------
    DataFrame
        The summary with ``chattering``, ``converged`` and ``scenario`` columns.
    """
    cases = [c for c in scenarios() if designed_for(options, c)]
    res = simulate(cases, options=options, seed=seed, record_interval=options.dt, **kw)
    rows = res.summary()
    rows["chattering"] = chattering_index(res, after=after)
    rows["converged"] = tolerance.met(rows)
    rows["scenario"] = [c.number for c in cases]
    return rows


@stored("comparison_table")
def comparison_table(laws: dict, conditions: dict, *, seed=0, after: float = 20.0):
    """Every controller under every condition, on the grid of conditions, scenarios and
    controllers, with :data:`COLUMNS` as headings.

    Parameters
    ----------
    laws : dict
        Name -> Options.
    conditions : dict
        Name -> keyword arguments of :func:`comparison_rows`.
    seed : int
        Root seed of every batch.
    after : float
        Start (s) of the window of the chattering index.

    Returns
    -------
    DataFrame
        Indexed by ``(condition, scenario, controller)``, every scenario 1-6 for every
        controller; runs a controller is not designed for have the status
        ``"not applicable"`` and NaN elsewhere.
    """
    import pandas as pd

    parts = []
    for cond, kw in conditions.items():
        for name, options in laws.items():
            rows = comparison_rows(options, seed=seed, after=after, **kw)
            rows["condition"], rows["controller"] = cond, name
            parts.append(rows)
    full = pd.concat(parts).set_index(["condition", "scenario", "controller"])
    full = full[list(COLUMNS)].rename(columns=COLUMNS)
    grid = pd.MultiIndex.from_product([list(conditions), range(1, 7), list(laws)],
                                      names=full.index.names)
    table = full.reindex(grid)
    table["status"] = table["status"].fillna("not applicable")
    return table


def early_variation(result, until: float):
    """Total variation of the recorded ``v`` of each run up to ``t = until``.

    Parameters
    ----------
    result : SimResult
        A recorded batch.
    until : float
        End of the window (s).

    Returns
    -------
    ndarray
        One value per run (m/s).
    """
    early = result.time <= until
    return np.abs(np.diff(result["v"][:, early], axis=1)).sum(axis=1)


def verdicts(laws: dict, *, disturbance: Disturbance = _NO_DISTURBANCE,
             tolerance=CONVERGED) -> dict:
    """Whether each controller converges on each scenario it is designed for.

    Parameters
    ----------
    laws : dict
        Name -> Options.
    disturbance : Disturbance
        Default: none.
    tolerance : Tolerance
        What counts as converged.

    Returns
    -------
    dict
        Name -> list of bools, in the order of the scenarios.
    """
    return {n: tolerance.met(simulate(
                [c for c in scenarios() if designed_for(o, c)], options=o,
                disturbance=disturbance, record_interval=None).summary()).tolist()
            for n, o in laws.items()}
