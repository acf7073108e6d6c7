"""Which change of the repaired controller does what: the ablations of
:doc:`13_repaired` and the sweep of its ``k0``.

* :func:`ablation`: for each variant of the law, how many of the six scenarios
  converge and the line map's verdict (share converged and the count of each failure);
* :func:`k0_sweep`: the repaired law's line map for a range of ``k0`` in several
  systems, and the point map for a few, beside the bound ``1 - sqrt(2) k0`` of ``D``;
* :func:`point_at_horizon`: the point map for a few ``k0`` at a horizon where slow runs
  finish, the evidence for the smallest repair.
"""

from __future__ import annotations

import numpy as np

from ..model.scenarios import scenarios
from ..sim.params import Disturbance, Options, Repaired
from ..sim.simulate import simulate
from .experiments import CONVERGED
from .refinement import longer_horizon
from .regions import MAPS, map_verdict, region_map
from .store import stored

__all__ = ["ablation", "k0_sweep", "point_at_horizon"]

_FAILURES = ("diverged", "singular", "stalled")


def ablation(variants: dict, *, map_name: str = "line", n: int = 16):
    """The six scenarios (no disturbance) and a region map for each variant of a law.

    Parameters
    ----------
    variants : dict
        Names to :class:`~polarsmc.sim.params.Options`.
    map_name : str
        Which map (a key of :data:`~polarsmc.studies.regions.MAPS`).
    n : int
        The map's grid points per side.

    Returns
    -------
    table : DataFrame
        One row per variant: ``six converged`` (of the six scenarios), ``line map`` (the
        map's converged share, whatever the map) and the map's count of ``diverged``,
        ``singular`` and ``stalled`` runs.
    maps : dict
        The variants' map tables (:func:`~polarsmc.studies.regions.region_map`).

    Examples
    --------
    >>> from polarsmc import Options
    >>> t, _ = ablation({"repaired": Options(controller="repaired")}, n=2)
    >>> int(t.loc["repaired", "six converged"])
    6
    """
    import pandas as pd

    rows, maps = {}, {}
    for name, options in variants.items():
        six = simulate(scenarios(), options=options, disturbance=Disturbance(kind="none"),
                       record_interval=None).summary()
        maps[name] = region_map(map_name, n=n, options=options)
        verdict = map_verdict(maps[name])
        rows[name] = {"six converged": int(CONVERGED.met(six).sum()),
                      "line map": verdict["converged"],
                      **{k: verdict[k] for k in _FAILURES}}
    return pd.DataFrame(rows).T, maps


def k0_sweep(k0s, systems: dict, *, n: int = 8, point_k0s=(0.0, Repaired().k0),
             point_system: str = "continuous"):
    """The repaired law's line map for each ``k0`` in each system, and its point map in
    one system for a few ``k0``.

    Parameters
    ----------
    k0s : iterable of float
        The values of ``Repaired.k0``.
    systems : dict
        Names of systems to the keyword arguments of
        :class:`~polarsmc.sim.params.Options` that select them (``{}``: the default).
    n : int
        Grid points per side of both maps.
    point_k0s : tuple of float
        The ``k0`` for which the point map runs too.
    point_system : str
        The key of ``systems`` in which it runs.

    Returns
    -------
    table : DataFrame
        Indexed by ``k0`` (as text, two decimals): ``1 - sqrt(2) k0``, the line map's
        converged share ``line, <system>`` for each system and ``point, <point_system>``
        (NaN where not run).
    maps : dict
        The line maps' tables, keyed by ``(k0, system)``.
    """
    import pandas as pd

    rows, maps = {}, {}
    for k0 in k0s:
        row = {"1 - sqrt(2) k0": 1 - np.sqrt(2) * k0}
        for sy, kw in systems.items():
            opt = Options(controller="repaired", repaired=Repaired(k0=k0), **kw)
            maps[(k0, sy)] = region_map("line", n=n, options=opt)
            row[f"line, {sy}"] = map_verdict(maps[(k0, sy)])["converged"]
        if k0 in point_k0s:
            opt = Options(controller="repaired", repaired=Repaired(k0=k0),
                          **systems[point_system])
            row[f"point, {point_system}"] = map_verdict(region_map(
                "point", n=n, options=opt))["converged"]
        rows[f"{k0:.2f}"] = row
    return pd.DataFrame(rows).T.rename_axis("k0"), maps


@stored("point_at_horizon")
def point_at_horizon(k0s, *, n: int = 16, factor: float = 4.0,
                     kinematic=(), **options):
    """The repaired law's point map for each ``k0``, with the runs not settled at the
    map's horizon re-run ``factor`` times as long.

    Parameters
    ----------
    k0s : iterable of float
        The values of ``Repaired.k0``, read exactly (the repaired law).
    kinematic : iterable of float
        Values of ``k0`` also run with ``Repaired(reading="kinematic")``, the ablation
        that keeps the repaired gains but drops the exact solve; their rows are labelled
        ``"<k0>, kinematic"``.
    n : int
        Grid points per side (4 headings).
    factor : float
        How much longer the re-runs are (4: the point map's 15 s become 60 s).
    **options
        Passed to :class:`~polarsmc.sim.params.Options` besides the controller (e.g.
        ``system="continuous"``, ``diverge_bound=1e10``).

    Returns
    -------
    DataFrame
        Indexed by ``k0`` (as text, two decimals, ``", kinematic"`` added for the
        kinematic reading): ``converged at <T> s`` and
        ``converged by <factor T> s`` (shares of the map's runs), and the counts of
        ``diverged``, ``singular``, ``stalled`` and of runs still ``not settled`` at the
        longer horizon.

    Examples
    --------
    >>> t = point_at_horizon([0.5], n=2, system="continuous")
    >>> list(t.columns)[:2]
    ['converged at 15 s', 'converged by 60 s']
    """
    import pandas as pd

    spec = MAPS["point"]
    late_t = f"{factor * spec.duration:g}"
    rows = {}
    runs = [(f"{k0:.2f}", Repaired(k0=k0)) for k0 in k0s]
    runs += [(f"{k0:.2f}, kinematic", Repaired(k0=k0, reading="kinematic"))
             for k0 in kinematic]
    for key, record in runs:
        opt = Options(controller="repaired", repaired=record, **options)
        table = region_map("point", n=n, options=opt)
        verdict = map_verdict(table)
        ns = int((table["kind"] == "not settled").sum())
        cv = list(longer_horizon(table, "point", opt, n=n, factor=factor).values())[1] \
            if ns else 0
        rows[key] = {f"converged at {spec.duration:g} s": verdict["converged"],
                     f"converged by {late_t} s": verdict["converged"] + cv / len(table),
                     **{k: verdict[k] for k in _FAILURES},
                     f"not settled at {late_t} s": ns - cv}
    return pd.DataFrame(rows).T.rename_axis("k0")
