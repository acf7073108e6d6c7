"""Do a region map's outcomes survive refinement?  Run the same grid for several laws
and systems, re-run a random sample of its cells with a finer integrator, and re-run
the slow cells with a longer horizon.

* :func:`region_maps` and :func:`verdict_table`: many maps and their verdicts in one
  table;
* :func:`refinement_cells`, :func:`refine_map`: the sample, and the share of its cells
  whose outcome is unchanged when refined;
* :func:`refine_maps`: the same for many maps at once;
* :func:`moved_cells`: which cells a refinement moved, and from what to what;
* :func:`map_sweep`: one map under several systems (periods, tolerances, bounds), to
  see where its verdict settles;
* :func:`longer_horizon`: whether the runs "not settled" at the map's horizon converge
  when given ``factor`` times as long.

A map passes the refinement check when at least :data:`PASS_MARK` of its sampled cells
keep their outcome (:func:`passes`); the book uses this one mark for every map.
"""

from __future__ import annotations

import numpy as np

from ..sim.params import Disturbance
from ..sim.simulate import simulate
from .experiments import CONVERGED, Tolerance
from .regions import MAPS, map_cases, map_verdict, region_map

__all__ = ["PASS_MARK", "passes", "region_maps", "verdict_table", "refinement_cells",
           "refine_map", "refine_maps", "moved_cells", "longer_horizon", "map_sweep"]

#: The share of a map's refined cells that must keep their outcome for the map to count
#: as a statement about the system rather than about its integrator: the book's one
#: pass mark for the refinement check.
PASS_MARK = 0.95


def passes(unchanged) -> bool:
    """Whether a refinement check passes: at least :data:`PASS_MARK` of the refined
    cells unchanged.

    Parameters
    ----------
    unchanged : float
        The share of unchanged cells (:func:`refine_map`).

    Returns
    -------
    bool

    Examples
    --------
    >>> passes(PASS_MARK), passes(PASS_MARK - 0.01)
    (True, False)
    """
    return bool(unchanged >= PASS_MARK)


def region_maps(variants: dict, *, n: int, maps=tuple(MAPS), known: dict | None = None,
                headings: int = 4):
    """Every map of ``maps`` for every variant.

    Parameters
    ----------
    variants : dict
        Keys (tuples) name the variants, values are their
        :class:`~polarsmc.sim.params.Options`.
    n : int
        Grid points per side.
    maps : iterable of str
        Keys of :data:`~polarsmc.studies.regions.MAPS`.
    known : dict, optional
        Tables already computed, keyed like the result; they are kept, not re-run.
    headings : int
        Initial headings of every map.

    Returns
    -------
    dict
        ``(map, *key)`` to the map's table (:func:`~polarsmc.studies.regions.region_map`).
    """
    tables = dict(known or {})
    for m in maps:
        for key, options in variants.items():
            if (m, *key) not in tables:
                tables[(m, *key)] = region_map(m, n=n, headings=headings, options=options)
    return tables


def verdict_table(tables: dict, names):
    """The verdicts of many maps (:func:`~polarsmc.studies.regions.map_verdict`), one row
    per map.

    Parameters
    ----------
    tables : dict
        Tuple keys to map tables.
    names : list of str
        The names of the keys' parts, the levels of the result's index.

    Returns
    -------
    DataFrame
    """
    import pandas as pd

    out = pd.DataFrame({k: map_verdict(t) for k, t in tables.items()}).T
    out.index.names = list(names)
    return out


def refinement_cells(size: int, k: int = 200, seed: int = 1) -> np.ndarray:
    """``k`` distinct cells of a map of ``size`` cells, drawn with ``seed``.

    Parameters
    ----------
    size : int
        The map's number of cells.
    k : int
        How many.
    seed : int
        Seed of :func:`numpy.random.default_rng`.

    Returns
    -------
    ndarray of int

    Examples
    --------
    >>> c = refinement_cells(64, 10)
    >>> len(set(c)), bool((c < 64).all())
    (10, True)
    """
    return np.random.default_rng(seed).choice(size, k, replace=False)


def refine_map(table, name, options, *, n: int, cells, headings: int = 4):
    """Re-run ``cells`` of map ``name`` with ``options`` (a finer integrator) and compare
    their outcomes with ``table``'s.

    Parameters
    ----------
    table : DataFrame
        The map as first run (:func:`~polarsmc.studies.regions.region_map`).
    name : str
        Its key in :data:`~polarsmc.studies.regions.MAPS`.
    options : Options
        The refined system.
    n : int
        The map's grid points per side.
    cells : array_like of int
        The cells to re-run (:func:`refinement_cells`).
    headings : int
        The map's initial headings.

    Returns
    -------
    refined : DataFrame
        The re-run cells' table.
    unchanged : float
        The share of them whose ``kind`` is the same as in ``table``.
    """
    refined = region_map(name, n=n, headings=headings, cells=cells, options=options)
    before = table.loc[cells, "kind"].to_numpy()
    return refined, float(np.mean(refined["kind"].to_numpy() == before))


