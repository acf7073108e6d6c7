"""Region-of-attraction maps: the robot started from every point of a grid around the
reference's start, at several headings, and each run's outcome.

The paper claims convergence from anywhere "except the small region around the origin".
A map runs :func:`~polarsmc.studies.experiments.parallel_summary` over a grid of initial
positions (a square of half-width ``half_width`` m centred on the reference's start) and
headings, and tabulates the outcome of every run: converged (within
:data:`~polarsmc.studies.experiments.CONVERGED` at the end), or failed by kind: ``diverged``,
``singular``, ``stalled``, or ``not settled`` (finished, but not within tolerance).  A
stalled run (the adaptive step collapsed: see :mod:`polarsmc.sim.continuous`) shows
nothing about the law: its outcome is *undetermined*, and :func:`map_verdict` counts it
apart from the failures.  It also records the sign of the determinant ``D`` at t = 0, the initial ``alpha = phi_c -
theta_c`` and ``theta_e``, and the distances of the robot and of the reference from the
origin, so that the failures can be located.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..model.case import Case
from ..laws.sliding import determinant, g_of_errors
from ..base.enums import Mode, Signum
from .experiments import CONVERGED, Tolerance, parallel_summary
from ..model.kinematics import cartesian_to_polar, wrap_angle
from ..sim.packing import law_gains
from ..sim.params import SETTLE, Actuators, Disturbance, Gains, Options
from ..model.reference import Posture, Reference
from ..model.scenarios import scenario
from ..laws.surfaces import sliding_variable, tracking_errors
from .store import recheck_sample, stored

__all__ = ["MapSpec", "MAPS", "HEADLINE", "HEADLINE_MAX_STEP", "HEADLINE_SETTLE",
           "UNDETERMINED", "FAILURES", "map_spec",
           "map_headings", "map_cases", "region_map", "headline_map", "map_verdict"]

#: The kinds of run whose outcome says nothing about the law (the integrator stalled).
UNDETERMINED = ("stalled",)
#: The kinds of run that did not converge, shown (diverged, singular, outside the
#: tolerance at the horizon).
FAILURES = ("diverged", "singular", "not settled")


@dataclass(frozen=True)
class MapSpec:
    """A map: the reference, the square of initial positions and the horizon.

    Parameters
    ----------
    name : str
        Key in :data:`MAPS`.
    reference : Reference
        What every run tracks.
    half_width : float
        Half the side of the square of initial positions (m), centred on the reference's
        start.
    duration : float
        Horizon of each run (s).
    description : str
        One line for tables.
    centre : tuple of float, optional
        ``(x, y)`` of the square's centre (m); default the reference's start.  A square
        held fixed while the reference moves (:mod:`~polarsmc.studies.one_factor`).
    """

    name: str
    reference: Reference
    half_width: float
    duration: float
    description: str
    centre: tuple | None = None


def _far_line() -> Reference:
    # a line that passes 50 m from the origin, tangentially, at Scenario 1's speed
    return Reference.constant(Posture(50.0, np.pi / 4, 3 * np.pi / 4), v=5.0, omega=0.0)


#: The maps of the region-of-attraction chapter.
MAPS = {
    "line": MapSpec("line", scenario(1).reference, 30.0, 10.0,
                    "Scenario 1's line (v_r = 5), starting 1 m from the origin"),
    "far-line": MapSpec("far-line", _far_line(), 30.0, 10.0,
                        "a line at Scenario 1's speed that stays 50 m from the origin"),
    "circle": MapSpec("circle", scenario(4).reference, 30.0, 10.0,
                      "Scenario 4's circle (v_r = -12, the N-surface)"),
    "point": MapSpec("point", scenario(2).reference, 30.0, 15.0,
                     "Scenario 2's fixed point (position, then heading control)"),
}


def map_spec(name) -> MapSpec:
    """The :class:`MapSpec` that ``name`` names (a key of :data:`MAPS`), or ``name``
    itself if it is one.

    Parameters
    ----------
    name : str or MapSpec

    Returns
    -------
    MapSpec

    Examples
    --------
    >>> map_spec("line") is MAPS["line"], map_spec(MAPS["point"]).name
    (True, 'point')
    """
    return name if isinstance(name, MapSpec) else MAPS[name]


def map_headings(headings: int, theta_r: float = 0.0) -> np.ndarray:
    """The initial headings of a map: ``theta_r + (k + 1/2) 2 pi / headings`` (mod
    ``2 pi``), ``k = 0, ..., headings - 1``.

    The starts' heading errors ``theta_e(0)`` are then ``(k + 1/2) 2 pi / headings``,
    half a step off the grid ``k 2 pi / headings``: for an even ``headings`` none is
    ``pi``, where the wrapped law is discontinuous.  (Headings ``k pi / 2`` put a
    quarter of the point map's starts there, ``theta_r = pi / 2``; headings offset from 0
    rather than from ``theta_r`` would put a quarter of the line map's there,
    ``theta_r = pi / 4``.)

    Parameters
    ----------
    headings : int
        How many.
    theta_r : float
        The reference's initial heading (rad).

    Returns
    -------
    ndarray

    Examples
    --------
    >>> (map_headings(4) / np.pi).tolist()
    [0.25, 0.75, 1.25, 1.75]
    >>> bool(np.isclose(np.abs(map_headings(4, np.pi / 4) - np.pi / 4), np.pi).any())
    False
    """
    steps = (np.arange(headings) + 0.5) * (2 * np.pi / headings)
    return np.mod(theta_r + steps, 2 * np.pi)


def map_cases(name, n: int = 50, headings: int = 4):
    """The runs of map ``name``: ``n`` x ``n`` positions times ``headings`` headings.

    Parameters
    ----------
    name : str or MapSpec
        A key of :data:`MAPS`, or a map's :class:`MapSpec`.
    n : int
        Grid points per side.
    headings : int
        Initial headings, equally spaced and offset by half a step from the reference's
        heading (:func:`map_headings`).

    Returns
    -------
    tuple
        ``(spec, cases, grid)``: the :class:`MapSpec`, the list of Case and a DataFrame
        of the initial ``x0, y0, theta0`` (one row per case).
    """
    import pandas as pd

    spec = map_spec(name)
    xr, yr, _ = spec.reference.start.cartesian()
    if spec.centre is not None:
        xr, yr = spec.centre
    side = np.linspace(-spec.half_width, spec.half_width, n)
    # heading, then x, then y: the order of the cells.  One array call gives the same
    # bits as a call per posture (compared on the four maps' grids) in a third of the time
    theta0 = np.repeat(map_headings(headings, spec.reference.start.theta), n * n)
    x0 = xr + np.tile(np.repeat(side, n), headings)
    y0 = yr + np.tile(side, n * headings)
    rho, phi, _ = cartesian_to_polar(x0, y0, theta0)
    polar = zip(rho.tolist(), phi.tolist(), theta0.tolist())
    cases = [Case(spec.reference, Posture(r, p, th), duration=spec.duration,
                  label=f"{spec.name}-{j}") for j, (r, p, th) in enumerate(polar)]
    return spec, cases, pd.DataFrame({"x0": x0, "y0": y0, "theta0": theta0})


def _initial_determinant(case: Case, gains: Gains, options: Options, lg) -> float:
    """``D`` at t = 0 (robot at rest): the sign the chapter tests as a predictor; ``lg``
    is ``law_gains(gains, options)``, the same for every case of a map."""
    ref = case.reference
    v_r, w_r = ref.v[0], ref.omega[0]
    mode = Mode.REVERSE if v_r < 0 else Mode.POSITION
    rho_e, phi_e, theta_e = tracking_errors(case.robot.rho, case.robot.phi, case.robot.theta,
                                            ref.start.rho, ref.start.phi, ref.start.theta)
    s_theta = sliding_variable(theta_e, case.velocity[1] - w_r, gains.k3)   # (14)
    # the codes as ints: numba types an enum member slowly (about 50 us a call)
    g2 = g_of_errors(case.robot.phi - case.robot.theta, rho_e, phi_e,
                     int(Signum.from_name(options.signum)), options.boundary_layer,
                     int(mode))[1]
    return determinant(lg.k0, s_theta, g2, lg.w_theta)


#: Share of a stored map's runs that verify mode re-runs (at least :data:`RECHECK_MIN`).
RECHECK_SHARE = 0.02
RECHECK_MIN = 64


def _recheck(arguments: dict, table):
    """Verify mode's check of a stored map: a seeded sample of its cells run again."""
    sample = recheck_sample(np.asarray(table.index), RECHECK_SHARE, RECHECK_MIN)
    fresh = region_map.uncached(**{**arguments, "cells": sample})
    same = fresh.equals(table.loc[sample])
    return same, f"{len(sample)} of its {len(table)} runs re-run"


