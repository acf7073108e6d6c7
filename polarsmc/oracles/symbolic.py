"""A symbolic derivation of ds/dt for the surfaces (17) and (32), checked against the laws.

The surface is built in sympy from (13), (14) and (17)/(32), differentiated along the
kinematics (11), the reference model (12) and the plant (22), and evaluated with the input
that a law returns.  With the exact reading this must be the reaching law (26) with the
disturbance amplified by ``I + k0 sgn(s_theta) g e_2^T`` (``k0 h'(s_theta)`` for the
repaired controller's smoothed ``|s_theta|``, whose quadratic band ``h = s_theta^2 / (2 w) + w / 2``
the derivation builds separately); with the kinematic reading, (26)
plus the dropped term ``k0 sgn(s_theta) g u2``.  The signs of ``rho_e``, ``phi_e`` and
``s_theta`` are held constant (the signum version, away from the switching lines), and the
states are kept where no angle wraps.  Needs sympy (the ``book`` extra).
"""

from __future__ import annotations

import numpy as np

from ..laws.sliding import g_vector, position_control, row_sign
from ..base.enums import Mode
from ..sim.packing import kernel_options, law_gains
from ..sim.params import Gains, Options, Repaired

__all__ = ["surface_rate", "check_position_law", "input_matrix", "determinant_bound",
           "domination_obstruction", "sliding_rates", "growth_bound",
           "sliding_jacobian"]


def _surface(sign2, x_rho, x_phi, s_theta, h, k0, sigma_rho, sigma_phi, rho_c, alpha):
    """(17) (``sign2 = 1``) or (32) (``-1``) in sympy: ``M (x + k0 h (sigma_rho,
    sigma_phi / rho_c, 0))`` with ``x = (x_rho, x_phi, s_theta)`` the vector of
    ``e_dot + K e`` and ``h`` for ``|s_theta|``."""
    import sympy as sp

    vec = sp.Matrix([x_rho + k0 * sigma_rho * h, x_phi + k0 / rho_c * sigma_phi * h,
                     s_theta])
    mat = sp.Matrix([[sp.cos(alpha), -rho_c * sp.sin(alpha), 0],
                     [sign2 * sp.sin(alpha), sign2 * rho_c * sp.cos(alpha), 1]])
    return mat * vec


def surface_rate(kind: str = "M", band: bool = False):
    """ds/dt of (17) (``kind="M"``) or (32) (``"N"``) along (11), (12), (22), in sympy.

    Parameters
    ----------
    kind : {"M", "N"}
        The surface.
    band : bool
        ``True``: ``|s_theta|`` replaced by ``s_theta^2 / (2 w_theta) + w_theta / 2``, the smoothed
        ``h`` inside its band ``|s_theta| < w_theta``
        (:func:`~polarsmc.laws.surfaces.abs_smooth`); ``w_theta`` is then the last symbol.
        Outside the band ``h = |s_theta|``, the default expression.

    Returns
    -------
    tuple
        ``(symbols, s, s_dot, s_theta)``: the ordered argument symbols and the sympy
        expressions of the surface (2 entries), its rate (2 entries) and ``s_theta``.
    """
    import sympy as sp

    rc, pc, tc, v, w, rr, pr, tr = sp.symbols(
        "rho_c phi_c theta_c v_c omega_c rho_r phi_r theta_r")
    vr, wr, u1, u2, f1, f2 = sp.symbols("v_r omega_r u1 u2 f1 f2")
    k0, k1, k2, k3 = sp.symbols("k0 k1 k2 k3", positive=True)
    sr, sf, st = sp.symbols("sigma_rho sigma_phi sigma_theta")     # constant signs
    sg = 1 if kind == "M" else -1
    ac, ar = pc - tc, pr - tr
    s_rho = v * sp.cos(ac) - vr * sp.cos(ar) + k1 * (rc - rr)
    s_phi = -v * sp.sin(ac) / rc + vr * sp.sin(ar) / rr + k2 * (pc - pr)
    s_th = (w - wr) + k3 * (tc - tr)
    wt = sp.symbols("w_theta", positive=True)
    h = s_th ** 2 / (2 * wt) + wt / 2 if band else st * s_th          # |s_theta| = sgn(s_theta) s_theta
    s = _surface(sg, s_rho, s_phi, s_th, h, k0, sr, sf, rc, ac)
    states = [rc, pc, tc, v, w, rr, pr, tr]
    rates = [v * sp.cos(ac), -v * sp.sin(ac) / rc, w, u1 - f1, u2 - f2,
             vr * sp.cos(ar), -vr * sp.sin(ar) / rr, wr]
    s_dot = [sum(sp.diff(si, x) * xd for x, xd in zip(states, rates)) for si in s]
    symbols = states + [vr, wr, u1, u2, f1, f2, k0, k1, k2, k3, sr, sf, st]
    if band:
        symbols.append(wt)
    return symbols, list(s), s_dot, s_th


