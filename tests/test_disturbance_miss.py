"""The mechanism of Scenario 2's miss under persistent disturbances: the braking heading
mode drifts at ``f1 / (q1 + p1 / w)`` until the exit threshold (polarsmc.studies.
disturbance_miss)."""

import math

import numpy as np
import pytest

from polarsmc import Gains, scenario
from polarsmc.base.enums import Mode
from polarsmc.studies.disturbance_miss import (EPISODE_COLUMNS, drift_speed,
                                               exit_sweep, heading_episodes)

EXITS = (0.1, 0.2)


@pytest.fixture(scope="module")
def sweep():
    """Scenario 2, continuous, two exit thresholds, long enough for one exit at 0.2 m."""
    return exit_sweep(EXITS, ["none", "constant", "sine", "worst"],
                      systems=["continuous"], duration=20.0)


def test_drift_speed_is_the_linear_braking_law_at_rest():
    g = Gains(q1=4.0, p1=2.0)
    v = drift_speed(0.3, gains=g, width=0.1)
    assert v == pytest.approx(0.3 / (4.0 + 20.0))
    # at that speed the braking law balances the disturbance: dv/dt = 0
    assert -g.q1 * v - g.p1 * (v / 0.1) + 0.3 == pytest.approx(0.0, abs=1e-15)


def test_the_heading_mode_drifts_at_the_predicted_speed(sweep):
    row = sweep.loc[("continuous", "constant", 0.2, "Scenario 2")]
    assert row["status"] == "ok"
    assert row["drift_speed"] == pytest.approx(drift_speed(0.5), rel=1e-3)
    # foil: without disturbance the robot stops in the heading mode
    still = sweep.loc[("continuous", "none", 0.2, "Scenario 2")]
    assert still["drift_speed"] < 1e-3 * drift_speed(0.5)


def test_the_peak_distance_is_set_by_the_exit_threshold(sweep):
    step = drift_speed(0.5) * 0.01 + 1e-4          # one record of drift, and slack
    for kind in ("constant", "worst"):
        peaks = [sweep.loc[("continuous", kind, e, "Scenario 2"), "peak_distance"]
                 for e in EXITS]
        for e, peak in zip(EXITS, peaks):
            assert abs(peak - e) < step, (kind, e, peak)
        episodes = sweep.loc[("continuous", kind, 0.1, "Scenario 2"), "episodes"]
        assert episodes >= 2                        # left and re-entered
    # foils: no disturbance and the zero-mean sine never reach the threshold, and
    # their runs do not depend on it
    for kind in ("none", "sine"):
        a, b = (sweep.loc[("continuous", kind, e, "Scenario 2")] for e in EXITS)
        assert a["peak_distance"] < EXITS[0] and a["episodes"] == 1
        assert a["final_distance"] == b["final_distance"]


def test_worst_case_reverses_the_drift_and_the_constant_does_not(sweep):
    const = sweep.loc[("continuous", "constant", 0.1, "Scenario 2")]
    worst = sweep.loc[("continuous", "worst", 0.1, "Scenario 2")]
    assert const["reversals"] == 0
    assert worst["reversals"] == worst["episodes"] - 1 >= 1


def test_a_moving_reference_never_enters_the_heading_mode():
    t = exit_sweep(EXITS, ["constant"], systems=["continuous"],
                   cases=[scenario(1)], duration=8.0)
    assert list(t.columns) == ["status", *EPISODE_COLUMNS]
    assert (t["episodes"] == 0).all() and t["peak_distance"].isna().all()
    assert t["final_distance"].nunique() == 1       # the threshold plays no part


class _Record:
    """A stand-in for a recorded SimResult of one run."""

    def __init__(self, time, mode, distance, v):
        self.time = np.asarray(time, float)
        self._sig = {"mode": np.asarray([mode], float),
                     "distance": np.asarray([distance], float),
                     "v": np.asarray([v], float)}
        self._final = {"distance": np.asarray([distance[-1]], float)}

    def __getitem__(self, name):
        return self._sig[name]

    def final_value(self, name):
        return self._final[name]

    def summary_records(self):
        return [{"time_heading_mode": 1.25}]


def test_heading_episodes_counts_stretches_and_skips_nan_samples():
    H, P, nan = float(Mode.HEADING), float(Mode.POSITION), math.nan
    mode = [P, H, nan, H, P, P, H, H]           # the NaN does not split a stretch
    dist = [1.0, 0.02, nan, 0.1, 0.3, 0.05, 0.02, 0.06]
    v = [1.0, 0.1, nan, 0.2, -0.5, -0.1, 0.1, -0.2]
    e = heading_episodes(_Record(np.arange(8.0), mode, dist, v))
    assert e["episodes"] == 2 and e["reversals"] == 1
    assert e["last_entry_time"] == 6.0 and e["last_entry_distance"] == 0.02
    assert e["peak_distance"] == 0.3 and e["final_distance"] == 0.06
    assert e["drift_speed"] == 0.2 and e["heading_time"] == 1.25
    finite = np.isfinite(dist[1:])
    t, d = np.arange(1.0, 8.0)[finite], np.asarray(dist[1:])[finite]
    assert e["mean_distance"] == pytest.approx(np.trapezoid(d, t) / 6.0)
    never = heading_episodes(_Record(np.arange(3.0), [P] * 3, [1.0, 0.5, 0.2],
                                     [0.0] * 3))
    assert never["episodes"] == 0 and math.isnan(never["last_entry_time"])
