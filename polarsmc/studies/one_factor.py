"""Where does the line map fail, one factor at a time.

Scenario 1's line map mixes three things that could decide whether a start converges:
how far the *reference* is from the origin, how far the *robot* starts from it (the law
is not invariant under translation: ``rho_c`` multiplies ``s_phi``), and how the
reference heads relative to the origin (radially, as Scenario 1's ray; tangentially, as
the far line of :data:`~polarsmc.studies.regions.MAPS`).  Each family here changes one
of them and keeps the other two:

* ``"moved out"``: the reference and the robot's square together, along Scenario 1's
  ray (``rho_r(0)`` = 1 m, then 50 m); the reference heads radially in both.
* ``"square fixed"``: the robot's square stays where Scenario 1's is while the
  reference's start moves out along the ray (the starts' distance from the reference
  grows with it).
* ``"turned, 1 m"`` and ``"turned, 50 m"``: the reference's heading turned from radial
  by ``0``, ``pi / 4`` and ``pi / 2`` at one distance, the square moving with it.

Every map runs at Scenario 1's speed (``v_r = 5`` m/s), 10 s, continuous time, and
starts the robot at headings half a step off the reference's
(:func:`~polarsmc.studies.regions.map_headings`), so that the heading errors at the
start are the same in every map.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model.reference import Posture, Reference
from ..sim.params import Options
from .regions import MapSpec, map_verdict, region_map

__all__ = ["Variant", "VARIANTS", "variant_spec", "one_factor_maps", "one_factor_table"]

#: The ray of Scenario 1's reference (rad), its speed (m/s), half-width of the squares
#: (m) and horizon (s).
RAY, SPEED, HALF_WIDTH, HORIZON = np.pi / 4, 5.0, 30.0, 10.0


@dataclass(frozen=True)
class Variant:
    """One map of a one-factor family.

    Parameters
    ----------
    factor : str
        The family (the factor it varies).
    level : str
        The factor's value, for tables.
    distance : float
        The reference's start from the origin, along Scenario 1's ray (m).
    turn : float
        The reference's heading minus the ray's (rad): 0 radial, ``pi / 2`` tangential.
    square : float or None
        Where the square of starts is centred, along the ray (m); None: on the
        reference's start.
    """

    factor: str
    level: str
    distance: float
    turn: float = 0.0
    square: float | None = None


def _family(factor, values, **fixed):
    key = {"moved out": "distance", "square fixed": "distance"}.get(factor, "turn")
    out = []
    for label, value in values:
        out.append(Variant(factor, label, **{**fixed, key: value}))
    return out


#: The families: each varies one factor, the others held.
VARIANTS = (
    _family("moved out", [("1 m", 1.0), ("50 m", 50.0)])
    + _family("square fixed", [("reference at 1 m", 1.0), ("at 11 m", 11.0),
                               ("at 21 m", 21.0)], square=1.0)
    + _family("turned, 1 m", [("radial", 0.0), ("pi/4", np.pi / 4),
                              ("tangential", np.pi / 2)], distance=1.0)
    + _family("turned, 50 m", [("radial", 0.0), ("pi/4", np.pi / 4),
                               ("tangential", np.pi / 2)], distance=50.0))


def variant_spec(v: Variant) -> MapSpec:
    """The :class:`~polarsmc.studies.regions.MapSpec` of a variant.

    Parameters
    ----------
    v : Variant

    Returns
    -------
    MapSpec

    Examples
    --------
    >>> s = variant_spec(Variant("moved out", "1 m", 1.0))
    >>> from polarsmc.studies.regions import MAPS
    >>> s.reference == MAPS["line"].reference, s.centre
    (True, None)
    >>> variant_spec(Variant("square fixed", "at 11 m", 11.0, square=1.0)).centre[0]
    0.7071067811865476
    """
    ref = Reference.constant(Posture(v.distance, RAY, RAY + v.turn), v=SPEED, omega=0.0)
    centre, square = None, ""
    if v.square is not None and v.square != v.distance:
        centre = (float(v.square * np.cos(RAY)), float(v.square * np.sin(RAY)))
        square = f", square at {v.square:g} m"
    # named by what it is, so that two families' shared map is one stored study
    name = f"ray {v.distance:g} m, turned {v.turn:.4f}{square}"
    return MapSpec(name, ref, HALF_WIDTH, HORIZON, name, centre)


def one_factor_maps(*, n: int = 20, headings: int = 8, options: Options | None = None,
                    variants=VARIANTS) -> dict:
    """Every variant's map (:func:`~polarsmc.studies.regions.region_map`, stored).

    Parameters
    ----------
    n : int
        Grid points per side.
    headings : int
        Initial headings.
    options : Options, optional
        Default: continuous time, the paper's law.
    variants : iterable of Variant

    Returns
    -------
    dict
        ``(factor, level)`` to the map's table.
    """
    options = Options(system="continuous") if options is None else options
    return {(v.factor, v.level): region_map(variant_spec(v), n=n, headings=headings,
                                            options=options) for v in variants}


def one_factor_table(maps: dict, variants=VARIANTS):
    """One row per variant: what it holds, and its map's verdict.

    Parameters
    ----------
    maps : dict
        From :func:`one_factor_maps`.
    variants : iterable of Variant
        The variants of ``maps``.

    Returns
    -------
    DataFrame
        Indexed by ``factor, level``: ``rho_r0`` (the reference's start from the origin,
        m), ``robot rho0`` (the median start's, m), ``heading turn`` (rad), and
        :func:`~polarsmc.studies.regions.map_verdict`'s ``converged``, ``failed``,
        ``undetermined``.
    """
    import pandas as pd

    rows = {}
    for v in variants:
        t = maps[(v.factor, v.level)]
        verdict = map_verdict(t)
        rows[(v.factor, v.level)] = {
            "rho_r0": v.distance, "robot rho0": float(t["rho0"].median()),
            "heading turn": v.turn, "converged": verdict["converged"],
            "failed": verdict["failed"], "undetermined": verdict["undetermined"]}
    out = pd.DataFrame(rows).T
    out.index.names = ["factor", "level"]
    return out.astype({"undetermined": int})
