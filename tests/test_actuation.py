"""polarsmc.studies.actuation: sweeps of the closed loop under actuator bounds."""

import math

import numpy as np
import pandas as pd
import pytest

from polarsmc import Actuators, Case, Options, Posture, Reference, scenario, simulate
from polarsmc.studies.actuation import (bound_study, describe_share, edge_refinement,
                                        held_at_speed, initial_distance,
                                        posture_share, scale_edges, scale_sweep,
                                        scaled_bounds, settled)
from polarsmc.studies.experiments import random_postures


def test_settled_is_the_later_of_the_two_times():
    f = pd.DataFrame({"settling_time": [1.0, 3.0, np.nan],
                      "heading_settling_time": [2.0, 0.5, np.nan]})
    assert settled(f).iloc[:2].tolist() == [2.0, 3.0] and np.isnan(settled(f).iloc[2])


def test_initial_distance_is_euclidean():
    start = Posture(10.0, 0.0, 0.0)
    robot = Posture(10.0, math.pi / 2, 0.0)          # 10 m up the y-axis: 10 sqrt 2
    case = Case(Reference.constant(start, 1.0, 0.0), robot)
    assert initial_distance(case) == pytest.approx(10 * math.sqrt(2))


def test_scaled_bounds_are_one_family():
    assert scaled_bounds(2.0) == Actuators(speed=2.0, turn_rate=4.0, torque=10.0)


def test_scale_edges_on_a_known_table():
    scales = np.array([8.0, 4.0, 2.0, 1.0])
    conv = pd.DataFrame({"A": [True, True, False, False], "B": [True, True, True, False]},
                        index=scales)
    low, lost = scale_edges(conv, scales)
    assert low == {"A": 4.0, "B": 2.0} and lost == {"A": 2.0, "B": 1.0}


def test_sweep_edges_and_their_refinement_agree_in_the_same_system():
    scales = [200.0, 0.5]
    sweep = scale_sweep(Options(), scales)
    conv = sweep["converged"].unstack("label")
    assert conv.loc[200.0].all() and not conv.loc[0.5].any()   # generous vs tight
    assert (sweep.xs(0.5)["peak_torque"] <= 2.5 * (1 + 1e-12)).all()
    low, lost = scale_edges(conv, scales)
    assert set(low.values()) == {200.0} and set(lost.values()) == {0.5}
    again = edge_refinement(Options(), conv, low, lost)
    assert len(again) == 12
    assert (again.iloc[:, 0] == again.iloc[:, 1]).all()        # same system, same verdict


def test_bound_study_applies_each_bound():
    out = bound_study({"free": None, "torque": Actuators(torque=5.0)})
    free, tau = out["free"], out["torque"]
    assert free["converged"].all()
    assert (tau["peak_torque"] <= 5.0 * (1 + 1e-12)).all()
    assert free["peak_torque"].max() > 5.0                     # the bound binds
    assert (tau["settled"] >= tau["settling_time"]).all() or tau["settled"].isna().any()


def test_posture_share_seeds_repeat_a_run_alone():
    postures = random_postures(3, seed=1, rho_max=5.0)
    ref = scenario(1).reference
    f = posture_share(ref, postures, Actuators(speed=20.0), duration=5.0)
    assert f["converged"].dtype == bool and len(f) == 3
    alone = simulate(Case(ref, postures[2]), seed=[f.attrs["seeds"][2]],
                     options=Options(early_exit=2.0), record_interval=None,
                     actuators=Actuators(speed=20.0), duration=5.0).summary()
    assert alone["position_error"].iloc[0] == f["position_error"].iloc[2]
    assert (f["peak_v"] <= 20.0 * (1 + 1e-12)).all()


def test_held_at_speed_and_describe_share_on_a_known_table():
    f = pd.DataFrame({"converged": [True, False, False, False],
                      "final_v": [1.0, -1.0, 0.4, 1.0 - 1e-12],
                      "settling_time": [3.0, np.nan, np.nan, np.nan],
                      "heading_settling_time": [4.0, np.nan, np.nan, np.nan],
                      "peak_torque": [2.0, 5.0, 1.0, 3.0]})
    assert held_at_speed(f, 1.0).tolist() == [False, True, False, True]
    row = describe_share(f, 1.0)
    assert row == {"converged (share)": 0.25, "latest settled at (s)": 4.0,
                   "failed at the speed bound (count)": 2,
                   "failed, other (count)": 1, "peak wheel torque (N m)": 5.0}