def check_position_law(n: int = 200, seed: int = 4, gains: Gains = Gains(),
                       controller: str = "chwa", smooth_width: float | None = None) -> dict:
    """Largest relative error of the compiled law (20)/(33) against the derivation.

    Parameters
    ----------
    n : int
        Random states per surface.
    seed : int
        Seed of the states.
    gains : Gains
        Gains of the law.
    controller : {"chwa", "repaired"}
        ``"repaired"``: the law with the repaired controller's ``k0``
        (:class:`~polarsmc.sim.params.Repaired`), every state checked (with the paper's
        ``k0``, states with ``|D| < 0.05`` are skipped).
    smooth_width : float, optional
        With ``controller="repaired"``: the width of the smoothed ``|s_theta|``
        (:class:`~polarsmc.sim.params.Repaired`).  Every other state is then placed inside
        the band (``omega_c`` chosen so that ``|s_theta| < 1.5 w`` with ``|s_theta| < w``
        for most), checked against the band's derivation, and ``A = I + k0 h' g e_2^T``
        with ``h' = s_theta / w`` there, ``sgn(s_theta)`` outside.

    Returns
    -------
    dict
        ``{kind: {"surface": e, "exact": e, "kinematic": e, "exact, f != 0": e}}``, each the
        largest error over the states relative to ``1 + max |-Q s - P sgn s|``.
    """
    import sympy as sp

    rng = np.random.default_rng(seed)
    g = gains
    Q, P = np.array([g.q1, g.q2]), np.array([g.p1, g.p2])
    opt = (Options(controller=controller, repaired=Repaired(smooth_width=smooth_width))
           if controller == "repaired" else Options(controller=controller))
    lg = law_gains(g, opt)
    k0, wt = lg.k0, lg.w_theta
    worst = {}
    for kind in ("M", "N"):
        symbols, s_sym, sdot_sym, sth_sym = surface_rate(kind)
        f_s, f_sdot = sp.lambdify(symbols, s_sym), sp.lambdify(symbols, sdot_sym)
        f_sth = sp.lambdify(symbols, sth_sym)
        b_sym, b_s, b_sdot, _ = surface_rate(kind, band=True)
        fb_s, fb_sdot = sp.lambdify(b_sym, b_s), sp.lambdify(b_sym, b_sdot)
        mode = Mode.REVERSE if kind == "N" else Mode.POSITION
        err = {"surface": 0.0, "exact": 0.0, "kinematic": 0.0, "exact, f != 0": 0.0}
        checked = 0
        while checked < n:
            qc = rng.uniform([0.5, -2.5, -2.5], [40, 2.5, 2.5])
            qr = rng.uniform([0.5, -2.5, -2.5], [40, 2.5, 2.5])
            zc, zr = rng.normal(size=2) * 4, (rng.normal() * 6, rng.normal() * 0.5)
            e = qc - qr
            if np.abs(e[1:]).max() >= np.pi:
                continue                    # keep the angle wrap out of the check
            if wt > 0.0 and checked % 2 == 0:   # s_theta = omega_e + k3 theta_e in the band
                zc[1] = zr[1] - g.k3 * e[2] + rng.uniform(-1.5, 1.5) * wt
            base = [*qc, *zc, *qr, *zr]
            sth = f_sth(*base, 0, 0, 0, 0, k0, g.k1, g.k2, g.k3, 1, 1, 1)
            signs = [np.sign(e[0]), np.sign(e[1]), np.sign(sth)]
            inside = abs(sth) < wt
            # h' of the smoothed |s_theta|: s_theta / w in the band, sgn outside
            h_dash = sth / wt if inside else signs[2]
            fs, fsdot, extra = (fb_s, fb_sdot, [wt]) if inside else (f_s, f_sdot, [])
            args = (*qc, *zc, *qr, *zr, lg)
            u1, u2, s1, s2, _, det = position_control(
                *args, kernel_options(Options(derivative="exact", signum="sign")), mode)
            if controller == "chwa" and abs(det) < 0.05:
                continue
            k = [k0, g.k1, g.k2, g.k3, *signs, *extra]
            s = np.array([s1, s2])
            target = -Q * s - P * np.sign(s)
            scale = 1 + np.abs(target).max()
            s_chk = np.array(fs(*base, 0, 0, 0, 0, *k))
            err["surface"] = max(err["surface"], np.abs(s_chk - s).max() / scale)
            sdot = np.array(fsdot(*base, u1, u2, 0, 0, *k))
            err["exact"] = max(err["exact"], np.abs(sdot - target).max() / scale)
            gv = np.array(g_vector(qc[1] - qc[2], signs[0], signs[1], row_sign(mode)))
            # the kinematic reading leaves k0 sgn(s_theta) g u2 in ds/dt
            ku1, ku2 = position_control(
                *args, kernel_options(Options(derivative="kinematic", signum="sign")), mode)[:2]
            sdot_k = np.array(fsdot(*base, ku1, ku2, 0, 0, *k))
            err["kinematic"] = max(err["kinematic"], np.abs(
                sdot_k - (target + k0 * h_dash * gv * ku2)).max() / scale)
            # with a disturbance, the exact reading sees (I + k0 h'(s_theta) g e2^T) f
            f = rng.uniform(-0.5, 0.5, size=2)
            sdot_f = np.array(fsdot(*base, u1, u2, *f, *k))
            amplified = f + k0 * h_dash * gv * f[1]
            err["exact, f != 0"] = max(err["exact, f != 0"],
                                       np.abs(sdot_f - (target - amplified)).max() / scale)
            checked += 1
        worst[kind] = err
    return worst