@stored("region_map", ignore=("executor", "progress"), check=_recheck)
def region_map(name, *, n: int = 50, headings: int = 4, options: Options | None = None,
               gains: Gains | None = None, tolerance: Tolerance = CONVERGED, seed=0,
               executor=None, chunk: int = 2000, cells=None, progress=None,
               actuators: Actuators | None = None, settle: float | None = None):
    """Run map ``name`` and tabulate every run's outcome (no disturbance: the map is of
    the closed loop itself).

    Parameters
    ----------
    name : str or MapSpec
        A key of :data:`MAPS`, or a map's :class:`MapSpec`.
    n : int
        Grid points per side.
    headings : int
        Initial headings (:func:`map_headings`).
    options : Options, optional
        The system, step or tolerance, reading (default: the package's).
    gains : Gains, optional
        Default: the paper's.
    tolerance : Tolerance
        What counts as converged.
    seed : int
        Root seed (the map has no disturbance; kept for the interface).
    executor : concurrent.futures.Executor, optional
        Runs the chunks (see :func:`~polarsmc.studies.experiments.parallel_summary`).
    chunk : int
        Runs per task.
    cells : array_like of int, optional
        Run only these cells of the grid (indices into :func:`map_cases`'s order), e.g. a
        random sample for a refinement check.
    progress : callable, optional
        Called with the number of runs finished after each chunk.
    actuators : Actuators, optional
        Bounds of the actuators (default none).
    settle : float, optional
        Stop each run once it has been settled for good this long (s), for the verdict
        alone (see :func:`~polarsmc.sim.simulate.simulate`); default: to the horizon.

    Returns
    -------
    DataFrame
        One row per run (indexed by its cell): ``x0, y0, theta0``, ``rho0`` (robot from origin), ``rho_r0``
        (reference from origin), ``alpha0``, ``theta_e0``, ``D0``, the summary columns, and
        ``kind``: ``converged``, ``diverged``, ``singular``, ``stalled`` or
        ``not settled``.
    """
    options = Options() if options is None else options
    gains = Gains() if gains is None else gains
    spec, cases, grid = map_cases(name, n, headings)
    if cells is not None:
        cells = np.asarray(cells, dtype=int)
        cases = [cases[j] for j in cells]
        grid = grid.iloc[cells]
    summary = parallel_summary(cases, executor=executor, chunk=chunk, seed=seed,
                               options=options, gains=gains, progress=progress,
                               disturbance=Disturbance(kind="none"), actuators=actuators,
                               settle=settle)
    summary.index = grid.index
    table = grid.join(summary.drop(columns=["run"]))
    table["rho0"] = [c.robot.rho for c in cases]
    table["rho_r0"] = spec.reference.start.rho
    table["alpha0"] = wrap_angle(np.array([c.robot.phi - c.robot.theta for c in cases]))
    table["theta_e0"] = [tracking_errors(0.0, 0.0, c.robot.theta, 0.0, 0.0,
                                         spec.reference.start.theta)[2] for c in cases]
    lg = law_gains(gains, options)
    table["D0"] = [_initial_determinant(c, gains, options, lg) for c in cases]
    ok = tolerance.met(table)
    table["kind"] = np.where(ok, "converged",
                             np.where(table["status"] == "ok", "not settled", table["status"]))
    return table


