"""The studies the book shows, as package functions: each tested where it could be wrong."""

import numpy as np
import pandas as pd
import pytest

from polarsmc import Disturbance, Options, Switching, scenario, scenarios, simulate
from polarsmc.oracles import matrix_form
from polarsmc.studies.experiments import (AT_POINT, CONVERGED, determinant_along,
                                          follows_negative_speed, initial_posture_study,
                                          random_postures, remark3_margin, sweep, verdict)

NO_DIST = Disturbance(kind="none")


def test_random_postures_are_reproducible_and_in_range():
    a = random_postures(50, seed=3, rho_max=10.0)
    assert a == random_postures(50, seed=3, rho_max=10.0)
    assert a != random_postures(50, seed=4, rho_max=10.0)
    rho = np.array([p.rho for p in a])
    ang = np.array([[p.phi, p.theta] for p in a])
    assert rho.min() >= 0 and rho.max() <= 10.0 and rho.max() > 5.0
    assert ang.min() >= -np.pi and ang.max() < np.pi


def test_initial_posture_study_counts_what_it_says():
    postures = random_postures(12, seed=1, rho_max=30.0)
    study = initial_posture_study(scenario(1).reference, postures, seed=2, label="p")
    s = study["summary"]
    assert len(s) == 12 and s["label"].tolist()[:2] == ["p0", "p1"]
    assert study["converged"] == pytest.approx(CONVERGED.met(s).mean())
    assert study["failed"] == pytest.approx((s.status != "ok").mean())
    # the same runs one by one, from the study's own seeds
    i = 5
    one = simulate(study["cases"][i], seed=[study["result"].seeds[i]], record_interval=None)
    assert one.summary_records()[0]["position_error"] == s.loc[i, "position_error"]


def test_verdict_and_sweep_tell_a_failing_variant_from_a_good_one():
    table = sweep({"defaults": {}, "exact reading": dict(options=Options(derivative="exact")),
                   "literal (35)": dict(switching=Switching(brake=False), seed=3)},
                  tolerance=CONVERGED)
    assert table.loc["defaults", "all ok"] and table.loc["defaults", "converged"] == 6
    assert not table.loc["exact reading", "all ok"]
    assert table.loc["exact reading", "converged"] < 6
    assert table.loc["literal (35)", "max final |theta_e| (rad)"] > \
        table.loc["defaults", "max final |theta_e| (rad)"]
    fake = pd.DataFrame({"status": ["ok", "diverged"], "position_error": [0.01, 3.0],
                         "heading_error": [-0.5, 0.0], "settling_time": [2.0, np.nan]})
    v = verdict(fake, AT_POINT)
    assert v == {"all ok": False, "converged": 0, "max final distance (m)": 3.0,
                 "max final |theta_e| (rad)": 0.5, "max settling time (s)": 2.0}


def test_determinant_along_a_run_equals_the_matrix_form():
    r = simulate(scenario(1, duration=2.0), seed=0, record_interval=0.01)
    D = determinant_along(r)
    q_c = (r["rho"][0], r["phi"][0], r["theta"][0])
    e = (r["rho_e"][0], r["phi_e"][0], r["theta_e"][0])
    want = matrix_form.determinant(q_c, e, r["s_theta"][0], r.gains[0], r.options)
    np.testing.assert_allclose(D, want, atol=1e-12)
    assert np.ptp(D) > 0.5                  # D moves along the run: the check is not trivial


def test_remark3_margin_is_the_distance_to_a_right_angle():
    r = simulate(scenarios([1, 4]), seed=0, record_interval=0.01, duration=3.0)
    alpha = np.angle(np.exp(1j * (r["phi"] - r["theta"])))
    assert remark3_margin(r) == pytest.approx(np.min(np.abs(np.abs(alpha) - np.pi / 2)),
                                              abs=1e-12)


def test_follows_negative_speed_only_for_scenario_4():
    r = simulate(scenarios([1, 4]), seed=0, record_interval=0.01)
    assert follows_negative_speed(r, 1)["holds"]
    assert not follows_negative_speed(r, 0)["holds"]
