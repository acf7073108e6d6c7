"""The disturbance classes of Assumption 1 and the backward-difference reading of (20)."""

import numpy as np
import pytest

from polarsmc import Disturbance, Options, ParameterError, Gains, scenario, simulate
from polarsmc.oracles import matrix_form
from polarsmc.laws.sliding import position_law
from polarsmc.sim.packing import kernel_options, law_gains

DT = 1e-3


def _run(kind, system="sampled", duration=2.0, n=3, seed=4, **kw):
    return simulate(scenario(n, duration=duration), seed=seed, record_interval=DT,
                    disturbance=Disturbance(kind=kind, **kw),
                    options=Options(system=system))


def test_default_draws_are_one_gaussian_pair_per_control_period():
    r = _run("gaussian", duration=0.5)
    g = np.random.Generator(np.random.PCG64(r.seeds[0]))
    expected = g.standard_normal((500, 2)) * np.sqrt(0.5)
    got = np.stack([r["f1"][0][:500], r["f2"][0][:500]], axis=1)
    np.testing.assert_array_equal(got, expected)


@pytest.mark.parametrize("block", [3, 7, 2000])
def test_a_longer_sample_period_holds_each_draw_whatever_the_block(block):
    d = Disturbance(kind="gaussian", sample_period=5 * DT)
    r = simulate(scenario(1, duration=0.5), seed=9, record_interval=DT, disturbance=d,
                 block=block)
    f = np.stack([r["f1"][0][:500], r["f2"][0][:500]], axis=1)
    g = np.random.Generator(np.random.PCG64(r.seeds[0]))
    expected = np.repeat(g.standard_normal((100, 2)) * np.sqrt(0.5), 5, axis=0)
    np.testing.assert_array_equal(f, expected)


def test_sample_period_none_is_the_control_period():
    a = simulate(scenario(2, duration=1.0), seed=1, record_interval=0.01)
    b = simulate(scenario(2, duration=1.0), seed=1, record_interval=0.01,
                 disturbance=Disturbance(sample_period=DT))
    assert np.array_equal(a.signals, b.signals, equal_nan=True)


def test_constant_and_sine_are_signals_of_time_at_the_bound():
    c = _run("constant", bound=0.3)
    assert np.all(c["f1"][0][:-1] == 0.3) and np.all(c["f2"][0][:-1] == 0.3)
    s = _run("sine", bound=0.4, period=0.8, sample_period=0.01)
    t_j = np.floor(s.time[:-1] / 0.01 + 1e-9) * 0.01
    np.testing.assert_allclose(s["f1"][0][:-1], 0.4 * np.sin(2 * np.pi * t_j / 0.8),
                               atol=1e-15)
    np.testing.assert_allclose(s["f2"][0][:-1], 0.4 * np.cos(2 * np.pi * t_j / 0.8),
                               atol=1e-15)


@pytest.mark.parametrize("kind", ["sine", "constant"])
def test_both_systems_see_the_same_disturbance(kind):
    a = _run(kind, sample_period=0.01)
    b = _run(kind, system="continuous", sample_period=0.01)
    for name in ("f1", "f2"):
        np.testing.assert_array_equal(a[name][0][:-1], b[name][0][:-1])


def _oracle_worst(r, k, bound):
    """-bound sgn(A^T s) from the matrix form, A = I + k0 sgn(s_theta) g e_2^T."""
    q_c = [r["rho"][0][k], r["phi"][0][k], r["theta"][0][k]]
    e = [r["rho_e"][0][k], r["phi_e"][0][k], r["theta_e"][0][k]]
    g = matrix_form.g_vector(q_c, e)
    s = np.array([r["s1"][0][k], r["s2"][0][k]])
    A = np.eye(2)
    A[:, 1] += Gains().k0 * np.sign(r["s_theta"][0][k]) * np.asarray(g)
    return A, s, -bound * np.sign(A.T @ s)