def refine_maps(tables: dict, finer: dict, *, n: int, cells, headings: int = 4):
    """:func:`refine_map` for every map of ``tables`` whose variant ``finer`` names.

    Parameters
    ----------
    tables : dict
        ``(map, *key)`` to map tables (:func:`region_maps`).
    finer : dict
        ``key`` to the refined :class:`~polarsmc.sim.params.Options` of that variant;
        maps of other variants are left alone.
    n : int
        The maps' grid points per side.
    cells : array_like of int
        The cells to re-run.
    headings : int
        The maps' initial headings.

    Returns
    -------
    refined : dict
        ``(map, *key)`` to the re-run cells' tables.
    unchanged : dict
        ``(map, *key)`` to the share of unchanged outcomes.
    """
    refined, unchanged = {}, {}
    for (m, *key), table in tables.items():
        if tuple(key) in finer:
            refined[(m, *key)], unchanged[(m, *key)] = refine_map(
                table, m, finer[tuple(key)], n=n, cells=cells, headings=headings)
    return refined, unchanged


def moved_cells(table, refined):
    """The cells whose outcome a refinement changed.

    Parameters
    ----------
    table : DataFrame
        The map as first run.
    refined : DataFrame
        Some of its cells re-run (:func:`refine_map`).

    Returns
    -------
    DataFrame
        One row per moved cell: ``theta_e0`` (the start's heading error), ``before`` and
        ``after`` (the kinds) and ``t_end`` (when the refined run ended).
    """
    import pandas as pd

    coarse = table.loc[refined.index]
    moved = refined["kind"].to_numpy() != coarse["kind"].to_numpy()
    return pd.DataFrame({"theta_e0": coarse["theta_e0"].to_numpy()[moved],
                         "before": coarse["kind"].to_numpy()[moved],
                         "after": refined["kind"].to_numpy()[moved],
                         "t_end": refined["t_end"].to_numpy()[moved]},
                        index=refined.index[moved])


def longer_horizon(table, name: str, options, *, n: int, factor: float = 4.0,
                   tolerance: Tolerance = CONVERGED) -> dict:
    """Re-run a map's runs that were "not settled" at its horizon, ``factor`` times as
    long, and count those that converge.

    Parameters
    ----------
    table : DataFrame
        The map (:func:`~polarsmc.studies.regions.region_map`, default headings).
    name : str
        Its key in :data:`~polarsmc.studies.regions.MAPS`.
    options : Options
        The system it was run with.
    n : int
        Its grid points per side.
    factor : float
        How much longer.
    tolerance : Tolerance
        What counts as converged.

    Returns
    -------
    dict
        ``not settled at <T> s`` (how many runs, ``T`` the map's horizon) and
        ``converged by <factor T> s`` (how many of them converge then).
    """
    spec, cases, _ = map_cases(name, n)
    idx = table.index[table["kind"] == "not settled"]
    r = simulate([cases[j] for j in idx], options=options,
                 disturbance=Disturbance(kind="none"), record_interval=None,
                 duration=factor * spec.duration).summary()
    return {f"not settled at {spec.duration:g} s": len(idx),
            f"converged by {factor * spec.duration:g} s": int(tolerance.met(r).sum())}


def map_sweep(name: str, variants: dict, *, n: int):
    """Map ``name`` under each variant of the system, and its verdicts.

    Parameters
    ----------
    name : str
        A key of :data:`~polarsmc.studies.regions.MAPS`.
    variants : dict
        Names of variants (e.g. ``"T = 1 ms"``) to their
        :class:`~polarsmc.sim.params.Options`.
    n : int
        Grid points per side.

    Returns
    -------
    DataFrame
        One row of :func:`~polarsmc.studies.regions.map_verdict` per variant, indexed by
        its name.

    Examples
    --------
    >>> from polarsmc import Options
    >>> v = map_sweep("line", {"1 ms": Options(), "2 ms": Options(dt=2e-3)}, n=2)
    >>> list(v.index), int(v.loc["1 ms", "runs"])
    (['1 ms', '2 ms'], 16)
    """
    import pandas as pd

    return pd.DataFrame({k: map_verdict(region_map(name, n=n, options=options))
                         for k, options in variants.items()}).T