def input_matrix(kind: str = "M"):
    """``A = d(ds/dt)/du`` of (17) or (32) in sympy, and ``d(ds/dt)/df``, with the
    derivation's ``g``.

    Returns
    -------
    dict
        ``A``, ``A_f`` (``d(ds/dt)/df``), ``expected`` (``I + k0 sgn(s_theta) g e_2^T``
        with ``g`` of :func:`~polarsmc.laws.sliding.g_vector`'s formula), ``det`` (of
        ``A``, simplified) and ``D`` (``1 + k0 sgn(s_theta) g2``): the closed loop of the
        exact solve ``A u = r`` is ``ds/dt = r + b - A f`` with ``b`` free of ``u``.
    """
    import sympy as sp

    symbols, _, s_dot, _ = surface_rate(kind)
    names = {str(x): x for x in symbols}
    u = [names["u1"], names["u2"]]
    f = [names["f1"], names["f2"]]
    k0, st = names["k0"], names["sigma_theta"]
    sr, sf = names["sigma_rho"], names["sigma_phi"]
    a = names["phi_c"] - names["theta_c"]
    sg = 1 if kind == "M" else -1
    A = sp.simplify(sp.Matrix([[sp.diff(e, x) for x in u] for e in s_dot]))
    A_f = sp.simplify(sp.Matrix([[sp.diff(e, x) for x in f] for e in s_dot]))
    g = sp.Matrix([sp.cos(a) * sr - sp.sin(a) * sf, sg * (sp.sin(a) * sr + sp.cos(a) * sf)])
    expected = sp.eye(2) + k0 * st * g * sp.Matrix([[0, 1]])
    return {"A": A, "A_f": A_f, "expected": expected, "det": sp.simplify(A.det()),
            "D": 1 + k0 * st * g[1]}


def determinant_bound():
    """``|g2| <= sqrt(2)`` for switches in ``[-1, 1]``, in sympy.

    ``g2 = +-(sin a x + cos a y)`` is linear in ``(x, y)``, so its extremes over the box
    are at the vertices, ``+-(sin a +- cos a)``; and ``2 - (sin a + cos a)^2 = (sin a -
    cos a)^2 >= 0`` (likewise with the signs swapped).

    Returns
    -------
    dict
        ``residuals``: ``2 - v^2 - w^2`` for the vertex values ``v`` and their
        complements ``w``, each of which must simplify to 0.
    """
    import sympy as sp

    a = sp.symbols("a", real=True)
    s, c = sp.sin(a), sp.cos(a)
    res = [sp.simplify(2 - (s + c) ** 2 - (s - c) ** 2),
           sp.simplify(2 - (s - c) ** 2 - (s + c) ** 2)]
    return {"residuals": res}


