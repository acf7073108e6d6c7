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
