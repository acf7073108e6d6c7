"""The repaired law's sliding dynamics: the sympy Jacobian against finite differences
of the numeric field, the Lyapunov region and the trajectory check, each with a foil."""

import functools

import numpy as np
import pytest

from polarsmc import Gains, Repaired
from polarsmc.oracles.symbolic import sliding_jacobian
from polarsmc.studies.linearisation import (lyapunov_matrix, lyapunov_region,
                                            sliding_field, trajectories_decrease)

G, R = Gains(), Repaired()
KW = dict(k0=R.k0, k1=G.k1, k2=G.k2, k3=G.k3, w=0.05, w_theta=0.05)


@pytest.mark.parametrize("kind, ref", [("M", (20.0, 0.0, 5.0)),
                                       ("M", (7.0, 0.4, 5.0)),
                                       ("N", (20.0, 1.1, -12.0))])
def test_the_symbolic_jacobian_is_the_numeric_fields_derivative(kind, ref):
    J = sliding_jacobian(kind)["function"](*ref, *KW.values())
    f = functools.partial(sliding_field, rho_r=ref[0], a_r=ref[1], v_r=ref[2],
                          kind=kind, **KW)
    eps = 1e-7
    Jn = np.column_stack([(f(eps * u)[0] - f(-eps * u)[0]) / (2 * eps)
                          for u in np.eye(3)])
    assert np.abs(J - Jn).max() < 1e-5 * (1 + np.abs(J).max())
    other = "N" if kind == "M" else "M"       # the foil: the other surface's Jacobian
    Jo = sliding_jacobian(other)["function"](*ref, *KW.values())
    assert np.abs(Jo - Jn).max() > 1e-2


def test_the_field_solves_the_surface_row_for_s_theta():
    from polarsmc.laws.surfaces import abs_smooth

    e = np.array([0.02, -0.01, 0.3])
    rates, st = sliding_field(e, 20.0, 0.0, 5.0, **KW)
    a = 0.0 + e[1] - e[2]
    g2 = np.sin(a) * e[0] / 0.05 + np.cos(a) * e[1] / 0.05
    gam = np.sin(a) * (G.k1 * e[0] - 5.0) + 20.02 * np.cos(a) * G.k2 * e[1]
    assert abs(st + R.k0 * abs_smooth(st, 0.05)[0] * g2 + gam) < 1e-12
    assert rates[2] == pytest.approx(st - G.k3 * e[2])


def test_the_region_is_where_v_falls_and_a_wrong_p_is_seen():
    ref = (20.0, 0.0, 5.0)
    J = sliding_jacobian("M")["function"](*ref, *KW.values())
    P = lyapunov_matrix(J)
    assert np.allclose(J.T @ P + P @ J, -np.eye(3))
    f = functools.partial(sliding_field, rho_r=ref[0], a_r=ref[1], v_r=ref[2], **KW)
    reg = lyapunov_region(P, f, w=0.05, w_theta=0.05, directions=100)
    assert 0 < reg["level"] < np.inf
    ok = trajectories_decrease(P, reg["level"], f, starts=5, duration=2.0)
    assert ok["falls"] and ok["final"] < 1e-3 and ok["rate"] > 0
    # the foil: a field with the sign of its feedback reversed makes V rise
    def wrong(e):
        r, st = f(e)
        return -r, st
    bad = trajectories_decrease(P, reg["level"], wrong, starts=3, duration=0.5)
    assert not bad["falls"]
    assert lyapunov_region(P, wrong, w=0.05, w_theta=0.05,
                           directions=20)["cause"] == "V rises"
