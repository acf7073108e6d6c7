import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from polarsmc.model.kinematics import (M_dot, M_matrix, N_dot, N_matrix, cartesian_rates,
                                 cartesian_to_polar, polar_rates, polar_to_cartesian, wrap_angle)

angles = st.floats(-20.0, 20.0, allow_nan=False)
radii = st.floats(1e-3, 100.0, allow_nan=False)
speeds = st.floats(-20.0, 20.0, allow_nan=False)


@given(angles)
def test_wrap_angle_range_and_congruence(a):
    w = float(wrap_angle(a))
    assert -np.pi < w <= np.pi
    k = (a - w) / (2 * np.pi)
    assert abs(k - round(k)) < 1e-9


EDGES = [0.0, -0.0, np.pi, -np.pi, 2 * np.pi, -2 * np.pi, np.nextafter(np.pi, 0.0),
         np.nextafter(-np.pi, -4.0), 1e300, -1e300, 5e-324, np.inf, np.nan]


@settings(max_examples=500)
@given(st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.sampled_from(EDGES)))
def test_wrap_angle_of_a_float_is_the_array_formula_bit_for_bit(a):
    """A float takes a fast path that skips np.mod where it is the identity; an array
    always takes np.mod.  The two must agree in every bit (a start 1e-16 off changes a
    map's runs), the sign of a zero and NaN included."""
    fast = wrap_angle(a)
    formula = wrap_angle(np.array([a]))[0]
    assert np.array_equal(np.array([fast]).view(np.uint64),
                          np.array([formula]).view(np.uint64)) or \
        (np.isnan(fast) and np.isnan(formula)), (a, fast, formula)


@settings(max_examples=200)
@given(radii, angles, angles, speeds, speeds)
def test_M_and_N_map_polar_rates_to_velocities(rho, phi, theta, v, w):
    q_dot = np.array(polar_rates(rho, phi, theta, v, w))
    np.testing.assert_allclose(M_matrix(rho, phi, theta) @ q_dot, [v, w], atol=1e-9 * (1 + abs(v)))
    np.testing.assert_allclose(N_matrix(rho, phi, theta) @ q_dot, [v, w], atol=1e-9 * (1 + abs(v)))


@settings(max_examples=100)
@given(radii, angles, angles, speeds, speeds)
def test_polar_rates_are_the_cartesian_rates_transformed(rho, phi, theta, v, w):
    x, y, _ = polar_to_cartesian(rho, phi, theta)
    xd, yd, _ = cartesian_rates(x, y, theta, v, w)
    rd, pd, _ = polar_rates(rho, phi, theta, v, w)
    # d/dt of rho = hypot(x, y) and phi = atan2(y, x)
    np.testing.assert_allclose(rd, (x * xd + y * yd) / rho, atol=1e-9 * (1 + abs(v)))
    np.testing.assert_allclose(pd, (x * yd - y * xd) / rho**2, atol=1e-9 * (1 + abs(v)) / rho**2)


def test_polar_and_cartesian_models_agree_along_a_trajectory():
    v = lambda t: 2.0 + np.sin(t)
    w = lambda t: 0.5 * np.cos(0.7 * t)

    def cart(t, s):
        return cartesian_rates(*s, v(t), w(t))

    def pol(t, s):
        return polar_rates(*s, v(t), w(t))

    start = (5.0, 0.3, 2.0)
    c = solve_ivp(cart, (0, 6), polar_to_cartesian(*start), rtol=1e-11, atol=1e-11, dense_output=True)
    p = solve_ivp(pol, (0, 6), start, rtol=1e-11, atol=1e-11, dense_output=True)
    t = np.linspace(0, 6, 50)
    xp, yp, thp = polar_to_cartesian(*p.sol(t))
    xc, yc, thc = c.sol(t)
    assert np.min(np.hypot(xc, yc)) > 0.5           # the test stays away from the origin
    np.testing.assert_allclose(xp, xc, atol=1e-7)
    np.testing.assert_allclose(yp, yc, atol=1e-7)
    np.testing.assert_allclose(thp, thc, atol=1e-7)


@given(radii, angles, angles, speeds, speeds)
def test_matrix_rates_match_finite_differences(rho, phi, theta, d1, d2):
    m = np.array([rho, phi, theta])
    md = np.array([d1, d2, 0.3])
    h = 1e-6
    for mat, dot in ((M_matrix, M_dot), (N_matrix, N_dot)):
        fd = (mat(*(m + h * md)) - mat(*(m - h * md))) / (2 * h)
        np.testing.assert_allclose(dot(m, md), fd, atol=1e-4 * (1 + rho) * (1 + abs(d1) + abs(d2)))


def test_cartesian_to_polar_keeps_phi_continuous():
    t = np.linspace(0, 4 * np.pi, 400)
    x, y = np.cos(t), np.sin(t)
    phi = [0.0]
    for xi, yi in zip(x[1:], y[1:]):
        phi.append(cartesian_to_polar(xi, yi, 0.0, phi_prev=phi[-1])[1])
    np.testing.assert_allclose(phi, t, atol=1e-12)


def test_cartesian_to_polar_at_origin_uses_heading_or_previous():
    assert cartesian_to_polar(0.0, 0.0, 0.7)[1] == 0.7
    assert cartesian_to_polar(0.0, 0.0, 0.7, phi_prev=-2.0)[1] == -2.0


def test_reference_accelerations_match_finite_differences_of_the_rates():
    from polarsmc.model.reference import Posture, closed_form, reference_accelerations, reference_rates

    start = Posture(8.0, 0.4, 2.0)
    for v, w in ((5.0, 0.0), (-3.0, 0.6), (2.0, -0.3)):
        t = np.linspace(0.0, 2.0, 2001)
        x, y, th = closed_form(start, v, w, t)
        rho, phi = np.hypot(x, y), np.unwrap(np.arctan2(y, x))
        rates = np.array(reference_rates(rho, phi, th, v, w))
        acc = np.array(reference_accelerations(rho, phi, th, v, w))
        fd = np.gradient(rates, t, axis=1)
        np.testing.assert_allclose(acc[:, 5:-5], fd[:, 5:-5], atol=1e-4)
        # and the rates are those of the closed-form path
        np.testing.assert_allclose(rates[0, 5:-5], np.gradient(rho, t)[5:-5], atol=1e-4)
        np.testing.assert_allclose(rates[1, 5:-5], np.gradient(phi, t)[5:-5], atol=1e-4)


@settings(max_examples=100)
@given(radii, angles, angles, speeds, speeds)
def test_reference_velocities_are_constant_along_12(rho, phi, theta, v, w):
    """d/dt [M(q_r) q_r_dot] = Mdot q_r_dot + M q_r_ddot = z_r_dot = 0: the terms (20) subtracts."""
    from polarsmc.model.reference import reference_accelerations, reference_rates

    qd = np.array(reference_rates(rho, phi, theta, v, w), dtype=float)
    qdd = np.array(reference_accelerations(rho, phi, theta, v, w), dtype=float)
    m = np.array([rho, phi, theta])
    for mat, dot in ((M_matrix, M_dot), (N_matrix, N_dot)):
        zr_dot = dot(m, qd) @ qd + mat(*m) @ qdd
        np.testing.assert_allclose(zr_dot, 0.0, atol=1e-8 * (1 + v * v / rho) * (1 + rho))
