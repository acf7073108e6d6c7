"""The heading error after Theorem 1 and the mode switches of Table I (the book's chapter
on heading convergence, and its chapter on reproducibility).

* the reduced heading loop with the position errors held at zero: its surface
  (:func:`reduced_surface`), its dynamics (:func:`reduced_rates`), their Jacobian
  (:func:`reduced_jacobian`) and the equilibria ``theta_e = 0`` and near ``pi``
  (:func:`reduced_equilibria`);
* :func:`near_saddle_case`, a run started next to the saddle of the reduced loop;
* :func:`mode_changes` and :func:`switch_table`, the supervisor's switches along
  recorded runs.
"""

from __future__ import annotations

import numpy as np

from ..laws.sliding import MODES
from ..model.case import Case
from ..model.reference import Posture, Reference
from ..sim.params import Gains

__all__ = ["reduced_surface", "reduced_rates", "reduced_jacobian", "reduced_equilibria",
           "near_saddle_case", "mode_changes", "switch_table"]


def reduced_surface(theta_e, theta_e_dot, vr, sigma, k3):
    """Second entry of the surface (17) (``sigma = 1``) or (32) (``sigma = -1``) with the
    position errors at zero: ``theta_e_dot + k3 theta_e + sigma v_r sin theta_e``.

    Parameters
    ----------
    theta_e, theta_e_dot : float or ndarray
        Heading error (rad) and its rate (rad/s).
    vr : float
        Reference speed (m/s).
    sigma : float
        +1 for (17), -1 for the N-surface (32).
    k3 : float
        The gain ``k3``.

    Returns
    -------
    float or ndarray
        ``s_2`` (rad/s).

    Examples
    --------
    >>> float(reduced_surface(0.0, 1.0, 5.0, 1.0, 0.5))
    1.0
    """
    return theta_e_dot + k3 * theta_e + sigma * vr * np.sin(theta_e)


def reduced_rates(theta_e, theta_e_dot, vr, sigma, gains: Gains, width: float):
    """The reduced heading loop: ``(theta_e_dot, theta_e_ddot)`` under the reaching law
    ``-q2 s2 - p2 sat(s2 / width)``, the position errors held at zero.

    Parameters
    ----------
    theta_e, theta_e_dot : float or ndarray
        Heading error (rad) and its rate (rad/s).
    vr : float
        Reference speed (m/s).
    sigma : float
        +1 for (17), -1 for (32).
    gains : Gains
        ``k3``, ``q2``, ``p2``.
    width : float
        Width of the saturation.

    Returns
    -------
    (float or ndarray, float or ndarray)
        ``theta_e_dot`` and ``theta_e_ddot``.
    """
    s2 = reduced_surface(theta_e, theta_e_dot, vr, sigma, gains.k3)
    slope = gains.k3 + sigma * vr * np.cos(theta_e)
    sat = np.clip(s2 / width, -1.0, 1.0)
    return theta_e_dot, -slope * theta_e_dot - gains.q2 * s2 - gains.p2 * sat


def reduced_jacobian(th, vr, sigma, gains: Gains, width: float, h: float = 1e-6):
    """Central differences of :func:`reduced_rates` at ``(theta_e, theta_e_dot) = (th, 0)``.

    Parameters
    ----------
    th : float
        Heading error of the equilibrium (rad).
    vr, sigma, gains, width
        As :func:`reduced_rates`.
    h : float
        Step of the differences.

    Returns
    -------
    ndarray
        The 2 x 2 Jacobian.
    """
    cols = [(np.array(reduced_rates(th + dx, dy, vr, sigma, gains, width))
             - np.array(reduced_rates(th - dx, -dy, vr, sigma, gains, width))) / (2 * h)
            for dx, dy in ((h, 0.0), (0.0, h))]
    return np.column_stack(cols)


def reduced_equilibria(cases, gains: Gains, width: float):
    """The equilibria ``theta_e* = 0`` and the one near ``pi`` of the reduced loop, with
    the eigenvalues of their Jacobian.

    Parameters
    ----------
    cases : list of (float, float, str)
        ``(v_r, sigma, surface name)``.
    gains : Gains
        ``k3``, ``q2``, ``p2``.
    width : float
        Width of the saturation.

    Returns
    -------
    DataFrame
        One row per case and equilibrium: ``v_r (m/s)``, ``surface``, ``theta_e* (rad)``,
        ``fast (1/s)``, ``slow (1/s)`` (the sorted real parts) and ``type`` (``"stable
        node"`` if both are negative, else ``"saddle"``).
    """
    import pandas as pd
    from scipy.optimize import brentq

    rows = []
    for vr, sigma, surface in cases:
        near_pi = brentq(lambda t: reduced_surface(t, 0.0, vr, sigma, gains.k3), 3.0, 3.3)
        for th in (0.0, near_pi):
            lam = np.sort(np.linalg.eigvals(
                reduced_jacobian(th, vr, sigma, gains, width)).real)
            rows.append({"v_r (m/s)": vr, "surface": surface,
                         "theta_e* (rad)": th, "fast (1/s)": lam[0],
                         "slow (1/s)": lam[1],
                         "type": "stable node" if lam[1] < 0 else "saddle"})
    return pd.DataFrame(rows)


def near_saddle_case(vr: float, start: Posture, offset: float) -> Case:
    """A straight reference at ``vr`` from ``start``, and the robot on it heading
    ``pi - offset`` away, moving at the speed that keeps it on the reference point.

    Parameters
    ----------
    vr : float
        Reference speed (m/s).
    start : Posture
        Start of the reference and the robot's position.
    offset : float
        ``theta_e(0) = pi - offset`` (rad).

    Returns
    -------
    Case
        Labelled ``"v_r = ... m/s"``.
    """
    th0 = np.pi - offset
    robot = Posture(start.rho, start.phi, start.theta + th0)
    return Case(Reference.constant(start, vr, 0.0), robot,
                velocity=(vr * np.cos(th0), 0.0), label=f"v_r = {vr:g} m/s")


def mode_changes(result, run: int = 0) -> list[tuple]:
    """The supervisor's switches along a recorded run.

    Parameters
    ----------
    result : SimResult
        Recorded with the ``mode`` signal.
    run : int
        The run.

    Returns
    -------
    list of tuple
        Per switch: time (s), old and new mode, distance (m), ``|theta_e|`` (rad).
    """
    mode = result["mode"][run]
    at = np.flatnonzero(np.diff(mode) != 0) + 1
    return [(result.time[k], int(mode[k - 1]), int(mode[k]), result["distance"][run][k],
             abs(result["theta_e"][run][k])) for k in at]


def switch_table(result, index=None):
    """Switches, last switch, final mode and final errors of each run of a batch.

    Parameters
    ----------
    result : SimResult
        Recorded with the ``mode`` signal.
    index : pandas.Index, optional
        Row labels (e.g. the seeds).

    Returns
    -------
    DataFrame
        ``switches``, ``last switch (s)`` (NaN without a switch), ``final mode``,
        ``final distance (m)`` and ``final |theta_e| (rad)``.
    """
    import pandas as pd

    s = result.summary()
    last = []
    for mode in result["mode"]:
        changed = np.flatnonzero(np.diff(mode) != 0)
        last.append(result.time[changed[-1] + 1] if changed.size else np.nan)
    return pd.DataFrame({
        "switches": s["mode_switches"].to_numpy(), "last switch (s)": last,
        "final mode": [MODES[m] for m in s["final_mode"]],
        "final distance (m)": s["position_error"].to_numpy(),
        "final |theta_e| (rad)": s["heading_error"].abs().to_numpy()}, index=index)