def domination_obstruction():
    """The obstruction, in sympy: with row weights ``k_rho = |sin a| + e_rho``, ``k_phi =
    |cos a| + e_phi`` (any ``e > 0``, possibly functions of the state), the smallest
    ``D = 1 + s_t (k_rho sin a s_r + k_phi cos a s_p)`` over the sign patterns
    ``s_r, s_p, s_t = +-1`` is ``-(e_rho |sin a| + e_phi |cos a|) < 0``.

    ``S = |sin a|``, ``C = |cos a|`` (positive symbols with ``S^2 + C^2 = 1``); the sign
    of ``sin a``, ``cos a`` is absorbed into ``s_r``, ``s_p``, and the N-surface's
    ``-g2`` into ``s_t``.

    Returns
    -------
    dict
        ``minimum`` (the smallest ``D``), ``residual`` (``minimum + e_rho S + e_phi C -
        (1 - S^2 - C^2)``, which must be 0: the minimum is ``-(e_rho S + e_phi C)`` on
        ``S^2 + C^2 = 1``), ``gaps`` (every pattern's ``D`` minus the minimum) and
        ``nonnegative`` (whether every gap is a polynomial with positive coefficients).
    """
    import itertools

    import sympy as sp

    S, C, er, ep = sp.symbols("S C e_rho e_phi", positive=True)
    kr, kp = S + er, C + ep
    Ds = [sp.expand(1 + t * (kr * S * r + kp * C * p))
          for r, p, t in itertools.product((-1, 1), repeat=3)]
    low = sp.expand(1 - kr * S - kp * C)            # s_r = s_p = -s_t
    residual = sp.expand(low + er * S + ep * C - (1 - S ** 2 - C ** 2))
    gaps = [sp.expand(d - low) for d in Ds]
    nonneg = all(all(coef > 0 for coef in sp.Poly(gap, S, C, er, ep).coeffs())
                 for gap in gaps if gap != 0)
    return {"minimum": low, "residual": residual, "gaps": gaps, "nonnegative": nonneg}


def sliding_rates(kind: str = "M"):
    """(29): the surface (17) or (32) at ``s = 0`` solved for the position-level rates, in
    sympy.

    With ``x_rho = d rho_e/dt + k1 rho_e``, ``x_phi = d phi_e/dt + k2 phi_e`` (the first
    two entries of the vector in (17)), the switches ``sigma_rho``, ``sigma_phi`` and
    ``h`` standing for ``|s_theta|`` or its smoothing, ``s = 0`` gives ``x_rho = -k0
    sigma_rho h - c s_theta sin a`` and ``rho_c x_phi = -k0 sigma_phi h - c s_theta cos
    a``, ``c = 1`` for (17) and ``-1`` for (32): the form the book's proof step uses.

    Parameters
    ----------
    kind : {"M", "N"}
        The surface.

    Returns
    -------
    dict
        ``solution`` (sympy's, for ``x_rho``, ``x_phi``) and ``residuals`` (the solution
        minus the stated form), each of which must simplify to 0.
    """
    import sympy as sp

    a, st, h = sp.symbols("a s_theta h", real=True)
    rc, k0 = sp.symbols("rho_c k0", positive=True)
    sr, sf, xr, xp = sp.symbols("sigma_rho sigma_phi x_rho x_phi", real=True)
    c = 1 if kind == "M" else -1
    sol = sp.solve(list(_surface(c, xr, xp, st, h, k0, sr, sf, rc, a)), [xr, xp],
                   dict=True)[0]
    stated = {xr: -k0 * sr * h - c * st * sp.sin(a),
              xp: (-k0 * sf * h - c * st * sp.cos(a)) / rc}
    return {"solution": sol,
            "residuals": [sp.simplify(sol[x] - stated[x]) for x in (xr, xp)]}


