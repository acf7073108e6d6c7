import numpy as np
import pytest

from polarsmc import (Case, Disturbance, Gains, Options, Posture, Reference, Switching, scenario,
                      scenarios, simulate)

NO_DIST = Disturbance(kind="none")


def test_batch_equals_one_by_one_bit_for_bit():
    cases = scenarios()
    gains = [Gains(), Gains(q1=12.0), Gains(), Gains(k1=3.0), Gains(), Gains()]
    batch = simulate(cases, gains=gains, seed=7, duration=3.0, record_interval=0.01)
    for i, c in enumerate(cases):
        one = simulate(c, gains=gains[i], seed=[batch.seeds[i]], duration=3.0,
                       record_interval=0.01)
        assert np.array_equal(one.signals[0], batch.signals[i], equal_nan=True)
        assert one.tally[0].tobytes() == batch.tally[i].tobytes()


def test_run_zero_of_an_int_seeded_batch_equals_the_case_alone():
    a = simulate([scenario(1), scenario(2)], seed=3, duration=1.0)
    b = simulate(scenario(1), seed=3, duration=1.0)
    assert np.array_equal(a.signals[0], b.signals[0])


def test_same_seed_same_result_other_seed_other_result():
    a = simulate(scenario(1), seed=11, duration=2.0)
    b = simulate(scenario(1), seed=11, duration=2.0)
    c = simulate(scenario(1), seed=12, duration=2.0)
    assert np.array_equal(a.signals, b.signals)
    assert not np.array_equal(a.signals, c.signals)


def test_recording_interval_and_block_do_not_change_the_integration():
    full = simulate(scenario(3), seed=1, duration=5.0, record_interval=1e-3, block=700)
    coarse = simulate(scenario(3), seed=1, duration=5.0, record_interval=0.5)
    summary = simulate(scenario(3), seed=1, duration=5.0, record_interval=None)
    assert np.array_equal(full.signals[0, ::500], coarse.signals[0])
    assert np.array_equal(full.final, summary.final)
    assert full.tally.tobytes() == summary.tally.tobytes()
    assert summary.time.size == 0 and summary.signals.shape[1] == 0


def test_disturbance_statistics_and_hold():
    r = simulate(scenario(1), seed=5, duration=20.0, record_interval=1e-3)
    f = r["f1"][0][:-1]
    assert abs(f.mean()) < 0.02
    assert f.var() == pytest.approx(0.5, rel=0.03)
    clipped = simulate(scenario(1), seed=5, duration=2.0, record_interval=1e-3,
                       disturbance=Disturbance(kind="clipped"))
    fc = clipped["f1"][0][:-1]
    assert np.abs(fc).max() <= 0.5 and np.mean(np.abs(fc) == 0.5) > 0.3
    # held per control period: recording every 2 ms with dt = 1 ms sees independent draws
    assert abs(np.corrcoef(f[:-1], f[1:])[0, 1]) < 0.03


def test_no_disturbance_is_deterministic_and_seed_free():
    a = simulate(scenario(4), seed=1, duration=2.0, disturbance=NO_DIST)
    b = simulate(scenario(4), seed=2, duration=2.0, disturbance=NO_DIST)
    assert np.array_equal(a.signals, b.signals)
    assert np.all(a["f1"][0][:-1] == 0.0)


def test_polar_angles_are_continuous():
    r = simulate(scenario(4), seed=0, duration=30.0, record_interval=1e-3)
    for name in ("phi", "phi_r", "theta", "theta_r"):
        jumps = np.abs(np.diff(r[name][0]))
        assert jumps.max() < 0.1, name


def test_to_frame_and_summary_shapes():
    r = simulate(scenarios([1, 2]), duration=1.0, record_interval=0.1)
    f = r.to_frame()
    assert len(f) == 2 * 11
    assert {"run", "label", "t", "x", "rho_e", "u1", "mode"} <= set(f.columns)
    assert f.groupby("run")["t"].max().tolist() == [1.0, 1.0]
    s = r.summary()
    assert len(s) == 2 and s["status"].tolist() == ["ok", "ok"]
    assert r["rho_e"].shape == (2, 11) and r.states.shape == (2, 11, 5)
    with pytest.raises(KeyError, match="unknown signal"):
        r["nope"]


