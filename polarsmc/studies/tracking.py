"""How a run tracks once its transient is over (:doc:`06_scenarios`): the largest
argument of ``sat`` (below the boundary layer's width the law does not switch), the ripple of ``v_c`` about ``v_r``, the largest
``|omega_c|`` and the turning radius ``|v_c / omega_c|``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["after_transient"]

#: The arguments of ``sat`` in the law: the surfaces and the position errors.
SAT_ARGUMENTS = ("s1", "s2", "s_theta", "rho_e", "phi_e")


def after_transient(result, run: int, start: float) -> dict:
    """Measures of ``run`` over the instants ``t >= start``.

    Parameters
    ----------
    result : SimResult
        A recorded result.
    run : int
        Which run.
    start : float
        The end of the transient (s).

    Returns
    -------
    dict
        ``sat_max`` (the largest ``|s1|``, ``|s2|``, ``|s_theta|``, ``|rho_e|``,
        ``|phi_e|``), ``ripple`` (root mean square of ``v_c - v_r``), ``omega_max`` (the
        largest ``|omega_c|``), ``radius`` (the median ``|v_c / omega_c|``), ``v_min`` and
        ``v_max``.

    Examples
    --------
    >>> from polarsmc import scenario, simulate
    >>> m = after_transient(simulate(scenario(3), record_interval=0.01), 0, 20.0)
    >>> bool(abs(m["radius"] / 50.0 - 1) < 0.01)           # v_r / omega_r = 5 / 0.1
    True
    """
    k = result.time >= start
    v, omega = result["v"][run][k], result["omega"][run][k]
    with np.errstate(divide="ignore", invalid="ignore"):
        radius = np.median(np.abs(v / omega))
    return {"sat_max": max(np.nanmax(np.abs(result[n][run][k])) for n in SAT_ARGUMENTS),
            "ripple": np.sqrt(np.mean((result["v"][run] - result["v_r"][run])[k] ** 2)),
            "omega_max": np.abs(omega).max(), "radius": radius,
            "v_min": v.min(), "v_max": v.max()}
