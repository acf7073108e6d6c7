"""The compiled scalar formulas against the NumPy matrix forms of the same equations."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from polarsmc import Gains, Options
from polarsmc import kernel as K
from polarsmc.controllers import determinant, heading_law, position_law
from polarsmc.simulate import _gains_vector, _options_vector
from polarsmc.params import Switching
from polarsmc.surfaces import surface, switch, switch_rate, tracking_errors

G = Gains()


def _opt(**kw):
    return _options_vector(Options(**kw), Switching())


state = st.tuples(
    st.floats(0.05, 50.0), st.floats(-6.0, 6.0), st.floats(-6.0, 6.0),   # rho_c, phi_c, theta_c
    st.floats(-15.0, 15.0), st.floats(-3.0, 3.0),                        # v_c, omega_c
    st.floats(0.5, 50.0), st.floats(-6.0, 6.0), st.floats(-6.0, 6.0),    # rho_r, phi_r, theta_r
    st.floats(-15.0, 15.0), st.floats(-1.0, 1.0),                        # v_r, omega_r
)


@settings(max_examples=300, deadline=None)
@given(state, st.sampled_from(["M", "N"]), st.sampled_from(["kinematic", "exact"]),
       st.sampled_from(["sat", "sign"]))
def test_position_law_kernel_equals_numpy(x, kind, derivative, signum):
    rc, pc, tc, v, w, rr, pr, tr, vr, wr = x
    opt = _opt(derivative=derivative, signum=signum)
    par = _gains_vector(G)
    got = K.position_control(rc, pc, tc, v, w, rr, pr, tr, vr, wr, par, opt, 1 if kind == "N" else 0)
    u, s, det = position_law((rc, pc, tc), (v, w), (rr, pr, tr), (vr, wr), G, kind=kind,
                             derivative=derivative, signum=signum, width=0.05)
    if derivative == "exact":
        assume_ok = abs(det) > 1e-3
        if not assume_ok:
            return
        np.testing.assert_allclose(got[5], det, rtol=1e-9, atol=1e-12)
    scale = 1.0 + np.abs(u).max()
    np.testing.assert_allclose(got[0:2], u, rtol=1e-8, atol=1e-8 * scale)
    np.testing.assert_allclose(got[2:4], s, rtol=1e-9, atol=1e-9 * (1 + np.abs(s).max()))


@given(state)
def test_heading_law_kernel_equals_numpy(x):
    rc, pc, tc, v, w, rr, pr, tr, vr, wr = x
    for brake in (False, True):
        opt = _options_vector(Options(), Switching(brake=brake))
        got = K.heading_control(tc, v, w, tr, vr, wr, _gains_vector(G), opt)
        u, s = heading_law((rc, pc, tc), (v, w), (rr, pr, tr), (vr, wr), G, brake=brake)
        np.testing.assert_allclose(got[0:2], u, rtol=1e-12, atol=1e-12)
        assert got[2] == pytest.approx(s[1], rel=1e-12, abs=1e-12)


@given(st.floats(-1, 1), st.floats(-5, 5), st.sampled_from([0, 1]))
def test_switch_kernel_equals_numpy(x, xd, sign_mode):
    name = "sign" if sign_mode else "sat"
    assert K.switch(x, sign_mode, 0.05) == pytest.approx(float(switch(x, name, 0.05)))
    assert K.switch_rate(x, xd, sign_mode, 0.05) == pytest.approx(float(switch_rate(x, xd, name, 0.05)))


def test_determinant_can_vanish_for_k0_above_one():
    # sgn(s_theta) = -1 and g2 = sqrt(2) sin(alpha + pi/4): det = 1 - k0 g2 hits zero
    q_c = np.array([10.0, 0.0, -np.pi / 4])        # alpha = pi/4, so g2 = sqrt(2) with both sgn = 1
    e = np.array([1.0, 1.0, 0.0])
    det = determinant(q_c, e, -1.0, G, signum="sign")
    assert det == pytest.approx(1 - 1.1 * np.sqrt(2))
    assert det < 0 < determinant(q_c, e, +1.0, G, signum="sign")


def test_remark1_surface_finite_as_rho_c_tends_to_zero():
    """(17) stays finite and converges as rho_c -> 0 (Remark 1); the matrix form agrees off 0."""
    par = _gains_vector(G)
    opt = _opt()
    vals = []
    for rho_c in (1e-1, 1e-3, 1e-6, 1e-9, 0.0):
        out = K.position_control(rho_c, 0.4, -0.2, 1.5, 0.3, 25.0, np.pi / 2, 0.0, 4.0, 0.0, par, opt, 0)
        vals.append(out[2:4])
        if rho_c >= 1e-6:
            e = tracking_errors((rho_c, 0.4, -0.2), (25.0, np.pi / 2, 0.0))
            rho_t = max(rho_c, 0.01)
            e_dot = np.array([1.5 * np.cos(0.6), -1.5 * np.sin(0.6) / rho_t, 0.3]) - \
                np.array([4.0 * np.cos(np.pi / 2), -4.0 * np.sin(np.pi / 2) / 25.0, 0.0])
            np.testing.assert_allclose(out[2:4], surface((rho_c, 0.4, -0.2), e, e_dot, G), rtol=1e-9)
    vals = np.array(vals)
    assert np.all(np.isfinite(vals))
    np.testing.assert_allclose(vals[-2], vals[-1], atol=1e-6)


def test_rk4_converges_at_fourth_order():
    """plant_rk4 with held accelerations against a tight scipy solution: error ~ h^4."""
    from scipy.integrate import solve_ivp

    a1, a2 = 0.7, -0.4
    y0 = (1.0, 2.0, 0.3, 1.5, 0.8)
    T = 2.0

    def f(t, s):
        return [s[3] * np.cos(s[2]), s[3] * np.sin(s[2]), s[4], a1, a2]

    exact = solve_ivp(f, (0, T), y0, rtol=1e-13, atol=1e-13).y[:, -1]
    errs = []
    for n in (20, 40, 80, 160):
        s = y0
        for _ in range(n):
            s = K.plant_rk4(*s, a1, a2, T / n, False, 0.01)
        errs.append(np.abs(np.array(s) - exact).max())
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(orders > 3.8), orders
    assert np.all(orders < 4.3), orders


def test_rk4_freeze_rule_holds_the_posture_inside_rho_eps():
    s = K.plant_rk4(0.005, 1.0, 0.2, 1.0, 0.5, 0.3, 0.1, 0.01, True, 0.01)
    assert s[:3] == (0.005, 1.0, 0.2)
    assert s[3:] == pytest.approx((1.003, 0.501))


@given(state)
def test_kanayama_kernel_equals_numpy(x):
    from polarsmc.baselines import kanayama_law
    from polarsmc.kinematics import polar_to_cartesian
    from polarsmc.params import Kanayama

    rc, pc, tc, v, w, rr, pr, tr, vr, wr = x
    xc, yc, _ = polar_to_cartesian(rc, pc, tc)
    xr, yr, _ = polar_to_cartesian(rr, pr, tr)
    kg = Kanayama(kx=1.5, ky=0.7, kth=2.5, kv=8.0)
    opt = _options_vector(Options(controller="kanayama", kanayama=kg), Switching())
    got = K.kanayama_control(xc, yc, tc, v, w, xr, yr, tr, vr, wr, opt)
    want = kanayama_law(xc, yc, tc, v, w, xr, yr, tr, vr, wr, kg)
    np.testing.assert_allclose(got, want, rtol=1e-10, atol=1e-9)