#: The grid of every law's headline maps: 50 x 50 positions, 8 headings (2 x 10^4 runs).
HEADLINE = {"n": 50, "headings": 8}

#: The largest step of the headline maps in continuous time (s).  A map records nothing,
#: so its steps are bounded only by ``Options.max_step`` (0.01 s, the record interval of
#: a recorded run) and the error control; at 0.05 s the line map takes half the steps
#: with no verdict changed (``benchmarks/settle.py``), and the refinement check of the
#: region chapter re-runs its cells with steps up to 0.01 s and tolerances 100 times
#: tighter.  The tallies of a map's run (peaks, integrals, settling time) are taken at
#: its accepted steps, so their resolution is the step, at most this.
HEADLINE_MAX_STEP = 0.05

#: The dwell (s) after which a headline map's run in continuous time stops once it is
#: settled for good (``simulate(settle=...)``; :data:`polarsmc.sim.params.SETTLE`, as
#: for ``sweep --settle``).  Only the verdict is kept of the time after: the
#: map's final-error columns are those at the stop, ``t_end``.  On 2,048-run maps of the
#: line, the point and the circle for the paper's, the repaired and the velocity laws it
#: saves 17-55 % of the steps with no verdict changed (measured), and the refinement
#: check re-runs headline cells to the full horizon.
HEADLINE_SETTLE = SETTLE