def test_diverging_run_ends_with_clear_status_not_nans():
    r = simulate(scenario(4), options=Options(derivative="exact"), duration=5.0, seed=0)
    assert r.status == ["diverged"]
    row = r.summary_records()[0]
    assert row["t_end"] < 5.0
    assert np.isfinite(row["position_error"])
    f = r.to_frame()
    assert f["t"].max() <= row["t_end"] + 1e-12
    assert np.isfinite(f.drop(columns=["label"]).to_numpy(dtype=float)).all()


def test_singular_status_when_determinant_vanishes():
    r = simulate(scenario(2), options=Options(derivative="exact"), duration=10.0, seed=0)
    assert r.status == ["singular"]
    assert r.summary_records()[0]["min_det"] < 1e-3


def test_reference_stops_inside_rho_eps():
    ref = Reference.constant(Posture(2.0, 0.0, np.pi), v=1.0, omega=0.0)   # heads to the origin
    r = simulate(Case(reference=ref, robot=Posture(3.0, 0.5, 0.0)), duration=4.0,
                 disturbance=NO_DIST, record_interval=0.01)
    rho_r = r["rho_r"][0]
    assert rho_r.min() < 0.01
    stop = np.argmax(rho_r < 0.01)
    assert np.all(r["v_r"][0][stop + 1:] == 0.0)
    assert np.ptp(rho_r[stop + 1:]) == 0.0


def test_reference_matches_closed_form():
    from polarsmc.model.reference import closed_form

    s = scenario(4)
    r = simulate(s, duration=10.0, disturbance=NO_DIST, record_interval=0.1)
    x, y, th = closed_form(s.reference.start, -12.0, 0.8, r.time)
    np.testing.assert_allclose(r["x_r"][0], x, atol=1e-8)
    np.testing.assert_allclose(r["y_r"][0], y, atol=1e-8)


def test_piecewise_constant_reference():
    ref = Reference(start=Posture(5.0, 0.0, np.pi / 2), times=(0.0, 2.0), v=(1.0, 0.0),
                    omega=(0.0, 0.0))
    r = simulate(Case(reference=ref, robot=Posture(4.0, 0.0, np.pi / 2)), duration=6.0,
                 disturbance=NO_DIST, record_interval=0.5)
    assert r["v_r"][0][r.time < 2.0].tolist() == [1.0] * 4
    assert np.all(r["v_r"][0][r.time >= 2.0] == 0.0)
    assert r["y_r"][0][-1] == pytest.approx(2.0, abs=1e-9)


def test_scenario6_starts_at_origin_and_leaves_it():
    r = simulate(scenario(6), duration=5.0, disturbance=NO_DIST, record_interval=0.01)
    assert r["rho"][0][0] == 0.0
    assert r.status == ["ok"]
    assert np.all(np.isfinite(r.signals[0]))
    assert r["distance"][0][-1] < 0.05


def test_freeze_rule_keeps_scenario6_at_the_origin():
    """The paper's literal rule (rates zero below rho_eps) leaves a robot at the origin stuck."""
    r = simulate(scenario(6), duration=5.0, options=Options(origin="freeze"),
                 disturbance=NO_DIST, record_interval=0.01)
    assert np.all(r["rho"][0] == 0.0)
    assert r["distance"][0][-1] > 20.0


# Bounds from the measured finals (see the book's scenarios chapter), with a margin of
# at least 5x, and never looser than 0.05 m / 0.02 rad for moving references.
FINAL_BOUNDS = {1: (0.01, 0.005), 2: (0.05, 0.01), 3: (0.01, 0.005), 4: (0.01, 0.005),
                5: (0.01, 0.005), 6: (0.01, 0.005)}


