"""Theorem 1 along simulated trajectories: the reaching law (26) and the Lyapunov bound (28)."""

import numpy as np
import pytest

from polarsmc import Disturbance, Gains, Options, scenario, simulate
from polarsmc.oracles.matrix_form import g_vector
from polarsmc.base.enums import Signum
from polarsmc.laws.surfaces import switch as _switch

switch = np.vectorize(lambda x, name, width: _switch(x, Signum.from_name(name), width))

NO_DIST = Disturbance(kind="none")
G = Gains()


def _g(result):
    """g of (17) along the recorded run."""
    return g_vector((result["rho"][0], result["phi"][0], result["theta"][0]),
                    (result["rho_e"][0], result["phi_e"][0], result["theta_e"][0]))


def _fd(result, name):
    x = result[name][0]
    return (x[2:] - x[:-2]) / (2 * result.options.dt), x[1:-1]


@pytest.mark.parametrize("number", [1, 3])
def test_exact_reading_gives_reaching_law_26(number):
    """With derivative='exact' and f = 0, ds/dt = -Q s - P sat(s) holds (finite differences)."""
    r = simulate(scenario(number, duration=4.0), options=Options(derivative="exact"),
                 disturbance=NO_DIST, record_interval=1e-3)
    assert r.status == ["ok"]
    for j, (name, q, p) in enumerate((("s1", G.q1, G.p1), ("s2", G.q2, G.p2))):
        sd, s = _fd(r, name)
        rhs = -q * s - p * switch(s, "sat", 0.05)
        err = np.abs(sd - rhs)
        # ZOH over dt = 1 ms and kinks of sat/|.|: compare the bulk, not every sample
        assert np.median(err) < 1e-3 * (1 + np.median(np.abs(rhs))), name
        assert np.quantile(err, 0.95) < 0.05 * (1 + np.quantile(np.abs(rhs), 0.95)), name


def test_kinematic_reading_residual_is_the_dropped_term():
    """With derivative='kinematic', ds/dt + Q s + P sat(s) = k0 sgn(s_theta) g u2: exactly the
    omega_e_dot part of d/dt |s_theta| that this reading leaves out."""
    r = simulate(scenario(1, duration=4.0), disturbance=NO_DIST, record_interval=1e-3)
    k = slice(1, -1)
    g = _g(r)
    # the central difference spans two control periods: average the two u2 held over them
    u2 = r["u2"][0]
    u2_mid = np.concatenate([[u2[0]], 0.5 * (u2[1:] + u2[:-1])])
    dropped = G.k0 * np.sign(r["s_theta"][0]) * g * u2_mid
    for j, (name, q, p) in enumerate((("s1", G.q1, G.p1), ("s2", G.q2, G.p2))):
        sd, sv = _fd(r, name)
        resid = sd + q * sv + p * switch(sv, "sat", 0.05)
        err = np.abs(resid - dropped[j][k]) / (1 + np.abs(dropped[j][k]))
        assert np.median(err) < 0.02      # measured 0.002-0.01: ZOH and finite differences
        # and the dropped term is not negligible, so the readings really differ
        assert np.quantile(np.abs(dropped[j][k]), 0.9) > 0.1


def test_lyapunov_bound_28_with_signum():
    """Exact reading, signum, f = 0: dV/dt <= -s'Qs - eta1|s1| - eta2|s2| (28), up to the
    discretisation, on the samples where s is away from 0."""
    r = simulate(scenario(1, duration=1.0), options=Options(derivative="exact", signum="sign"),
                 disturbance=NO_DIST, record_interval=1e-3)
    assert r.status == ["ok"]
    s1, s2 = r["s1"][0], r["s2"][0]
    V = 0.5 * (s1**2 + s2**2)
    dV = (V[2:] - V[:-2]) / 2e-3
    a1, a2 = s1[1:-1], s2[1:-1]
    bound = -(G.q1 * a1**2 + G.q2 * a2**2) - G.eta[0] * np.abs(a1) - G.eta[1] * np.abs(a2)
    away = (np.abs(a1) > 0.05) & (np.abs(a2) > 0.05)
    assert away.sum() > 100
    assert np.mean(dV[away] <= bound[away] + 1e-2 * (1 + np.abs(bound[away]))) > 0.99
    assert V[-1] < 1e-2 * V[0]


def test_exact_reading_amplifies_the_disturbance():
    """In the exact reading f2 also enters through d/dt|s_theta|: ds/dt + Q s + P sgn(s) =
    -f - k0 sgn(s_theta) g f2, so a disturbance within Assumption 1's bound can exceed Pf."""
    r = simulate(scenario(1, duration=1.0), options=Options(derivative="exact"),
                 disturbance=Disturbance(kind="clipped"), record_interval=1e-3)
    k = slice(1, -1)
    g = _g(r)
    f = np.stack([r["f1"][0], r["f2"][0]])
    f_mid = np.concatenate([f[:, :1], 0.5 * (f[:, 1:] + f[:, :-1])], axis=1)
    effective = f_mid + G.k0 * np.sign(r["s_theta"][0]) * g * f_mid[1]
    for j, (name, q, p) in enumerate((("s1", G.q1, G.p1), ("s2", G.q2, G.p2))):
        sd, sv = _fd(r, name)
        resid = sd + q * sv + p * switch(sv, "sat", 0.05)
        with_term = np.median(np.abs(resid + effective[j][k]))
        without = np.median(np.abs(resid + f_mid[j][k]))
        assert with_term < 0.5 * without, (with_term, without)
    assert np.abs(effective).max() > 0.5      # beyond f_m = 0.5 although |f_i| <= 0.5