def headline_map(name: str, controller: str = "chwa", system: str = "continuous", *,
                 options: Options | None = None, **kwargs):
    """The headline map ``name`` of one controller, on the book's shared grid.

    Every chapter that shows a law's map asks this question with the same arguments, so
    the results store computes each map once per build.

    Parameters
    ----------
    name : str
        A key of :data:`MAPS`.
    controller : str
        A controller of the registry (``Options.controller``).
    system : str
        ``"continuous"`` or ``"sampled"``.
    options : Options, optional
        The law's other options (e.g. ``derivative="exact"`` or a
        :class:`~polarsmc.sim.params.Repaired` of an ablation); its ``system`` and
        ``controller`` are replaced by the arguments above, and in continuous time its
        ``max_step`` by :data:`HEADLINE_MAX_STEP`.
    **kwargs
        Passed to :func:`region_map` (not ``n`` or ``headings``); in continuous time
        ``settle`` is :data:`HEADLINE_SETTLE` unless given.

    Returns
    -------
    DataFrame
        :func:`region_map`'s table, on :data:`HEADLINE`'s grid.
    """
    base = Options() if options is None else options
    options = replace(base, system=system, controller=controller)
    if system == "continuous":
        options = replace(options, max_step=HEADLINE_MAX_STEP)
        kwargs.setdefault("settle", HEADLINE_SETTLE)
    return region_map(name, options=options, **HEADLINE, **kwargs)


def map_verdict(table, near: float = 5.0) -> dict:
    """The numbers a map's verdict rests on.

    Parameters
    ----------
    table : DataFrame
        From :func:`region_map`.
    near : float
        What "near the origin" means for the robot's start (m).

    Returns
    -------
    dict
        ``runs``, ``converged`` (share), the count of each kind of run that did not
        converge, ``undetermined`` (how many stalled: :data:`UNDETERMINED`), ``failed``
        (the share shown not to converge: :data:`FAILURES`), ``converged at most`` (the
        share that converged or is undetermined), the failure share among robots
        starting within ``near`` m of the origin and beyond, and the share of runs with
        ``D0 < 0`` among failures and among converged runs; "failures" there are the
        runs shown not to converge, undetermined ones left out.

    Examples
    --------
    >>> import pandas as pd
    >>> t = pd.DataFrame({"kind": ["converged", "stalled", "diverged", "converged"],
    ...                   "rho0": [1.0, 9.0, 9.0, 9.0], "D0": [1.0, 1.0, -1.0, 1.0]})
    >>> v = map_verdict(t)
    >>> v["converged"], v["undetermined"], v["failed"], v["converged at most"]
    (0.5, 1, 0.25, 0.75)
    """
    converged = table["kind"] == "converged"
    failed = table["kind"].isin(FAILURES)
    close = table["rho0"] < near
    out = {"runs": int(len(table)), "converged": float(converged.mean())}
    for kind in ("diverged", "singular", "stalled", "not settled"):
        out[kind] = int((table["kind"] == kind).sum())
    out["undetermined"] = int(table["kind"].isin(UNDETERMINED).sum())
    out["failed"] = float(failed.mean())
    out["converged at most"] = float((~failed).mean())
    out["failed near the origin"] = float(failed[close].mean()) if close.any() else np.nan
    out["failed farther out"] = float(failed[~close].mean()) if (~close).any() else np.nan
    neg = table["D0"] < 0
    out["D0 < 0 among failures"] = float(neg[failed].mean()) if failed.any() else np.nan
    out["D0 < 0 among converged"] = (float(neg[converged].mean()) if converged.any()
                                     else np.nan)
    return out
