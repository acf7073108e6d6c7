"""The compiled laws: against the matrix-form oracle, against their defining properties,
and the supervisor of Table I, tested once and directly."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from polarsmc import Gains, Options, Repaired, Switching
from polarsmc.oracles import matrix_form as mf
from polarsmc.laws.kanayama import kanayama_control, robot_frame_errors
from polarsmc.laws.sliding import (determinant, g_vector, heading_control, next_mode,
                                  position_control, row_sign)
from polarsmc.base.enums import Mode, Signum
from polarsmc.model.kinematics import polar_to_cartesian
from polarsmc.sim.packing import kernel_options, law_gains
from polarsmc.sim.params import Kanayama
from polarsmc.laws.surfaces import sgn, switch, switch_rate, tracking_errors

G = Gains()
LG = law_gains(G)

state = st.tuples(
    st.floats(0.05, 50.0), st.floats(-6.0, 6.0), st.floats(-6.0, 6.0),   # rho_c, phi_c, theta_c
    st.floats(-15.0, 15.0), st.floats(-3.0, 3.0),                        # v_c, omega_c
    st.floats(0.5, 50.0), st.floats(-6.0, 6.0), st.floats(-6.0, 6.0),    # rho_r, phi_r, theta_r
    st.floats(-15.0, 15.0), st.floats(-1.0, 1.0),                        # v_r, omega_r
)


@settings(max_examples=300, deadline=None)
@given(state, st.sampled_from(["M", "N"]), st.sampled_from(["kinematic", "exact"]),
       st.sampled_from(["sat", "sign"]))
def test_position_law_equals_the_matrix_form(x, kind, derivative, signum):
    rc, pc, tc, v, w, rr, pr, tr, vr, wr = x
    options = Options(derivative=derivative, signum=signum)
    mode = Mode.REVERSE if kind == "N" else Mode.POSITION
    got = position_control(rc, pc, tc, v, w, rr, pr, tr, vr, wr, LG,
                           kernel_options(options), mode)
    u, s, det = mf.position_law((rc, pc, tc), (v, w), (rr, pr, tr), (vr, wr), G, options,
                                kind=kind)
    if derivative == "exact":
        if abs(det) <= 1e-3:
            return
        np.testing.assert_allclose(got[5], det, rtol=1e-9, atol=1e-12)
    scale = 1.0 + np.abs(u).max()
    np.testing.assert_allclose(got[0:2], u, rtol=1e-8, atol=1e-8 * scale)
    np.testing.assert_allclose(got[2:4], s, rtol=1e-9, atol=1e-9 * (1 + np.abs(s).max()))


@settings(max_examples=300, deadline=None)
@given(state, st.sampled_from(["M", "N"]), st.sampled_from([None, 0.05, 0.5]),
       st.floats(-0.6, 0.6))
def test_the_repaired_law_equals_the_matrix_form(x, kind, width, s_theta):
    """The repaired controller (its k0, h(s_theta) and the exact solve) in both forms;
    omega_c is set so that s_theta lands in and around the band of h."""
    rc, pc, tc, v, _, rr, pr, tr, vr, wr = x
    options = Options(controller="repaired", repaired=Repaired(smooth_width=width))
    theta_e = tracking_errors(rc, pc, tc, rr, pr, tr)[2]
    w = wr + s_theta - G.k3 * theta_e
    mode = Mode.REVERSE if kind == "N" else Mode.POSITION
    got = position_control(rc, pc, tc, v, w, rr, pr, tr, vr, wr,
                           law_gains(G, options), kernel_options(options), mode)
    u, s, det = mf.position_law((rc, pc, tc), (v, w), (rr, pr, tr), (vr, wr), G, options,
                                kind=kind)
    assert det >= Repaired().margin - 1e-12
    np.testing.assert_allclose(got[5], det, rtol=1e-9, atol=1e-12)
    scale = 1.0 + np.abs(u).max()
    np.testing.assert_allclose(got[0:2], u, rtol=1e-8, atol=1e-8 * scale)
    np.testing.assert_allclose(got[2:4], s, rtol=1e-9, atol=1e-9 * (1 + np.abs(s).max()))
    if width:          # the oracle with |s_theta| gives another law inside the band
        plain = Options(controller="repaired", repaired=Repaired(smooth_width=None))
        u0 = mf.position_law((rc, pc, tc), (v, w), (rr, pr, tr), (vr, wr), G, plain,
                             kind=kind)[0]
        e = tracking_errors(rc, pc, tc, rr, pr, tr)
        g = mf.g_vector((rc, pc, tc), e, options, kind)
        if abs(s_theta) < 0.5 * width and np.abs(g).max() > 0.1:
            assert np.abs(u0 - u).max() > 1e-9 * scale


@given(state, st.sampled_from(["M", "N"]), st.sampled_from(["sat", "sign"]))
def test_g_and_determinant_equal_the_matrix_form(x, kind, signum):
    rc, pc, tc, _, _, rr, pr, tr, _, _ = x
    options = Options(signum=signum)
    e = tracking_errors(rc, pc, tc, rr, pr, tr)
    code = Signum.from_name(signum)
    sig = switch(e[0], code, 0.05), switch(e[1], code, 0.05)
    sign2 = row_sign(Mode.REVERSE if kind == "N" else Mode.POSITION)
    g = g_vector(pc - tc, *sig, sign2)
    np.testing.assert_allclose(g, mf.g_vector((rc, pc, tc), e, options, kind),
                               rtol=1e-10, atol=1e-12)
    for s_theta in (-0.3, 0.7):
        assert determinant(G.k0, s_theta, g[1]) == pytest.approx(
            float(mf.determinant((rc, pc, tc), e, s_theta, G, options, kind)), abs=1e-12)


def test_determinant_can_vanish_for_k0_above_one():
    # sgn(s_theta) = -1 and g2 = sqrt(2) sin(alpha + pi/4): det = 1 - k0 g2 hits zero
    q_c = (10.0, 0.0, -np.pi / 4)       # alpha = pi/4, so g2 = sqrt(2) with both sgn = 1
    e = (1.0, 1.0, 0.0)
    opt = Options(signum="sign")
    det = float(mf.determinant(q_c, e, -1.0, G, opt))
    assert det == pytest.approx(1 - 1.1 * np.sqrt(2))
    assert det < 0 < float(mf.determinant(q_c, e, +1.0, G, opt))


@given(state, st.booleans())
def test_heading_law_gives_the_reaching_law_of_35(x, brake):
    """With f = 0, (22) makes omega_c_dot = u2, so d/dt s_theta = u2 + k3 theta_e_dot for a
    constant omega_r: the law must make that -q2 s - p2 sat(s); with brake, v_dot = u1 is the
    same reaching law for s_v = v_c - v_r; without it, u1 = 0 as (35) says."""
    _, _, tc, v, w, _, _, tr, vr, wr = x
    opt = kernel_options(switching=Switching(brake=brake))
    u1, u2, s_theta = heading_control(tc, v, w, tr, vr, wr, LG, opt)
    theta_e_dot = w - wr
    assert s_theta == pytest.approx(theta_e_dot + G.k3_heading * tracking_errors(
        0.0, 0.0, tc, 0.0, 0.0, tr)[2], abs=1e-12)
    reach = -G.q2 * s_theta - G.p2 * np.clip(s_theta / 0.05, -1, 1)
    assert u2 + G.k3_heading * theta_e_dot == pytest.approx(reach, rel=1e-12, abs=1e-9)
    s_v = v - vr
    want_u1 = -G.q1 * s_v - G.p1 * np.clip(s_v / 0.05, -1, 1) if brake else 0.0
    assert u1 == pytest.approx(want_u1, rel=1e-12, abs=1e-12)


@given(st.floats(-1, 1), st.floats(-5, 5))
def test_switch_and_its_rate(x, xd):
    assert switch(x, Signum.SIGN, 0.05) == np.sign(x)
    assert switch(x, Signum.SAT, 0.05) == pytest.approx(np.clip(x / 0.05, -1, 1), rel=1e-15)
    assert switch_rate(x, xd, Signum.SIGN, 0.05) == 0.0
    # the rate is the derivative of sat along x + xd t, off the kinks
    h = 1e-7
    if abs(abs(x) - 0.05) > 1e-5:
        fd = (switch(x + xd * h, Signum.SAT, 0.05) - switch(x - xd * h, Signum.SAT, 0.05)) / (2 * h)
        assert switch_rate(x, xd, Signum.SAT, 0.05) == pytest.approx(fd, rel=1e-5, abs=1e-5)


def test_sgn():
    assert [sgn(x) for x in (-2.0, -0.0, 0.0, 1e-300)] == [-1.0, 0.0, 0.0, 1.0]


@given(state)
def test_kanayama_law_in_the_robot_frame(x):
    """The errors are the reference position seen from the robot (a rotation by -theta),
    and u = kv (z_k - z) with z_k of Kanayama et al."""
    rc, pc, tc, v, w, rr, pr, tr, vr, wr = x
    xc, yc, _ = polar_to_cartesian(rc, pc, tc)
    xr, yr, _ = polar_to_cartesian(rr, pr, tr)
    R = np.array([[np.cos(tc), np.sin(tc)], [-np.sin(tc), np.cos(tc)]])
    e_xy = R @ np.array([xr - xc, yr - yc])
    e_x, e_y, e_th = robot_frame_errors(xc, yc, tc, xr, yr, tr)
    np.testing.assert_allclose((e_x, e_y), e_xy, rtol=1e-10, atol=1e-9)
    assert np.cos(e_th) == pytest.approx(np.cos(tr - tc), abs=1e-12)
    kg = Kanayama(kx=1.5, ky=0.7, kth=2.5, kv=8.0)
    opt = kernel_options(Options(controller="kanayama", kanayama=kg))
    u1, u2 = kanayama_control(xc, yc, tc, v, w, xr, yr, tr, vr, wr, opt.law)
    v_k = vr * np.cos(tr - tc) + kg.kx * e_xy[0]
    w_k = wr + vr * (kg.ky * e_xy[1] + kg.kth * np.sin(tr - tc))
    np.testing.assert_allclose((u1, u2), (kg.kv * (v_k - v), kg.kv * (w_k - w)),
                               rtol=1e-9, atol=1e-8)


# --- the supervisor (Table I), once and directly -------------------------------------

SW = Switching()
OPT = kernel_options(switching=SW)
NO_N = kernel_options(switching=Switching(n_surface=False))


@pytest.mark.parametrize("mode, distance, v_c, v_r, opt, want", [
    (Mode.POSITION, 1.0, 3.0, 5.0, OPT, Mode.POSITION),      # moving reference, v_r >= 0
    (Mode.POSITION, 1.0, 3.0, -5.0, OPT, Mode.REVERSE),      # v_r < 0: the N-surface
    (Mode.POSITION, 1.0, 3.0, -5.0, NO_N, Mode.POSITION),    # ... unless switched off
    (Mode.POSITION, 0.01, 0.0, 0.0, OPT, Mode.HEADING),      # still, close, slow: turn
    (Mode.POSITION, 0.01, 0.5, 0.0, OPT, Mode.POSITION),     # still, close, too fast
    (Mode.POSITION, 0.06, 0.0, 0.0, OPT, Mode.POSITION),     # still, slow, too far
    (Mode.POSITION, 0.01, 0.0, 0.1, OPT, Mode.POSITION),     # reference moving
    (Mode.HEADING, 0.2, 3.0, 0.0, OPT, Mode.HEADING),        # hysteresis: stays up to exit
    (Mode.HEADING, 0.25, 0.0, 0.0, OPT, Mode.HEADING),
    (Mode.HEADING, 0.26, 0.0, 0.0, OPT, Mode.POSITION),      # pushed away: position again
    (Mode.HEADING, 0.01, 0.0, -1.0, OPT, Mode.REVERSE),      # reference moves backwards
    (Mode.REVERSE, 0.01, 0.0, 0.0, OPT, Mode.HEADING),
])
def test_supervisor_table_I(mode, distance, v_c, v_r, opt, want):
    assert next_mode(mode, distance, v_c, v_r, opt) == want


def test_supervisor_thresholds_are_the_switching_parameters():
    sw = Switching(enter_distance=0.5, exit_distance=2.0, enter_speed=1.0, still_speed=0.1)
    opt = kernel_options(switching=sw)
    assert next_mode(Mode.POSITION, 0.49, 0.9, 0.05, opt) == Mode.HEADING
    assert next_mode(Mode.POSITION, 0.51, 0.9, 0.05, opt) == Mode.POSITION
    assert next_mode(Mode.HEADING, 1.9, 0.0, 0.0, opt) == Mode.HEADING
    assert next_mode(Mode.HEADING, 1.9, 0.0, 0.2, opt) == Mode.POSITION


def test_remark1_surface_finite_as_rho_c_tends_to_zero():
    """(17) stays finite and converges as rho_c -> 0 (Remark 1); the matrix form agrees off 0."""
    opt = kernel_options()
    vals = []
    for rho_c in (1e-1, 1e-3, 1e-6, 1e-9, 0.0):
        out = position_control(rho_c, 0.4, -0.2, 1.5, 0.3, 25.0, np.pi / 2, 0.0, 4.0, 0.0, LG,
                               opt, Mode.POSITION)
        vals.append(out[2:4])
        if rho_c >= 1e-6:
            e = mf.tracking_errors((rho_c, 0.4, -0.2), (25.0, np.pi / 2, 0.0))
            rho_t = max(rho_c, 0.01)
            e_dot = np.array([1.5 * np.cos(0.6), -1.5 * np.sin(0.6) / rho_t, 0.3]) - \
                np.array([4.0 * np.cos(np.pi / 2), -4.0 * np.sin(np.pi / 2) / 25.0, 0.0])
            np.testing.assert_allclose(out[2:4], mf.surface((rho_c, 0.4, -0.2), e, e_dot, G),
                                       rtol=1e-9)
    vals = np.array(vals)
    assert np.all(np.isfinite(vals))
    np.testing.assert_allclose(vals[-2], vals[-1], atol=1e-6)
