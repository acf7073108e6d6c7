"""Local exponential stability of the repaired law's sliding dynamics: the nonlinear
field on ``s = 0``, the region where a linearisation's Lyapunov function decreases, and
trajectories that check it.

On ``s = 0`` the errors ``e = (rho_e, phi_e, theta_e)`` move by (29) with ``s_theta``
fixed by the surface's second row, ``s_theta + k0 h(s_theta) g2 + c Gamma = 0`` (``c =
1`` for (17), ``-1`` for (32)); its left side increases in ``s_theta`` with slope ``D >=
1 - sqrt(2) k0``, so :func:`sliding_field` solves it by bisection.  The Jacobian at
``e = 0`` comes from sympy (:func:`polarsmc.oracles.symbolic.sliding_jacobian`; the
layers of the package forbid importing it here, so the book passes it in), and
:func:`lyapunov_region` estimates the largest level set of ``V = e^T P e`` (``J^T P + P J
= -I``) inside the layers on which the nonlinear field makes ``V`` decrease;
:func:`trajectories_decrease` integrates the field from that level set's boundary.
The reference is frozen at one posture (``rho_r``, ``a_r``, ``v_r``): a statement about
the frozen field; :func:`trajectories_decrease` can also let ``rho_r`` move as the line's
does.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..laws.surfaces import abs_smooth

__all__ = ["sliding_field", "lyapunov_matrix", "lyapunov_region", "trajectories_decrease"]


def sliding_field(e, rho_r, a_r, v_r, *, k0, k1, k2, k3, w, w_theta, kind="M"):
    """The rates of ``e`` on ``s = 0`` (29), and ``s_theta`` there.

    Parameters
    ----------
    e : array_like, shape (3,)
        ``(rho_e, phi_e, theta_e)``.
    rho_r, a_r, v_r : float
        The reference's distance, ``phi_r - theta_r`` and speed.
    k0, k1, k2, k3 : float
        Gains (the repaired law's ``k0``).
    w, w_theta : float
        The switches' layer width and the smoothing width of ``h``.
    kind : {"M", "N"}
        The surface.

    Returns
    -------
    tuple
        ``(rates, s_theta)``: an array of the three rates and the float ``s_theta``.

    Examples
    --------
    >>> r, st = sliding_field([0, 0, 0], 20.0, 0.0, 5.0, k0=0.5, k1=2, k2=2,
    ...                       k3=0.002, w=0.05, w_theta=0.05)
    >>> float(np.abs(r).max()), st
    (0.0, 0.0)
    """
    re, pe, te = (float(x) for x in e)
    r0, r1, r2, st = _field(re, pe, te, float(rho_r), float(a_r), float(v_r), float(k0),
                            float(k1), float(k2), float(k3), float(w), float(w_theta),
                            1.0 if kind == "M" else -1.0)
    return np.array([r0, r1, r2]), st


@njit(cache=True)
def _surface_row(st, k0, g2, c, gam, w_theta):
    """The surface's second row ``s_theta + k0 h(s_theta) g2 + c Gamma`` at ``st``."""
    return st + k0 * abs_smooth(st, w_theta)[0] * g2 + c * gam


@njit(cache=True)
def _field(re, pe, te, rho_r, a_r, v_r, k0, k1, k2, k3, w, w_theta, c):
    """:func:`sliding_field`'s arithmetic, compiled: the three rates and ``s_theta``.

    Compiled because the region estimate and the trajectories call it tens of thousands
    of times, and each call bisects about fifty times: in Python, 10 s of chapter
    "Repaired law" went to it."""
    rc, a = rho_r + re, a_r + pe - te
    rr_dot, pr_dot = v_r * math.cos(a_r), -v_r * math.sin(a_r) / rho_r
    sr, sf = min(max(re / w, -1.0), 1.0), min(max(pe / w, -1.0), 1.0)
    sa, ca = math.sin(a), math.cos(a)
    g2 = c * (sa * sr + ca * sf)
    gam = sa * (k1 * re - rr_dot) + rc * ca * (k2 * pe - pr_dot)
    lo, hi = -1.0, 1.0                     # G increases with slope >= 1 - sqrt(2) k0
    while _surface_row(lo, k0, g2, c, gam, w_theta) > 0:
        lo *= 2
    while _surface_row(hi, k0, g2, c, gam, w_theta) < 0:
        hi *= 2
    if _surface_row(0.0, k0, g2, c, gam, w_theta) == 0.0:
        lo = hi = 0.0
    for _ in range(200):
        if hi - lo <= 1e-15 * max(1.0, abs(lo)):
            break
        mid = 0.5 * (lo + hi)
        if _surface_row(mid, k0, g2, c, gam, w_theta) < 0:
            lo = mid
        else:
            hi = mid
    st = 0.5 * (lo + hi)
    h = abs_smooth(st, w_theta)[0]
    return (-k1 * re - k0 * sr * h - c * st * sa,
            -k2 * pe - (k0 * sf * h + c * st * ca) / rc,
            st - k3 * te, st)


def lyapunov_matrix(J):
    """``P`` with ``J^T P + P J = -I`` (``J`` Hurwitz), symmetric positive definite.

    Parameters
    ----------
    J : array_like, shape (3, 3)

    Returns
    -------
    ndarray

    Examples
    --------
    >>> P = lyapunov_matrix(-np.eye(3))
    >>> np.allclose(P, np.eye(3) / 2)
    True
    """
    from scipy.linalg import solve_continuous_lyapunov

    J = np.asarray(J, float)
    P = solve_continuous_lyapunov(J.T, -np.eye(J.shape[0]))
    return 0.5 * (P + P.T)


def lyapunov_region(P, field, *, w, w_theta, directions: int = 400, steps: int = 200,
                    seed: int = 0) -> dict:
    """The largest level ``V = e^T P e <= c`` on which the field makes ``V`` decrease and
    the loop stays smooth (``|rho_e|, |phi_e| < w``, ``|s_theta| < w_theta``), estimated
    along random rays from the origin.

    Along each ray the first radius where ``dV/dt = 2 e^T P f(e) >= 0`` or a layer is left
    bounds ``c`` by ``V`` there; the estimate is the least over the rays (an estimate: a
    ray can miss a thin set where ``V`` rises, which :func:`trajectories_decrease`
    checks).

    Parameters
    ----------
    P : array_like, shape (3, 3)
        From :func:`lyapunov_matrix`.
    field : callable
        ``field(e) -> (rates, s_theta)``, e.g. :func:`sliding_field` with its arguments
        bound.
    w, w_theta : float
        The layers' widths.
    directions, steps : int
        Rays, and radii per ray (geometrically spaced from ``1e-6`` to ``2 max(w, pi)``).
    seed : int
        For the rays.

    Returns
    -------
    dict
        ``level`` (the estimate of ``c``), ``cause`` (``"V rises"`` or ``"layer"``, what
        limits it) and ``rays`` (how many).
    """
    P = np.asarray(P, float)
    rng = np.random.default_rng(seed)
    dirs = rng.normal(size=(directions, 3))
    dirs /= np.linalg.norm(dirs, axis=1)[:, None]
    best, cause = np.inf, None
    rmax = 2.0 * max(w, np.pi)
    for d in dirs:
        for r in np.geomspace(1e-6 * rmax, rmax, steps):
            e = r * d
            V = float(e @ P @ e)
            if V >= best:
                break
            rates, st = field(e)
            layer = abs(e[0]) >= w or abs(e[1]) >= w or abs(st) >= w_theta
            rises = 2.0 * float(e @ P @ rates) >= 0.0
            if layer or rises:
                best, cause = V, ("layer" if layer else "V rises")
                break
    return {"level": float(best), "cause": cause, "rays": directions}


def trajectories_decrease(P, level, field, *, starts: int = 50, duration: float = 5.0,
                          seed: int = 1, moving=None) -> dict:
    """Integrate the field from random points of ``V = level`` and check that ``V``
    falls along every trajectory (at every recorded instant, to ``1e-9`` relative).

    Parameters
    ----------
    P : array_like
        The Lyapunov matrix.
    level : float
        The level set's value.
    field : callable
        ``field(e) -> (rates, s_theta)``, or with ``moving``, ``field(e, t)``.
    starts : int
        How many trajectories.
    duration : float
        How long each (s).
    seed : int
        For the starts.
    moving : bool, optional
        ``True``: ``field`` takes ``(e, t)`` (a reference that moves).

    Returns
    -------
    dict
        ``falls`` (whether ``V`` falls along all), ``worst_rise`` (the largest rise of
        ``V`` between two recorded instants, relative to ``level``), ``final`` (the largest
        ``V(duration) / level``) and ``rate`` (the slowest exponential rate ``-log(V_end /
        V_0) / duration`` over the trajectories).
    """
    from scipy.integrate import solve_ivp

    P = np.asarray(P, float)
    rng = np.random.default_rng(seed)
    L = np.linalg.cholesky(np.linalg.inv(P))
    worst, final, rate = -np.inf, 0.0, np.inf
    for _ in range(starts):
        d = rng.normal(size=3)
        d /= np.linalg.norm(d)
        e0 = np.sqrt(level) * (L @ d)           # e0^T P e0 = level

        def rhs(t, e):
            return (field(e, t) if moving else field(e))[0]

        sol = solve_ivp(rhs, (0.0, duration), e0, rtol=1e-10, atol=1e-14,
                        t_eval=np.linspace(0.0, duration, 501))
        V = np.einsum("in,ij,jn->n", sol.y, P, sol.y)
        worst = max(worst, float(np.max(np.diff(V))) / level)
        final = max(final, float(V[-1] / level))
        rate = min(rate, float(-np.log(V[-1] / V[0]) / duration))
    return {"falls": bool(worst <= 1e-9), "worst_rise": worst, "final": final,
            "rate": rate}
