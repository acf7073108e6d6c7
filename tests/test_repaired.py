"""The repaired controller: k0 < 1/sqrt(2) keeps D away from zero, and the closed loop is
the reaching law (26) with the disturbance amplified by A, along recorded runs."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from polarsmc import Case, Disturbance, Gains, Options, ParameterError, Repaired, scenario, \
    scenarios, simulate
from polarsmc.laws.sliding import determinant, g_vector
from polarsmc.base.enums import Mode
from polarsmc.studies.experiments import determinant_along, random_postures
from polarsmc.sim.packing import kernel_options, law_gains
from polarsmc.sim.params import REPAIRED_K0_MAX
from polarsmc.studies.reaching import reaching_table
from polarsmc.studies.repair import domination_determinant, reaching_residual

#: the repaired law with the surfaces' |s_theta| (no smoothing)
REPAIRED = Options(controller="repaired", system="continuous",
                   repaired=Repaired(smooth_width=None))
MARGIN = 1.0 - math.sqrt(2.0) * Repaired().k0


# ------------------------------------------------------------------ the gains rule


@pytest.mark.parametrize("k0", [REPAIRED_K0_MAX, 0.71, 1.1, -0.1])
def test_repaired_k0_outside_zero_to_one_over_sqrt2_is_refused(k0):
    with pytest.raises(ParameterError, match=r"repaired k0 must be >= 0 and < 1/sqrt\(2\)"):
        Repaired(k0=k0)


def test_k0_too_close_to_the_bound_for_det_tol_is_refused():
    with pytest.raises(ParameterError, match="det_tol"):
        Options(controller="repaired", repaired=Repaired(k0=0.7071), det_tol=1e-3)


@pytest.mark.parametrize("gains, name", [(Gains(p2=0.8), "p2"), (Gains(p1=0.8), "p1"),
                                         (Gains(p1=1.3, p2=3.0, fm2=1.2), "p1")])
def test_p_that_does_not_dominate_the_amplified_disturbance_is_refused(gains, name):
    i = int(name[1])
    p, fm = getattr(gains, name), getattr(gains, f"fm{i}")
    assert fm < p < Repaired().amplified(gains)[i - 1]      # the case the rule is for
    with pytest.raises(ParameterError, match=f"{name} must be > "):
        simulate(scenario(1), gains=gains, options=Options(controller="repaired"),
                 duration=0.01)
    # the paper's controller accepts them (Theorem 1 asks only p_i > fm_i)
    simulate(scenario(1), gains=gains, duration=0.01, record_interval=None)


def test_the_repaired_controller_takes_its_own_k0_and_the_exact_reading():
    opt = Options(controller="repaired", derivative="kinematic")
    assert law_gains(Gains(), opt).k0 == Repaired().k0 != Gains().k0
    assert law_gains(Gains(), Options()).k0 == 1.1
    assert kernel_options(opt).derivative == 1       # Derivative.EXACT


def test_the_kinematic_reading_of_the_repaired_gains_is_an_ablation_of_the_solve():
    """``Repaired(reading="kinematic")`` keeps the repaired k0 and drops only the solve:
    the kernel gets the kinematic code whatever ``Options.derivative`` says, at k0 = 0
    (A = I) the run is the exact reading's bit for bit, and at k0 = 0.5 it is not."""
    kin = Options(controller="repaired", derivative="exact",
                  repaired=Repaired(reading="kinematic"))
    assert kernel_options(kin).derivative == 0       # Derivative.KINEMATIC
    assert law_gains(Gains(), kin).k0 == Repaired().k0
    with pytest.raises(ParameterError, match="repaired reading must be one of"):
        Repaired(reading="backward")

    def run(k0, reading):
        opt = Options(controller="repaired", system="continuous",
                      repaired=Repaired(k0=k0, reading=reading))
        return simulate(scenario(2), options=opt).to_frame().select_dtypes(
            "number").to_numpy(dtype=float)

    assert np.array_equal(run(0.0, "exact"), run(0.0, "kinematic"), equal_nan=True)
    a, b = run(0.5, "exact"), run(0.5, "kinematic")
    assert a.shape != b.shape or not np.array_equal(a, b, equal_nan=True)


@settings(max_examples=300, deadline=None)
@given(alpha=st.floats(-10, 10), sig_rho=st.floats(-1, 1), sig_phi=st.floats(-1, 1),
       s_theta=st.floats(-5, 5), sign2=st.sampled_from([1.0, -1.0]),
       k0=st.floats(0.0, 0.7))
