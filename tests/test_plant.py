"""The plant step: the generic Runge-Kutta step and the kinematics it integrates."""

import numpy as np
import pytest
from numba import njit

from polarsmc.sim.plant import RK4, Tableau, explicit_rk, rk4_cartesian, rk4_polar


def _integrate(step, y0, args, T, n):
    y = np.array(y0, float)
    k = np.empty((4, y.size))
    y_stage = np.empty(y.size)
    for i in range(n):
        a = np.array([args[0] + i * T / n * args[2], args[1] + i * T / n * args[3],
                      args[2], args[3]])
        step(y, T / n, a, k, y_stage)
    return y


def test_rk4_converges_at_fourth_order():
    """The posture under held accelerations against a tight scipy solution: error ~ h^4."""
    from scipy.integrate import solve_ivp

    a1, a2 = 0.7, -0.4
    v0, w0 = 1.5, 0.8
    T = 2.0

    def f(t, s):
        return [s[3] * np.cos(s[2]), s[3] * np.sin(s[2]), s[4], a1, a2]

    exact = solve_ivp(f, (0, T), (1.0, 2.0, 0.3, v0, w0), rtol=1e-13, atol=1e-13).y[:3, -1]
    errs = [np.abs(_integrate(rk4_cartesian, (1.0, 2.0, 0.3), (v0, w0, a1, a2), T, n)
                   - exact).max() for n in (20, 40, 80, 160)]
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(orders > 3.8), orders
    assert np.all(orders < 4.3), orders


def test_polar_and_cartesian_steps_agree():
    """(10) and (11) are the same kinematics away from the origin."""
    rho, phi, th = 3.0, 0.4, -1.0
    args = (2.0, 0.5, 0.3, -0.2)
    p = _integrate(rk4_polar, (rho, phi, th), args, 1.0, 200)
    c = _integrate(rk4_cartesian, (rho * np.cos(phi), rho * np.sin(phi), th), args, 1.0, 200)
    np.testing.assert_allclose([p[0] * np.cos(p[1]), p[0] * np.sin(p[1]), p[2]], c,
                               atol=1e-9)


@njit(cache=True)
def _exp_rhs(t, y, args, k, i):
    k[i, 0] = args[0] * y[0]


def test_generic_step_takes_any_tableau():
    """Explicit Euler through the same factory is first order; RK4 on y' = y is e^h to h^5."""
    euler = explicit_rk(_exp_rhs, Tableau(a=((0.0,),), c=(0.0,), b_num=(1.0,), b_den=1.0))
    rk4 = explicit_rk(_exp_rhs, RK4)
    for step, n_stages, order in ((euler, 1, 1), (rk4, 4, 4)):
        errs = []
        for n in (10, 20, 40):
            y = np.array([1.0])
            for _ in range(n):
                step(y, 1.0 / n, np.array([1.0]), np.empty((n_stages, 1)), np.empty(1))
            errs.append(abs(y[0] - np.e))
        orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
        assert np.all(np.abs(orders - order) < 0.15), (order, orders)


def test_rk4_tableau_is_consistent():
    b = np.array(RK4.b_num) / RK4.b_den
    A = np.array(RK4.a)
    assert b.sum() == pytest.approx(1.0)
    np.testing.assert_allclose(A.sum(axis=1), RK4.c)
    assert np.all(np.triu(A) == 0.0)


def test_dopri5_is_a_consistent_fifth_order_pair():
    from polarsmc.sim.plant import DOPRI5

    A, b, e, c = (np.array(x) for x in (DOPRI5.a, DOPRI5.b, DOPRI5.e, DOPRI5.c))
    np.testing.assert_allclose(A.sum(axis=1), c, atol=1e-15)
    assert b.sum() == pytest.approx(1.0) and e.sum() == pytest.approx(0.0, abs=1e-15)
    # order conditions up to 5 for the propagated weights (a few of them)
    for q in range(1, 6):
        assert b @ c ** (q - 1) == pytest.approx(1 / q, rel=1e-13)
    assert b @ (A @ c) == pytest.approx(1 / 6, rel=1e-13)


def test_dopri5_step_order_and_error_estimate():
    """On y' = y the step error is O(h^6) and the estimate O(h^5): it sees the error."""
    from polarsmc.sim.plant import DOPRI5, embedded_rk

    step = embedded_rk(_exp_rhs, DOPRI5)
    errs, ests = [], []
    for h in (0.4, 0.2, 0.1):
        y, y_new = np.array([1.0]), np.empty(1)
        est = step(y, h, np.array([1.0]), np.empty((7, 1)), np.empty(1), y_new, 1.0, 0.0,
                   False)
        errs.append(abs(y_new[0] - np.exp(h)))
        ests.append(est)
    assert np.all(np.abs(np.log2(np.array(errs[:-1]) / errs[1:]) - 6) < 0.4), errs
    assert np.all(np.abs(np.log2(np.array(ests[:-1]) / ests[1:]) - 5) < 0.4), ests
    assert ests[-1] > errs[-1]


def test_a_retry_takes_the_first_stage_from_the_last_trial_bit_for_bit():
    """``first_known``: a smaller retry from the same ``y`` gives the bits a fresh step
    gives; the foil, a wrong ``k[0]``, changes them, so ``k[0]`` is what is used."""
    from polarsmc.sim.plant import DOPRI5, embedded_rk

    step = embedded_rk(_exp_rhs, DOPRI5)
    args, y = np.array([1.3]), np.array([0.7])

    def trial(h, k, first_known):
        y_new = np.empty(1)
        err = step(y, h, args, k, np.empty(1), y_new, 1e-9, 1e-6, first_known)
        return y_new[0], err

    k = np.empty((7, 1))
    trial(0.4, k, False)                          # the rejected trial leaves k[0]
    assert trial(0.1, k, True) == trial(0.1, np.empty((7, 1)), False)
    k[0, 0] = 99.0
    assert trial(0.1, k, True) != trial(0.1, np.empty((7, 1)), False)
