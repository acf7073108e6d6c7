"""The repaired controller (``Options(controller="repaired")``): why ``k0`` must drop
below ``1/sqrt(2)``, and the reaching law (26) checked along recorded runs.

The paper's law (20) is implicit in ``u2``: with ``s`` the surface (17) (or (32)),

    ds/dt = A u + b,   A = I + k0 sgn(s_theta) g e_2^T,   det A = D = 1 + k0 sgn(s_theta) g2,

and ``|g2| <= sqrt(2)``.  The repaired controller keeps Table I and solves ``A u = r``
exactly with ``k0 < 1/sqrt(2)`` (:class:`~polarsmc.sim.params.Repaired`), so ``D >= 1 -
sqrt(2) k0 > 0`` and the closed loop is ``ds/dt = -Q s - P sat(s) - A f``.

* :func:`domination_determinant`: the obstruction.  Any surface of the family
  ``s = M(e_dot + K e) + |s_theta| R(a) (k_rho sgn rho_e, k_phi sgn phi_e)`` whose
  weights dominate both rows of (29) (``k_rho > |sin a|``, ``k_phi > |cos a|``) has a
  sign pattern with ``D < 0``;
* :func:`amplification`: ``A`` (:func:`~polarsmc.laws.sliding.amplification_matrix`) at each
  recorded instant;
* :func:`reaching_residual`: ``ds/dt`` by central differences of the recorded ``s``
  against ``-Q s - P sat(s) - A f``, where the formula is smooth.
"""

from __future__ import annotations

import itertools

import numpy as np

from ..base.enums import Mode, Signum
from .experiments import g_along
from ..sim.packing import law_gains
from ..sim.params import amplified_bounds
from ..laws.sliding import amplification_matrix
from ..laws.surfaces import switch

__all__ = ["domination_determinant", "amplification", "reaching_residual"]


def domination_determinant(alpha, k_rho, k_phi, sign2: float = 1.0) -> float:
    """The smallest ``D = 1 + sgn(s_theta) G2`` over the eight sign patterns of
    ``(rho_e, phi_e, s_theta)``, ``G2 = sign2 (k_rho sin a sgn rho_e + k_phi cos a sgn
    phi_e)``, for the surface with row weights ``k_rho``, ``k_phi`` (the paper's: both
    ``k0``).

    It equals ``1 - k_rho |sin a| - k_phi |cos a|``, which is negative whenever
    ``k_rho > |sin a|`` and ``k_phi > |cos a|`` (domination in both rows of (29)), since
    ``sin^2 a + cos^2 a = 1``.

    Parameters
    ----------
    alpha : float
        ``a = phi_c - theta_c``.
    k_rho, k_phi : float
        Row weights (>= 0), possibly chosen for this ``a``.
    sign2 : float
        1 for the surface (17), -1 for (32).

    Returns
    -------
    float

    Examples
    --------
    >>> round(domination_determinant(0.3, 1.1, 1.1), 6)
    -0.375942
    >>> domination_determinant(0.3, 0.3, 0.3) > 0
    True
    """
    s, c = np.sin(alpha), np.cos(alpha)
    return float(min(1.0 + st * sign2 * (k_rho * s * sr + k_phi * c * sp)
                     for sr, sp, st in itertools.product((-1.0, 1.0), repeat=3)))


def amplification(result, run: int = 0, k0: float | None = None) -> np.ndarray:
    """``A = I + k0 sgn(s_theta) g e_2^T`` at each recorded instant, shape ``(n, 2, 2)``
    (the identity outside the position modes, NaN after the run stopped); with the
    smoothed surface (``Repaired.smooth_width``), ``sgn(s_theta)`` is ``h'(s_theta)``.

    Parameters
    ----------
    result : SimResult
        A recorded result.
    run : int
        Which run.
    k0 : float, optional
        Default: the run's own (the repaired controller's with ``controller="repaired"``).

    Returns
    -------
    ndarray
    """
    lg = law_gains(result.gains[run], result.options)
    k0 = lg.k0 if k0 is None else k0
    g, s_theta, mode = g_along(result, run)
    out = np.full((result.time.size, 2, 2), np.nan)
    out[np.isfinite(mode)] = np.eye(2)
    for j in np.flatnonzero(np.isin(mode, (Mode.POSITION, Mode.REVERSE))):
        out[j] = amplification_matrix(k0, s_theta[j], g[j, 0], g[j, 1], lg.w_theta)
    return out


