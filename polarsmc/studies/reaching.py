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
from .store import stored

__all__ = ["reaching_summary", "reaching_table", "reaching_escape", "lyapunov_rise_table",
           "reaching_until_flip", "layer_return", "growth_bound_along"]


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


@stored("reaching_table")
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


def lyapunov_rise_table(configs: dict, *, outside: float = 0.05, numbers=range(1, 7),
                        record_interval: float = 1e-3):
    """The share of time ``V`` rises along each scenario, for each configuration
    (:func:`~polarsmc.studies.experiments.lyapunov_rises`).

    Parameters
    ----------
    configs : dict
        Names to ``(options, disturbance)``.
    outside : float
        Count only instants with ``max |s_i| > outside``.
    numbers : iterable of int
        Which scenarios.
    record_interval : float
        Recording interval (s).

    Returns
    -------
    shares : DataFrame
        One column per configuration, one row per scenario (``"Scenario i"``).
    statuses : DataFrame
        The runs' statuses, likewise.
    """
    import pandas as pd

    from ..model.scenarios import scenarios
    from .experiments import lyapunov_rises

    numbers = list(numbers)
    shares, statuses = {}, {}
    for name, (options, disturbance) in configs.items():
        res = simulate(scenarios(numbers), options=options, disturbance=disturbance,
                       record_interval=record_interval)
        shares[name] = [lyapunov_rises(res, i, outside=outside)["share"]
                        for i in range(len(numbers))]
        statuses[name] = res.status
    index = [f"Scenario {n}" for n in numbers]
    return pd.DataFrame(shares, index=index), pd.DataFrame(statuses, index=index)


def reaching_until_flip(result, run: int = 0, gains=None, *, outside: float = 0.05,
                        reached: float = 0.01, guard: float = 0.01,
                        rtol: float = 1e-2) -> dict:
    """(28), ``dV/dt <= -q1 s1^2 - q2 s2^2 - eta1 |s1| - eta2 |s2|``, along a recorded
    run, up to the first sign change of ``rho_e`` or ``phi_e`` (where the law with
    ``sgn`` switches its surface's sign pattern).

    Parameters
    ----------
    result : SimResult
        A recorded run.
    run : int
        Which run.
    gains : Gains, optional
        Default: the run's.
    outside : float
        Use only instants where both ``|s_i| > outside``.
    reached : float
        ``|s|`` below which ``s`` counts as reached.
    guard : float
        Stop this long (s) before the first sign change.
    rtol : float
        The bound's tolerance, relative to ``1 + |bound|`` (``dV/dt`` is a gradient of
        the recorded ``V``).

    Returns
    -------
    dict
        ``share`` of the instants used where the bound holds, ``t_flip`` (the first sign
        change), ``t_reach`` (the first instant with ``|s| < reached``) and ``jump`` (the
        largest ``|s|`` after ``t_flip``).
    """
    g = result.gains[run] if gains is None else gains
    t = result.time
    s1, s2 = result["s1"][run], result["s2"][run]
    V = 0.5 * (s1**2 + s2**2)
    dV = np.gradient(V, t)
    bound = (-(g.q1 * s1**2 + g.q2 * s2**2)
             - g.eta[0] * np.abs(s1) - g.eta[1] * np.abs(s2))
    signs = np.sign(np.stack([result["rho_e"][run], result["phi_e"][run]]))
    flips = np.any(signs[:, 1:] != signs[:, :-1], axis=0)
    t_flip = t[1:][flips][0]
    away = (np.abs(s1) > outside) & (np.abs(s2) > outside)
    before = (t < t_flip - guard) & away
    margin = rtol * (1 + np.abs(bound[before]))
    return {"share": float(np.mean(dV[before] <= bound[before] + margin)),
            "t_flip": float(t_flip),
            "t_reach": float(t[np.argmax(np.hypot(s1, s2) < reached)]),
            "jump": float(np.hypot(s1, s2)[t > t_flip].max())}