def test_worst_case_maximises_the_growth_of_s_over_the_box():
    r = _run("worst", n=1, bound=0.5)
    position = np.flatnonzero(r["mode"][0][:-1] == 0)
    assert len(position) > 1000
    corners = [np.array([a, b]) for a in (-0.5, 0.5) for b in (-0.5, 0.5)]
    for k in position[::97]:
        A, s, f_star = _oracle_worst(r, k, 0.5)
        f = np.array([r["f1"][0][k], r["f2"][0][k]])
        np.testing.assert_array_equal(f, f_star)
        growth = [-(s @ A @ c) for c in corners]        # the f-part of d/dt |s|^2 / 2
        assert -(s @ A @ f) >= max(growth) - 1e-12


def test_worst_case_is_held_over_its_sample_period():
    r = _run("worst", n=1, bound=0.5, sample_period=0.01)
    f1 = r["f1"][0][:-1].reshape(-1, 10)
    assert np.all(f1 == f1[:, :1])
    assert len(np.unique(f1[:, 0])) == 2                 # it does switch sign


def test_worst_case_pushes_harder_than_a_constant_at_the_same_bound():
    worst = _run("worst", n=1, bound=0.5, duration=10.0)
    const = _run("constant", n=1, bound=0.5, duration=10.0)
    assert (worst.summary()["iae"].iloc[0] > const.summary()["iae"].iloc[0])


def test_disturbance_parameters_are_checked():
    with pytest.raises(ParameterError, match="period must be"):
        Disturbance(kind="sine", period=0.0)
    with pytest.raises(ParameterError, match="disturbance kind must be one of"):
        Disturbance(kind="pink")
    with pytest.raises(ParameterError, match="sample_period"):
        simulate(scenario(1, duration=1.0), disturbance=Disturbance(sample_period=1.5e-3))
    with pytest.raises(ParameterError, match="controller='chwa'"):
        simulate(scenario(1, duration=1.0), disturbance=Disturbance(kind="worst"),
                 options=Options(controller="kanayama"))
    with pytest.raises(ParameterError, match="system='sampled'"):
        Options(system="continuous", derivative="backward")


def _law(r, k, options, prev):
    g = Gains()
    q = [r[n][0][k] for n in ("rho", "phi", "theta", "v", "omega")]
    ref = [r[n][0][k] for n in ("rho_r", "phi_r", "theta_r", "v_r", "omega_r")]
    return position_law(*q, *ref, law_gains(g), kernel_options(options), 0, prev)


def test_backward_reading_uses_the_previous_sample():
    opt = Options(derivative="backward")
    r = simulate(scenario(1, duration=1.0), options=opt, record_interval=DT, seed=2)
    for k in (1, 50, 400, 900):
        u1, u2 = _law(r, k, opt, abs(r["s_theta"][0][k - 1]))[:2]
        assert (u1, u2) == (r["u1"][0][k], r["u2"][0][k])
    kin = _law(r, 0, Options(), np.nan)[:2]
    assert kin == (r["u1"][0][0], r["u2"][0][0])         # no previous sample at t = 0


def test_backward_reading_with_the_kinematic_rate_is_the_kinematic_law():
    """If the difference equals the kinematic rate of |s_theta|, the laws agree; any other
    previous value changes u (the check can fail)."""
    r = simulate(scenario(3, duration=0.2), options=Options(), record_interval=DT, seed=0)
    k = 100
    kin = _law(r, k, Options(), np.nan)
    s_t = kin[4]
    theta_e_dot = r["omega"][0][k] - r["omega_r"][0][k]
    prev = abs(s_t) - DT * np.sign(s_t) * Gains().k3 * theta_e_dot
    back = _law(r, k, Options(derivative="backward"), prev)
    np.testing.assert_allclose(back[:2], kin[:2], rtol=1e-9, atol=1e-9)
    other = _law(r, k, Options(derivative="backward"), prev + 1e-3)
    assert abs(other[1] - kin[1]) > 1e-3