def growth_bound():
    """The step that gives existence during reaching, in sympy: while ``s`` is bounded,
    the velocities grow at most linearly in ``rho_c``, so ``rho_c`` at most exponentially.

    Four facts, each a residual that must simplify to 0 or an expression that must be
    non-negative:

    * the rows of (17) along the kinematics (11), (12): ``s1 = v_c + k0 h g1 + Gamma1``
      and ``s2 = s_theta + k0 h g2 + Gamma`` with ``Gamma = sin a (k1 rho_e - rho_r_dot)
      + rho_c cos a (k2 phi_e - phi_r_dot)`` and ``Gamma1 = cos a (k1 rho_e -
      rho_r_dot) - rho_c sin a (k2 phi_e - phi_r_dot)`` (``a = phi_c - theta_c``): the
      kinematic identity ``cos a rho_c_dot - rho_c sin a phi_c_dot = v_c`` and ``sin a
      rho_c_dot + rho_c cos a phi_c_dot = 0`` does the work;
    * the smoothed ``h`` (:func:`~polarsmc.laws.surfaces.abs_smooth`) lies between
      ``|x|`` and ``|x| + w/2``: inside its band ``h - |x| = (|x| - w)^2 / (2 w)``;
    * hence, with ``|g2| <= sqrt(2)`` and ``k0 < 1/sqrt(2)``, ``|s_theta + k0 g2 h| >=
      (1 - sqrt(2) k0) |s_theta| - sqrt(2) k0 w / 2``, i.e. ``|s_theta| <= (|s2| +
      |Gamma| + sqrt(2) k0 w / 2) / (1 - sqrt(2) k0)``: the ``margin`` entry is the
      difference of the two sides of the first inequality, non-negative;
    * Gronwall: ``rho(t) = (1 + rho0) exp(C t) - 1`` solves ``rho_dot = C (1 + rho)``,
      the bound on ``rho_c_dot = v_c cos a`` once ``|v_c| <= C (1 + rho_c)``.

    Returns
    -------
    dict
        ``rows`` (two residuals of the rows' identities), ``huber`` (the residual of the
        band identity), ``margin`` (``|s_theta + k0 g2 h|`` minus the lower bound, written
        with ``|s_theta| = x >= 0``, ``g2 = -c``, ``c`` in ``[0, sqrt(2)]``, ``h = x + d``,
        ``d`` in ``[0, w/2]``: bilinear in ``c`` and ``d``, so least at a corner of that
        box), ``margin_corners`` (its values at the four corners, each of which must be
        ``>= 0`` for ``k0, w, x >= 0``), and
        ``gronwall`` (the residual of the ODE).

    Examples
    --------
    >>> r = growth_bound()
    >>> [sp == 0 for sp in r["rows"]], r["huber"] == 0, r["gronwall"] == 0
    ([True, True], True, True)
    """
    import sympy as sp

    rc, pc, tc, v, rr, pr, tr, vr = sp.symbols("rho_c phi_c theta_c v_c rho_r phi_r "
                                                "theta_r v_r", real=True)
    k0, k1, k2, h, st = sp.symbols("k0 k1 k2 h s_theta", real=True)
    sr, sf = sp.symbols("sigma_rho sigma_phi", real=True)
    a, ar = pc - tc, pr - tr
    rr_dot, pr_dot = vr * sp.cos(ar), -vr * sp.sin(ar) / rr
    x_rho = v * sp.cos(a) - rr_dot + k1 * (rc - rr)
    x_phi = -v * sp.sin(a) / rc - pr_dot + k2 * (pc - pr)
    s = _surface(1, x_rho, x_phi, st, h, k0, sr, sf, rc, a)
    g1 = sp.cos(a) * sr - sp.sin(a) * sf
    g2 = sp.sin(a) * sr + sp.cos(a) * sf
    gam = sp.sin(a) * (k1 * (rc - rr) - rr_dot) + rc * sp.cos(a) * (k2 * (pc - pr) - pr_dot)
    gam1 = sp.cos(a) * (k1 * (rc - rr) - rr_dot) - rc * sp.sin(a) * (k2 * (pc - pr) - pr_dot)
    rows = [sp.simplify(s[0] - (v + k0 * h * g1 + gam1)),
            sp.simplify(s[1] - (st + k0 * h * g2 + gam))]
    x, w = sp.symbols("x w", positive=True)
    huber = sp.simplify(x ** 2 / (2 * w) + w / 2 - x - (x - w) ** 2 / (2 * w))
    c, d = sp.symbols("c d", nonnegative=True)
    # the worst case of |x + k0 g2 h| >= x - k0 |g2| h is g2 = -c, h = x + d:
    margin = sp.expand((x - k0 * c * (x + d))
                       - ((1 - sp.sqrt(2) * k0) * x - sp.sqrt(2) * k0 * w / 2))
    corners = [sp.simplify(margin.subs({c: cc, d: dd}))
               for cc in (0, sp.sqrt(2)) for dd in (0, w / 2)]
    t, C, r0 = sp.symbols("t C rho0", nonnegative=True)
    rho = (1 + r0) * sp.exp(C * t) - 1
    gronwall = sp.simplify(sp.diff(rho, t) - C * (1 + rho))
    return {"rows": rows, "huber": huber, "margin": margin, "margin_corners": corners,
            "gronwall": gronwall}