def layer_return(result, run: int = 0, layer: float = 0.05) -> dict:
    """When ``|s|`` first enters ``|s| < layer``, and how far it comes back out.

    Parameters
    ----------
    result : SimResult
        A recorded run.
    run : int
        Which run.
    layer : float
        The radius.

    Returns
    -------
    dict
        ``index`` and ``t_reach`` of the first instant inside (index 0 if never),
        ``back_up`` (the largest ``|s|`` from then on) and ``t_back`` (when).
    """
    s_abs = np.hypot(result["s1"][run], result["s2"][run])
    reach = int(np.argmax(s_abs < layer))
    return {"index": reach, "t_reach": float(result.time[reach]),
            "back_up": float(s_abs[reach:].max()),
            "t_back": float(result.time[reach + np.argmax(s_abs[reach:])])}


def growth_bound_along(result, run: int = 0, *, k0: float | None = None) -> dict:
    """The bound ``|s_theta| <= (|s2| + |Gamma| + sqrt(2) k0 w / 2) / (1 - sqrt(2) k0)``
    (:func:`~polarsmc.oracles.symbolic.growth_bound`) checked at every recorded instant
    of a position mode.

    ``Gamma = sin a (k1 rho_e - rho_r_dot) + rho_c cos a (k2 phi_e - phi_r_dot)`` with
    ``a = phi_c - theta_c``, ``rho_r_dot = v_r cos a_r`` and ``phi_r_dot = -v_r sin a_r /
    rho_r`` from the recorded reference (the surface (32) negates ``Gamma``, which leaves
    ``|Gamma|`` unchanged), ``w`` the smoothing width of ``h`` (0 for ``|s_theta|``).  The
    bound grows linearly in ``rho_c`` while ``s`` is bounded, which is what excludes a
    finite escape during reaching.

    Parameters
    ----------
    result : SimResult
        A recorded run of the repaired controller (or any law with ``k0 < 1/sqrt(2)``).
    run : int
        Which run.
    k0 : float, optional
        The ``k0`` the bound is written with (default: the run's own).  A larger one than
        the run's makes a looser bound; the paper's ``k0 > 1/sqrt(2)`` gives none.

    Returns
    -------
    dict
        ``t`` (the instants used), ``s_theta`` (``|s_theta|`` there), ``bound`` (the
        bound there), ``holds`` (``|s_theta| <= bound`` at every one, to ``1e-9``
        relative) and ``ratio`` (the largest ``|s_theta| / bound``).

    Examples
    --------
    >>> from polarsmc import Options, scenario, simulate
    >>> r = simulate(scenario(1, duration=0.5), record_interval=0.01,
    ...              options=Options(controller="repaired", system="continuous"))
    >>> growth_bound_along(r)["holds"]
    True
    """
    from ..base.enums import Mode
    from ..sim.packing import law_gains

    g = result.gains[run]
    lg = law_gains(g, result.options)
    k0 = lg.k0 if k0 is None else k0
    floor = 1.0 - np.sqrt(2.0) * k0
    if not floor > 0:
        raise ValueError(f"the bound needs k0 < 1/sqrt(2), got k0={k0}")
    mode = result["mode"][run]
    keep = np.isin(mode, (Mode.POSITION, Mode.REVERSE))
    rc, pc, tc = (result[n][run][keep] for n in ("rho", "phi", "theta"))
    rr, pr, tr, vr = (result[n][run][keep] for n in ("rho_r", "phi_r", "theta_r", "v_r"))
    a, ar = pc - tc, pr - tr
    rr_dot, pr_dot = vr * np.cos(ar), -vr * np.sin(ar) / rr
    rho_e, phi_e = result["rho_e"][run][keep], result["phi_e"][run][keep]
    gam = (np.sin(a) * (lg.k1 * rho_e - rr_dot)
           + rc * np.cos(a) * (lg.k2 * phi_e - pr_dot))
    s2 = np.abs(result["s2"][run][keep])
    bound = (s2 + np.abs(gam) + np.sqrt(2.0) * k0 * lg.w_theta / 2) / floor
    s_theta = np.abs(result["s_theta"][run][keep])
    ok = np.isfinite(bound) & np.isfinite(s_theta)
    ratio = s_theta[ok] / bound[ok]
    return {"t": result.time[keep][ok], "s_theta": s_theta[ok], "bound": bound[ok],
            "holds": bool(np.all(s_theta[ok] <= bound[ok] * (1 + 1e-9))),
            "ratio": float(ratio.max()) if ratio.size else np.nan}