def test_the_determinant_is_at_least_one_minus_sqrt2_k0_in_both_surfaces(
        alpha, sig_rho, sig_phi, s_theta, sign2, k0):
    g2 = g_vector(alpha, sig_rho, sig_phi, sign2)[1]
    assert determinant(k0, s_theta, g2) >= 1.0 - math.sqrt(2.0) * k0 - 1e-12


@pytest.mark.parametrize("sign2", [1.0, -1.0])
def test_the_bound_on_the_determinant_is_attained(sign2):
    """The bound is tight: a claim of a larger margin would fail here."""
    k0 = Repaired().k0
    a = np.linspace(-np.pi, np.pi, 721)
    worst = min(determinant(k0, st_, g_vector(x, sr, sp, sign2)[1])
                for x in a for sr in (-1.0, 1.0) for sp in (-1.0, 1.0) for st_ in (-1.0, 1.0))
    assert worst == pytest.approx(MARGIN, abs=1e-12)


# ------------------------------------------------------------------ the obstruction


@settings(max_examples=300, deadline=None)
@given(alpha=st.floats(-10, 10), extra_rho=st.floats(1e-6, 5), extra_phi=st.floats(1e-6, 5),
       sign2=st.sampled_from([1.0, -1.0]))
def test_domination_in_both_rows_makes_the_determinant_negative(alpha, extra_rho,
                                                                extra_phi, sign2):
    """k_rho > |sin a| and k_phi > |cos a| (any margins, chosen per state): some sign
    pattern of (rho_e, phi_e, s_theta) has D < 0."""
    k_rho = abs(math.sin(alpha)) + extra_rho
    k_phi = abs(math.cos(alpha)) + extra_phi
    d = domination_determinant(alpha, k_rho, k_phi, sign2)
    assert d < 0
    assert d == pytest.approx(-(extra_rho * abs(math.sin(alpha))
                                + extra_phi * abs(math.cos(alpha))), abs=1e-12)


def test_the_paper_k0_is_the_obstruction_and_the_repaired_k0_escapes_it():
    a = np.linspace(-np.pi, np.pi, 361)
    assert min(domination_determinant(x, 1.1, 1.1) for x in a) < -0.5
    k0 = Repaired().k0
    assert min(domination_determinant(x, k0, k0) for x in a) == pytest.approx(MARGIN)


# ------------------------------------------------------------------ along runs


def _position_det(result):
    det, mode = result["det"], result["mode"]
    return det[(mode == Mode.POSITION) | (mode == Mode.REVERSE)]


def test_the_determinant_stays_above_the_margin_in_the_six_scenarios():
    r = simulate(scenarios(), options=REPAIRED, disturbance=Disturbance(kind="none"),
                 record_interval=0.01)
    assert r.status == ["ok"] * 6
    det = _position_det(r)
    assert det.min() >= MARGIN - 1e-12
    assert (r.summary()["min_det"] >= MARGIN - 1e-12).all()
    assert set(np.unique(r["mode"][np.isfinite(r["mode"])])) >= {Mode.POSITION,
                                                                  Mode.REVERSE}
    # the recorded D is the formula's, recomputed from the records
    for i in range(6):
        position = (r["mode"][i] == Mode.POSITION) | (r["mode"][i] == Mode.REVERSE)
        np.testing.assert_allclose(determinant_along(r, i)[position],
                                   r["det"][i][position], rtol=0, atol=1e-12)
    # the paper's k0 with the same reading falls below it (the check can fail)
    paper = simulate(scenarios(), options=Options(system="continuous", derivative="exact"),
                     disturbance=Disturbance(kind="none"), record_interval=None)
    assert paper.summary()["min_det"].min() < MARGIN


def test_the_determinant_stays_above_the_margin_from_random_postures():
    postures = random_postures(24, seed=11)
    cases = [Case(scenario(n).reference, p, duration=4.0) for n in (1, 4) for p in postures]
    r = simulate(cases, options=REPAIRED, disturbance=Disturbance(kind="worst"),
                 record_interval=None)
    s = r.summary()
    assert (s["min_det"] >= MARGIN - 1e-12).all()
    assert (s["status"] != "singular").all()


@pytest.mark.parametrize("kind", ["none", "constant", "worst"])
def test_along_runs_ds_dt_is_the_reaching_law_with_the_amplified_disturbance(kind):
    """ds/dt = -Q s - P sat(s) - A f outside the boundary layer, f at the bound 0.5 =
    fm of the gains; V = |s|^2 / 2 decreases there, within the proof's bound."""
    _assert_reaching_law(REPAIRED, kind, bound_negative=True)


