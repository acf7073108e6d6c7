"""Readings of the sensitivity maps of :doc:`10_sensitivity`
(:func:`~polarsmc.studies.sensitivity.sensitivity_map`): which scenarios a cell lost,
one map across several systems, and the sampling load ``T (q + p / w)`` that predicts
where the sampled law chatters.

The sampled law with ``Q = qI``, ``P = pI`` and a boundary layer of width ``w`` is, inside
the layer, the linear map ``s -> (1 - T (q + p / w)) s`` per period ``T``; it is unstable
when the load ``T (q + p / w)`` exceeds 2, and ``s`` then settles into a cycle of period
``2 T`` that bounces off the layer, whose rate of change :func:`predicted_chattering`
gives.
"""

from __future__ import annotations

from ..sim.params import Gains, Options
from .sensitivity import sensitivity_map

__all__ = ["failed_scenarios", "map_by_system", "sampling_load", "predicted_chattering",
           "rerun_cells"]


def failed_scenarios(statuses: str) -> set[int]:
    """The scenarios (numbered from 1) of a map cell that did not end ``ok``.

    Parameters
    ----------
    statuses : str
        A cell's ``statuses`` (its runs' statuses, joined by commas).

    Returns
    -------
    set of int

    Examples
    --------
    >>> sorted(failed_scenarios("ok,ok,ok,diverged,ok,singular"))
    [4, 6]
    """
    return {n for n, x in enumerate(statuses.split(","), 1) if x != "ok"}


def map_by_system(x: tuple[str, list], y: tuple[str, list], systems: dict, *,
                  column: str = "converged", after: float = 20.0):
    """One column of a sensitivity map for each system.

    Parameters
    ----------
    x, y : tuple
        ``(name, values)`` of the map's axes (see
        :func:`~polarsmc.studies.sensitivity.sensitivity_map`).
    systems : dict
        Names to :class:`~polarsmc.sim.params.Options`.
    column : str
        Which column of the map.
    after : float
        Start of the chattering window (s).

    Returns
    -------
    DataFrame
        Indexed like the map, one column per system.
    """
    import pandas as pd

    return pd.DataFrame({name: sensitivity_map(x, y, options=opt, after=after)[column]
                         for name, opt in systems.items()})


def sampling_load(frame, *, q: float | None = None, w: float | None = None,
                  dt: float | None = None):
    """A sensitivity map as rows of ``(q, p, w)`` with the load ``T (q + p / w)``.

    Parameters
    ----------
    frame : DataFrame
        A map with ``p`` on one axis and ``q`` or ``boundary_layer`` (or neither) on the
        other.
    q : float, optional
        ``q`` where the map does not vary it (default: the paper's ``q1``).
    w : float, optional
        The width where the map does not vary it (default: ``Options().boundary_layer``).
    dt : float, optional
        The period ``T`` (default: ``Options().dt``).

    Returns
    -------
    DataFrame
        Columns ``q``, ``p``, ``w``, ``load``, ``chattering`` and ``converged``.

    Examples
    --------
    >>> import pandas as pd
    >>> f = pd.DataFrame({"chattering": [0.0], "converged": [6]},
    ...                  index=pd.MultiIndex.from_tuples([(10.0, 1.0)], names=["q", "p"]))
    >>> float(sampling_load(f, w=0.01, dt=1e-3)["load"].iloc[0])
    0.11
    """
    q = Gains().q1 if q is None else q
    w = Options().boundary_layer if w is None else w
    dt = Options().dt if dt is None else dt
    out = frame.reset_index()
    out["q"] = out["q"] if "q" in out else q
    out["w"] = out["boundary_layer"] if "boundary_layer" in out else w
    out["load"] = dt * (out["q"] + out["p"] / out["w"])
    return out[["q", "p", "w", "load", "chattering", "converged"]]


def predicted_chattering(p, q, dt):
    """The chattering index of the period-``2 T`` cycle of ``s`` when the load exceeds 2:
    ``4 p / (2 - T q)``.

    Parameters
    ----------
    p, q : float or array_like
        The gains ``P = pI``, ``Q = qI``.
    dt : float
        The period ``T``.

    Returns
    -------
    float or array_like

    Examples
    --------
    >>> predicted_chattering(30.0, 1.0, 1e-3)
    60.03001500750375
    """
    return 4 * p / (2 - dt * q)


def rerun_cells(rows, *, options: Options, after: float = 20.0):
    """Re-run single cells ``(q, p, w)`` of the maps with ``options`` (e.g. a shorter
    period), each at its own width ``w``.

    Parameters
    ----------
    rows : DataFrame
        Rows with columns ``q``, ``p``, ``w`` (from :func:`sampling_load`).
    options : Options
        The system to run them in; its ``boundary_layer`` is replaced by each row's ``w``.
    after : float
        Start of the chattering window (s).

    Returns
    -------
    DataFrame
        :func:`sampling_load` of each re-run cell, at the period of ``options``.
    """
    import pandas as pd
    from dataclasses import replace

    return pd.concat([
        sampling_load(sensitivity_map(("q", [r.q]), ("p", [r.p]), after=after,
                                      options=replace(options, boundary_layer=r.w)),
                      w=r.w, dt=options.dt)
        for r in rows.itertuples()])