def sliding_jacobian(kind: str = "M"):
    """The sliding dynamics on ``s = 0`` inside the layers, linearised at ``e = 0``, in
    sympy: the Jacobian for the local exponential stability of the repaired law.

    On ``s = 0``, (29) gives the rates ``d rho_e/dt = -k1 rho_e - k0 sigma_rho h - c
    s_theta sin a``, ``d phi_e/dt = -k2 phi_e - (k0 sigma_phi h + c s_theta cos a) /
    rho_c`` and ``d theta_e/dt = s_theta - k3 theta_e``, and the second row of the surface
    ``s_theta + k0 h g2 + c Gamma = 0`` (:func:`growth_bound`) fixes ``s_theta`` as a
    function of the errors (its slope in ``s_theta`` is ``D > 0``).  Inside the layers the
    loop is smooth: ``sigma = e / w`` and ``h = s_theta^2 / (2 w_theta) + w_theta / 2``.
    The robot's ``rho_c = rho_r + rho_e`` and ``a = a_r + phi_e - theta_e``; the
    reference enters through ``rho_r``, ``a_r = phi_r - theta_r`` and ``v_r`` (``rho_r_dot
    = v_r cos a_r``, ``phi_r_dot = -v_r sin a_r / rho_r``).  ``e = 0`` with ``s_theta = 0``
    is an equilibrium (``Gamma = 0`` there by the reference's kinematic identity), and
    the implicit function theorem gives ``d s_theta / de = -G_e / G_s``.

    Parameters
    ----------
    kind : {"M", "N"}
        The surface (17) (``c = 1``, ``v_r > 0``) or (32) (``c = -1``).

    Returns
    -------
    dict
        ``jacobian`` (3 x 3 sympy matrix in the symbols), ``symbols`` (the ordered list
        ``rho_r, a_r, v_r, k0, k1, k2, k3, w, w_theta`` of its arguments), ``function``
        (``jacobian`` lambdified over ``symbols``, returning a NumPy array) and
        ``equilibrium`` (the field and ``G`` at ``e = 0``, ``s_theta = 0``: four
        expressions that must simplify to 0).

    Examples
    --------
    >>> r = sliding_jacobian("M")
    >>> [x == 0 for x in r["equilibrium"]]
    [True, True, True, True]
    >>> J = r["function"](20.0, 0.0, 5.0, 0.5, 1.0, 1.0, 0.002, 0.05, 0.05)
    >>> bool(max(np.linalg.eigvals(J).real) < 0)
    True
    """
    import sympy as sp

    rr, ar, vr = sp.symbols("rho_r a_r v_r", real=True)
    k0, k1, k2, k3, w, wt = sp.symbols("k0 k1 k2 k3 w w_theta", positive=True)
    re, pe, te, st = sp.symbols("rho_e phi_e theta_e s_theta", real=True)
    c = 1 if kind == "M" else -1
    rc, a = rr + re, ar + pe - te
    rr_dot, pr_dot = vr * sp.cos(ar), -vr * sp.sin(ar) / rr
    sr, sf = re / w, pe / w
    h = st ** 2 / (2 * wt) + wt / 2
    g2 = c * (sp.sin(a) * sr + sp.cos(a) * sf)
    gam = sp.sin(a) * (k1 * re - rr_dot) + rc * sp.cos(a) * (k2 * pe - pr_dot)
    G = st + k0 * h * g2 + c * gam
    field = sp.Matrix([-k1 * re - k0 * sr * h - c * st * sp.sin(a),
                       -k2 * pe - (k0 * sf * h + c * st * sp.cos(a)) / rc,
                       st - k3 * te])
    e = sp.Matrix([re, pe, te])
    at0 = {re: 0, pe: 0, te: 0, st: 0}
    ds = -sp.Matrix([G]).jacobian(e) / sp.diff(G, st)
    # not simplified: sympy's simplify took 1.7-2.7 s a surface, and the lambdified
    # matrix gives the same numbers (within 4e-16 relative, measured at 200 references)
    jac = (field.jacobian(e) + field.diff(st) * ds).subs(at0)
    symbols = [rr, ar, vr, k0, k1, k2, k3, w, wt]
    equilibrium = [sp.simplify(x.subs(at0)) for x in list(field) + [G]]
    return {"jacobian": jac, "symbols": symbols, "equilibrium": equilibrium,
            "function": sp.lambdify(symbols, jac, "numpy")}