def test_six_scenarios_converge(six):
    for row in six.summary_records():
        n = int(row["label"].split()[-1])
        d, h = FINAL_BOUNDS[n]
        assert row["status"] == "ok", row
        assert row["position_error"] < d, row
        assert abs(row["heading_error"]) < h, row


def test_six_scenarios_converge_across_seeds():
    r = simulate(scenarios() * 4, seed=[s for s in range(4) for _ in range(6)], record_interval=None)
    rows = r.summary_records()
    for row in rows:
        n = int(row["label"].split()[-1])
        d, h = FINAL_BOUNDS[n]
        assert row["status"] == "ok" and row["position_error"] < d and abs(row["heading_error"]) < h, row


def test_scenario4_velocity_follows_negative_reference(six):
    from polarsmc.studies.experiments import SCENARIO4_SPEED, follows_negative_speed

    ev = follows_negative_speed(six, 3)
    assert ev["holds"]
    t, v = six.time, six["v"][3]
    assert np.all(v[t > SCENARIO4_SPEED["t_after"]] < 0)
    assert abs(v[-1] + 12.0) < SCENARIO4_SPEED["tolerance"]


def test_scenario2_position_first_then_heading(six):
    t = six.time
    mode = six["mode"][1]
    switch_t = t[np.argmax(mode == 2)]
    assert mode[0] == 0 and mode[-1] == 2
    d = six["distance"][1]
    th = np.abs(six["theta_e"][1])
    assert d[np.searchsorted(t, switch_t)] < 0.05 and th[np.searchsorted(t, switch_t)] > 0.1
    assert th[-1] < 0.01


def test_switching_hysteresis_validated():
    with pytest.raises(ValueError, match="exit_distance"):
        Switching(enter_distance=1.0, exit_distance=0.5)


def test_origin_rules_on_scenario5_toward_origin():
    """'joint' (default) reproduces both Fig. 3(c) read as a path toward the origin and
    Fig. 3(d); never holding the posture ('cartesian') loses the robot near the origin."""
    from polarsmc import scenario5_toward_origin

    cases = [scenario5_toward_origin()] * 3
    joint = simulate(cases, seed=[1, 2, 3], record_interval=None).summary_records()
    cart = simulate(cases, seed=[1, 2, 3], record_interval=None,
                    options=Options(origin="cartesian")).summary_records()
    assert all(r["status"] == "ok" and r["position_error"] < 0.01 for r in joint)
    assert max(r["position_error"] for r in cart) > 0.1


def test_m_surface_for_negative_vr_converges_to_theta_e_pi():
    """Without the N-surface, Scenario 4's robot tracks the position driving forwards:
    theta_e -> pi, as the analysis after (31) predicts."""
    r = simulate(scenario(4), switching=Switching(n_surface=False), record_interval=None)
    row = r.summary_records()[0]
    assert row["position_error"] < 0.05
    assert abs(abs(row["heading_error"]) - np.pi) < 0.01
    assert row["final_v"] > 11.0


def test_kanayama_baseline_tracks_lines_but_not_a_point():
    """The classical tracker follows Scenario 1's line but cannot stabilise Scenario 2's point
    (no smooth time-invariant feedback can), which the polar controller does."""
    r = simulate(scenarios([1, 2]), options=Options(controller="kanayama"), record_interval=None)
    rows = r.summary_records()
    assert rows[0]["position_error"] < 0.01 and rows[0]["final_mode"] == 3
    assert rows[1]["position_error"] > 1.0 or abs(rows[1]["heading_error"]) > 0.5
    assert rows[0]["mode_switches"] == 0


def test_input_gain_scales_the_applied_input():
    """With f = 0, input_gain = (a, b) makes v_dot = a u1, omega_dot = b u2."""
    r = simulate(scenario(3, duration=0.5), options=Options(input_gain=(0.5, 2.0)),
                 disturbance=NO_DIST, record_interval=1e-3)
    dv = np.diff(r["v"][0]) / 1e-3
    dw = np.diff(r["omega"][0]) / 1e-3
    np.testing.assert_allclose(dv, 0.5 * r["u1"][0][:-1], rtol=1e-9, atol=1e-6)
    np.testing.assert_allclose(dw, 2.0 * r["u2"][0][:-1], rtol=1e-9, atol=1e-6)


