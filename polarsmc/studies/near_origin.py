"""The law near the origin (:doc:`03_surfaces`, Remark 1): how large the position law's
input grows as ``rho_c -> 0`` with and without the regularisation ``rho_eps``, and how
much Scenario 6, which starts at the origin, depends on the polar angle it is given
there.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..base.enums import Mode
from ..laws.sliding import position_control
from ..model.case import Case
from ..model.scenarios import scenario
from ..sim.packing import kernel_options, law_gains
from ..sim.params import Disturbance, Gains, Options, Switching
from ..sim.simulate import simulate

__all__ = ["input_size", "start_angle_sweep"]


def input_size(rho_c: float, robot, ref, *, rho_eps: float, gains: Gains | None = None):
    """``|u|`` of the position law (20) at distance ``rho_c`` from the origin.

    Parameters
    ----------
    rho_c : float
        The robot's distance from the origin.
    robot : tuple
        ``(phi_c, theta_c, v_c, omega_c)``.
    ref : tuple
        The reference ``(rho_r, phi_r, theta_r, v_r, omega_r)``.
    rho_eps : float
        ``Options.rho_eps``: below it, the law's ``1/rho_c`` terms use ``rho_eps``.
    gains : Gains, optional
        Default: the paper's.

    Returns
    -------
    float

    Examples
    --------
    >>> ref, robot = (25.0, np.pi / 2, 0.0, 4.0, 0.0), (0.4, -0.2, 1.5, 0.3)
    >>> bool(input_size(1e-4, robot, ref, rho_eps=1e-12)
    ...      > 10 * input_size(1e-4, robot, ref, rho_eps=0.01))
    True
    """
    par = law_gains(Gains() if gains is None else gains)
    o = kernel_options(Options(rho_eps=rho_eps), Switching())
    u1, u2 = position_control(rho_c, *robot, *ref, par, o, Mode.POSITION)[:2]
    return np.hypot(u1, u2)


def start_angle_sweep(number: int, phis):
    """Scenario ``number`` run from each initial polar angle ``phi_c(0)`` in ``phis``
    (no disturbance; the rest of the start as in Table II).

    Parameters
    ----------
    number : int
        The scenario.
    phis : iterable of float
        Initial polar angles (rad).

    Returns
    -------
    DataFrame
        The summary, indexed by ``label``, the angle as text (``"+0.79"``).
    """
    sc = scenario(number)
    cases = [Case(sc.reference, replace(sc.robot, phi=p), label=f"{p:+.2f}") for p in phis]
    return simulate(cases, disturbance=Disturbance(kind="none"),
                    record_interval=None).summary().set_index("label")