def reaching_residual(result, run: int = 0, *, amplify: bool = True):
    """``ds/dt`` along a recorded run against the closed loop ``-Q s - P sat(s) - A f``.

    ``ds/dt`` is the central difference of the recorded ``s`` over two record
    intervals.  Only interior instants where the formula is smooth over the window are
    kept: the position law in force, ``mode``, ``sgn(s_theta)`` (only for the paper's
    ``|s_theta|``; the smoothed ``h`` is continuously differentiable) and ``f`` the same at
    the three instants, no angle error (``theta_e``, ``phi_e``, wrapped to ``[-pi, pi)``)
    wrapping between them (the wrap of ``theta_e`` makes ``s_theta`` jump by ``2 pi k3``),
    and every ``|s_i| > w`` (outside the boundary layer, where ``sat(s_i) = sgn(s_i)``).

    Parameters
    ----------
    result : SimResult
        A run of the continuous system recorded at a fine interval.
    run : int
        Which run.
    amplify : bool
        ``False`` compares with ``-Q s - P sat(s) - f`` instead: the check's foil, which
        must miss wherever ``f2 != 0`` and ``k0 g != 0``.

    Returns
    -------
    DataFrame
        Columns ``t``, ``s1``, ``s2``, ``ds1``, ``ds2`` (central differences), ``rate1``,
        ``rate2`` (the formula), ``dV`` (``s^T ds/dt``) and ``bound_dV`` (``sum_i (-q_i
        s_i^2 - (p_i - F_i) |s_i|)``, ``F`` the bounds of ``|(A f)_i|`` for the run's
        ``k0`` and ``fm`` (:func:`~polarsmc.sim.params.amplified_bounds`); negative when
        ``P`` satisfies the reaching condition).
    """
    import pandas as pd

    g = result.gains[run]
    lg = law_gains(g, result.options)
    k0 = lg.k0
    w = result.options.boundary_layer
    t = result.time
    s = np.stack([result["s1"][run], result["s2"][run]], axis=1)
    f = np.stack([result["f1"][run], result["f2"][run]], axis=1)
    mode = result["mode"][run]
    sth = np.sign(result["s_theta"][run])
    if lg.w_theta > 0.0:
        sth = np.ones_like(sth)             # h is C^1: crossing s_theta = 0 is smooth
    A = amplification(result, run)
    Q = np.array([g.q1, g.q2])
    P = np.array([g.p1, g.p2])
    code = Signum.from_name(result.options.signum)
    sat = np.full_like(s, np.nan)           # NaN after a run stopped: no switch there
    live = np.all(np.isfinite(s), axis=1)
    sat[live] = np.vectorize(lambda x: switch(x, code, w), otypes=[float])(s[live])
    Af = np.einsum("nij,nj->ni", A, f) if amplify else f
    rate = -Q * s - P * sat - Af
    ds = np.full_like(s, np.nan)
    h = t[2:] - t[:-2]
    ds[1:-1] = (s[2:] - s[:-2]) / h[:, None]
    position = np.isin(mode, (Mode.POSITION, Mode.REVERSE))
    same = np.zeros(t.size, bool)
    same[1:-1] = (position[1:-1] & (mode[:-2] == mode[1:-1]) & (mode[2:] == mode[1:-1])
                  & (sth[:-2] == sth[1:-1]) & (sth[2:] == sth[1:-1])
                  & np.all(f[:-2] == f[1:-1], axis=1) & np.all(f[2:] == f[1:-1], axis=1))
    for name in ("theta_e", "phi_e"):        # the wrap of an angle error makes s jump
        e = result[name][run]
        same[1:-1] &= (np.abs(e[1:-1] - e[:-2]) < np.pi) & (np.abs(e[2:] - e[1:-1]) < np.pi)
    outside = np.all(np.abs(s) > w, axis=1)
    outside[1:-1] &= np.all(np.abs(s[:-2]) > w, axis=1) & np.all(np.abs(s[2:]) > w, axis=1)
    keep = same & outside & np.all(np.isfinite(ds), axis=1)
    F = np.array(amplified_bounds(k0, g.fm1, g.fm2))
    bound = np.sum(-Q * s * s - (P - F) * np.abs(s), axis=1)
    out = pd.DataFrame({"t": t, "s1": s[:, 0], "s2": s[:, 1], "ds1": ds[:, 0],
                        "ds2": ds[:, 1], "rate1": rate[:, 0], "rate2": rate[:, 1],
                        "dV": np.sum(s * ds, axis=1), "bound_dV": bound})
    return out[keep].reset_index(drop=True)