def test_seed_sequence_is_not_mutated_and_single_run_equals_run_zero():
    root = np.random.SeedSequence(1234)
    before = root.n_children_spawned
    a = simulate([scenario(1), scenario(3)], seed=root, duration=1.0, record_interval=0.1)
    b = simulate([scenario(1), scenario(3)], seed=root, duration=1.0, record_interval=0.1)
    one = simulate(scenario(1), seed=root, duration=1.0, record_interval=0.1)
    assert root.n_children_spawned == before
    assert np.array_equal(a.signals, b.signals)
    assert np.array_equal(one.signals[0], a.signals[0])
    # and an int seed is the same as SeedSequence(int)
    c = simulate(scenario(1), seed=1234, duration=1.0, record_interval=0.1)
    assert np.array_equal(c.signals, one.signals)


def test_success_message_and_selection_by_label():
    r = simulate([scenario(1), scenario(4)], options=Options(derivative="exact"), duration=5.0,
                 seed=0, record_interval=0.1)
    assert r.status == ["ok", "diverged"]
    assert r.success.tolist() == [True, False]
    assert r.message[0] == "reached the horizon t = 5 s"
    assert r.message[1].startswith("diverged at t = ")
    four = r.select("Scenario 4")
    assert four.labels == ["Scenario 4"] and four.status == ["diverged"]
    assert np.array_equal(four.signals[0], r.signals[1], equal_nan=True)
    assert r.select(1, 0).labels == ["Scenario 4", "Scenario 1"]
    with pytest.raises(KeyError, match="no run is labelled"):
        r.select("Scenario 9")


def test_summary_only_result_refuses_to_frame_clearly():
    r = simulate(scenario(1), duration=0.5, record_interval=None)
    with pytest.raises(ValueError, match="kept only the summary"):
        r.to_frame()
    assert len(r.summary()) == 1


def test_signal_columns_come_from_one_list_of_names():
    from polarsmc.sim.layout import SIGNAL, SIGNALS

    r = simulate(scenario(3), duration=0.5, record_interval=0.1, disturbance=NO_DIST)
    assert r.names == SIGNALS == SIGNAL.names
    f = r.to_frame()
    np.testing.assert_array_equal(f["theta"].to_numpy(), r["theta"][0])
    np.testing.assert_array_equal(r.final_value("x"), r.final[:, SIGNALS.index("x")])
    assert r["rho"][0][-1] == pytest.approx(np.hypot(r["x"][0][-1], r["y"][0][-1]))


def test_summary_reports_peak_speeds_of_the_run(six):
    rows = six.summary_records()
    for i, row in enumerate(rows):
        assert row["peak_v"] == pytest.approx(np.nanmax(np.abs(six["v"][i])), rel=0.05)
        assert row["peak_omega"] >= np.nanmax(np.abs(six["omega"][i])) - 1e-12
    assert max(r["peak_v"] for r in rows) > 100.0          # the transients are violent


def test_a_start_beyond_the_divergence_bound_is_refused_not_called_diverged():
    """A robot started 2e6 m out was reported "diverged" at t = 0, having run nothing;
    simulate now refuses it, naming the quantity and the bound, and the same start under
    a bound beyond it is not refused (the foil)."""
    from dataclasses import replace

    from polarsmc import ParameterError, Posture

    case = scenario(1)
    with pytest.raises(ParameterError, match=r"robot rho = 2e\+06 .* divergence bound"):
        simulate(replace(case, robot=Posture(2e6, 0.0, 0.0)), duration=0.1)
    inside = simulate(replace(case, robot=Posture(2e6, 0.0, 0.0)), duration=0.01,
                      options=Options(diverge_bound=1e12))
    assert inside.summary()["t_end"].iloc[0] > 0.0         # it ran
    near = simulate(replace(case, robot=Posture(100.0, 0.0, 0.0)), duration=0.01)
    assert near.status == ["ok"]