def _assert_reaching_law(options, kind, *, bound_negative):
    """Along Scenarios 1 and 4 (continuous, 3 s, f of ``kind`` at the bound 0.5): ds/dt
    matches the reaching law outside the layer, V decreases, within the proof's bound."""
    for row in reaching_table(options, [kind]).to_dict("records"):
        assert row["status"] == "ok"
        assert row["instants"] > 400
        assert row["error"] < 1e-3, row
        assert row["V falls"]
        if bound_negative:
            assert row["bound negative"]
        assert row["within bound"]
        if kind != "none":
            # the foil: the disturbance without A's amplification misses
            assert row["error without A"] > 0.05


# ------------------------------------------------------------------ sympy


def test_the_repaired_law_gives_the_reaching_law_26_symbolically():
    from polarsmc.oracles.symbolic import check_position_law

    worst = check_position_law(n=40, seed=5, controller="repaired")
    for kind, err in worst.items():
        assert max(err.values()) < 1e-8, (kind, err)


@pytest.mark.parametrize("kind", ["M", "N"])
def test_the_input_matrix_and_its_determinant_symbolically(kind):
    """d(ds/dt)/du = I + k0 sgn(s_theta) g e_2^T = -d(ds/dt)/df, det = 1 + k0 sgn g2."""
    import sympy as sp

    from polarsmc.oracles.symbolic import input_matrix

    m = input_matrix(kind)
    assert sp.simplify(m["A"] - m["expected"]) == sp.zeros(2, 2)
    assert sp.simplify(m["A_f"] + m["A"]) == sp.zeros(2, 2)
    assert sp.simplify(m["det"] - m["D"]) == 0
    # the check can fail: the matrix without the k0 term is not A
    assert sp.simplify(m["A"] - sp.eye(2)) != sp.zeros(2, 2)


def test_g2_is_at_most_sqrt2_symbolically():
    from polarsmc.oracles.symbolic import determinant_bound

    assert determinant_bound()["residuals"] == [0, 0]


def test_the_obstruction_symbolically():
    from polarsmc.oracles.symbolic import domination_obstruction

    ob = domination_obstruction()
    assert ob["residual"] == 0
    assert ob["nonnegative"]
    assert sum(g == 0 for g in ob["gaps"]) == 2       # the minimum: s_r = s_p = -s_t


@pytest.mark.parametrize("kind, sign", [("M", 1), ("N", -1)])
def test_on_the_surface_29_is_the_stated_form(kind, sign):
    """s = 0 solved for x_rho = rho_e' + k1 rho_e and x_phi: the form the book's proof
    uses; and the wrong sign of the s_theta term is not accepted."""
    import sympy as sp

    from polarsmc.oracles.symbolic import sliding_rates

    out = sliding_rates(kind)
    assert out["residuals"] == [0, 0]
    sol = {str(k): v for k, v in out["solution"].items()}
    a, st = sp.symbols("a s_theta", real=True)
    h, k0, sr = sp.symbols("h", real=True), sp.symbols("k0", positive=True), \
        sp.symbols("sigma_rho", real=True)
    wrong = -k0 * sr * h + sign * st * sp.sin(a)
    assert sp.simplify(sol["x_rho"] - wrong) != 0


def test_reaching_residual_of_a_run_that_stopped_has_no_warning_and_no_nan():
    """The paper's exact reading diverges in Scenario 4 within milliseconds: the instants
    after the stop are NaN and are left out, silently (warnings are errors here)."""
    r = simulate(scenario(4), options=Options(system="continuous", derivative="exact"),
                 disturbance=Disturbance(kind="none"), record_interval=1e-3, duration=1.0)
    assert r.status == ["diverged"]
    res = reaching_residual(r, 0)
    assert 0 < len(res) < 50
    assert np.isfinite(res.to_numpy()).all()


# ------------------------------------------------------------------ the smoothed |s_theta|

SMOOTH = Options(controller="repaired", system="continuous")   # the default: w = 0.05


def test_the_default_repaired_law_is_the_smoothed_one():
    assert Repaired().smooth_width == 0.05
    assert law_gains(Gains(), SMOOTH).w_theta == 0.05
    assert law_gains(Gains(), REPAIRED).w_theta == 0.0
    assert law_gains(Gains(), Options()).w_theta == 0.0


