"""The compiled law against a sympy derivation (chapter 4 shows the same check)."""

import numpy as np
import pytest

from polarsmc import Gains
from polarsmc.oracles.symbolic import check_position_law, surface_rate


def test_laws_20_and_33_give_the_reaching_law_26_symbolically():
    worst = check_position_law(n=100, seed=4)
    for kind, err in worst.items():
        assert max(err.values()) < 1e-8, (kind, err)


def test_the_symbolic_check_can_fail():
    """Gains other than the law's make ds/dt miss (26): the check sees a wrong law."""
    import sympy as sp

    symbols, s, s_dot, _ = surface_rate("M")
    f_sdot = sp.lambdify(symbols, s_dot)
    from polarsmc.laws.sliding import position_control
    from polarsmc.base.enums import Mode
    from polarsmc.sim.packing import kernel_options, law_gains
    from polarsmc.sim.params import Options

    qc, zc, qr, zr = (10.0, 0.3, 0.1), (1.0, 0.2), (20.0, 0.5, 0.2), (5.0, 0.0)
    wrong = law_gains(Gains(q1=12.0))             # the law built with another Q
    u1, u2, s1, s2, *_ = position_control(*qc, *zc, *qr, *zr, wrong,
                                          kernel_options(Options(derivative="exact",
                                                                 signum="sign")),
                                          Mode.POSITION)
    g = Gains()
    e = np.subtract(qc, qr)
    k = [g.k0, g.k1, g.k2, g.k3, np.sign(e[0]), np.sign(e[1]), 1.0]
    sdot = np.array(f_sdot(*qc, *zc, *qr, *zr, u1, u2, 0, 0, *k))
    target = -np.array([g.q1, g.q2]) * np.array([s1, s2]) - np.sign([s1, s2])
    assert np.abs(sdot - target).max() > 1e-3


def test_the_growth_bound_of_the_repaired_law_holds_symbolically():
    import sympy as sp

    from polarsmc.oracles.symbolic import growth_bound

    r = growth_bound()
    assert r["rows"] == [0, 0] and r["huber"] == 0 and r["gronwall"] == 0
    k0, w, x = sp.symbols("k0 w x", nonnegative=True)
    for corner in r["margin_corners"]:
        value = corner.subs({sp.Symbol("k0", real=True): 0.3,
                             sp.Symbol("w", positive=True): 0.05,
                             sp.Symbol("x", positive=True): 2.0})
        assert float(value) >= 0, corner
    # the foil: with the factor 1 - k0 in place of 1 - sqrt(2) k0, a corner goes negative
    c, d = sp.symbols("c d", nonnegative=True)
    foil = r["margin"] + (1 - sp.sqrt(2) * sp.Symbol("k0", real=True)) * sp.Symbol(
        "x", positive=True) - (1 - sp.Symbol("k0", real=True)) * sp.Symbol("x", positive=True)
    worst = foil.subs({c: sp.sqrt(2), d: 0, sp.Symbol("k0", real=True): 0.3,
                       sp.Symbol("w", positive=True): 0.05,
                       sp.Symbol("x", positive=True): 2.0})
    assert float(worst) < 0