@pytest.mark.parametrize("width", [0.0, -1.0, math.inf, math.nan])
def test_a_smooth_width_that_is_not_positive_and_finite_is_refused(width):
    with pytest.raises(ParameterError, match="repaired smooth_width must be"):
        Repaired(smooth_width=width)


@settings(max_examples=300, deadline=None)
@given(x=st.floats(-1, 1), width=st.floats(1e-3, 0.5))
def test_abs_smooth_is_abs_outside_its_band_and_c1_with_slope_at_most_one(x, width):
    from polarsmc.laws.surfaces import abs_smooth

    h, dh = abs_smooth(x, width)
    assert abs(dh) <= 1.0
    assert h >= abs(x) and h - abs(x) <= width / 2 + 1e-15
    if abs(x) >= width:
        assert (h, dh) == (abs(x), np.sign(x))
    eps = 1e-7 * width                  # h' is its slope (h is C^1 across |x| = width)
    fd = (abs_smooth(x + eps, width)[0] - abs_smooth(x - eps, width)[0]) / (2 * eps)
    assert fd == pytest.approx(dh, abs=1e-6)
    assert abs_smooth(x, 0.0) == (abs(x), np.sign(x))


@settings(max_examples=300, deadline=None)
@given(alpha=st.floats(-10, 10), sig_rho=st.floats(-1, 1), sig_phi=st.floats(-1, 1),
       s_theta=st.floats(-0.2, 0.2), sign2=st.sampled_from([1.0, -1.0]),
       k0=st.floats(0.0, 0.7), width=st.floats(1e-3, 0.5))
def test_the_smoothed_determinant_keeps_the_bound(alpha, sig_rho, sig_phi, s_theta, sign2,
                                                  k0, width):
    g2 = g_vector(alpha, sig_rho, sig_phi, sign2)[1]
    assert determinant(k0, s_theta, g2, width) >= 1.0 - math.sqrt(2.0) * k0 - 1e-12


def test_the_smoothed_law_gives_the_reaching_law_symbolically_inside_its_band():
    from polarsmc.oracles.symbolic import check_position_law

    worst = check_position_law(n=40, seed=5, controller="repaired", smooth_width=0.1)
    for kind, err in worst.items():
        assert max(err.values()) < 1e-8, (kind, err)


def test_the_smoothed_law_misses_the_unsmoothed_derivation_in_its_band():
    """The foil: the law built with h is not the law of |s_theta| inside the band."""
    from polarsmc.laws.sliding import position_control

    qc, zc, qr, zr = (10.0, 0.3, 0.1), (1.0, 0.0), (20.0, 0.5, 0.2), (5.0, 0.0)
    zc = (1.0, zr[1] - Gains().k3 * (qc[2] - qr[2]) + 0.01)   # s_theta = 0.01
    ko = kernel_options(SMOOTH)
    smooth = position_control(*qc, *zc, *qr, *zr, law_gains(Gains(), SMOOTH), ko, 1)
    plain = position_control(*qc, *zc, *qr, *zr, law_gains(Gains(), REPAIRED), ko, 1)
    assert abs(smooth[4] - 0.01) < 1e-12
    assert np.abs(np.subtract(smooth[:2], plain[:2])).max() > 1e-3


@pytest.mark.parametrize("kind", ["none", "constant", "worst"])
def test_along_smoothed_runs_ds_dt_is_the_reaching_law_with_the_amplified_disturbance(kind):
    _assert_reaching_law(SMOOTH, kind, bound_negative=False)


@pytest.mark.parametrize("kind", ["constant", "worst"])
def test_scenario_6_under_the_disturbance_at_the_bound_stalls_only_without_smoothing(kind):
    """At k0 = 0.65 (the first default, where the stall was found; at 0.5 this scenario
    does not provoke it)."""
    d = Disturbance(kind=kind, bound=0.5)
    k0 = 0.65
    opt = Options(controller="repaired", system="continuous", repaired=Repaired(k0=k0))
    smooth = simulate(scenario(6), options=opt, disturbance=d, record_interval=0.01)
    assert smooth.status == ["ok"]
    assert _position_det(smooth).min() >= 1.0 - math.sqrt(2.0) * k0 - 1e-12
    # the check can fail: the |s_theta| of the paper's surface stalls here
    plain = simulate(scenario(6), disturbance=d, record_interval=None,
                     options=Options(controller="repaired", system="continuous",
                                     repaired=Repaired(k0=k0, smooth_width=None)))
    assert plain.status == ["stalled"]
