"""polarsmc.studies.robustness: the studies past the paper's conditions."""

from dataclasses import replace

import numpy as np
import pytest

from polarsmc import Disturbance, Options, scenario, scenarios, simulate
from polarsmc.studies.experiments import (determinant_along, initial_posture_study,
                                          random_postures, sweep)
from polarsmc.studies.robustness import (MEETS, TABLE_COLUMNS, controller_table,
                                         converged_grid, disturbance_classes,
                                         held_gaussian_rms, late_rms,
                                         negative_determinant_share)

NODIST = Disturbance(kind="none")


def test_late_rms_by_hand():
    res = simulate([scenario(1), scenario(3)], seed=0, duration=4.0,
                   record_interval=0.5)
    d = res["distance"][:, res.time >= 2.0]
    assert late_rms(res, 2.0) == pytest.approx(np.sqrt((d**2).mean(axis=1)))
    assert late_rms(res, 2.0, axis=None) == pytest.approx(np.sqrt((d**2).mean()))


def test_controller_table_has_a_block_per_disturbance_and_controller():
    ctl = {"b": Options(), "a": Options(dt=5e-4)}
    cases = [scenario(1, duration=3.0)]
    t = controller_table(ctl, {"x": NODIST}, cases, record_interval=0.1, after=1.0)
    assert list(t.columns) == TABLE_COLUMNS
    assert list(t.index.get_level_values("controller")) == ["a", "b"]   # sorted
    alone = simulate(cases, options=ctl["a"], disturbance=NODIST,
                     record_interval=0.1).summary()
    assert t.loc[("x", "a"), "iae"].iloc[0] == alone["iae"].iloc[0]


def test_disturbance_classes_flag_a_large_constant_push():
    cases = [scenario(1, duration=10.0)]
    t = disturbance_classes({"none": NODIST, "big": Disturbance(kind="constant",
                                                                bound=5.0)}, cases)
    assert t.loc[("none", "Scenario 1"), MEETS]
    assert not t.loc[("big", "Scenario 1"), MEETS]          # foil


def test_held_gaussian_grows_with_the_hold():
    held = held_gaussian_rms((1e-3, 1e-1), scenario(3, duration=6.0), runs=2, after=3.0)
    assert held.index.tolist() == [1.0, 100.0]
    assert held.iloc[1] > held.iloc[0]
    assert held.name == "RMS distance, last 3 s (m)"


def test_converged_grid_counts_sweep_verdicts():
    cases = [scenario(1, duration=8.0), scenario(3, duration=8.0)]
    ctl = {"polar": Options()}
    grid = converged_grid([1e-3, 5e-2], ctl, cases, key=lambda dt: dt * 1e3,
                          vary=lambda o, dt: replace(o, dt=dt))
    direct = sweep({1.0: dict(options=Options(dt=1e-3))}, cases=cases)
    assert grid.loc[1.0, "polar"] == direct.loc[1.0, "converged"]
    assert grid.index.tolist() == [1.0, 50.0] and grid["polar"].dtype.kind == "i"


def test_negative_determinant_share_repeats_runs_alone():
    cont = Options(system="continuous")
    study = initial_posture_study(scenario(1).reference, random_postures(3, seed=3),
                                  options=cont)
    share = negative_determinant_share(study, [1], window=0.5, failing=False,
                                       horizon=1.0)
    r = simulate(study["cases"][1], seed=[study["result"].seeds[1]], duration=1.0,
                 record_interval=1e-3, options=cont)
    assert share == np.mean(determinant_along(r)[r.time <= 0.5] < 0)
    assert 0.0 <= negative_determinant_share(study, [0, 2], window=0.5,
                                             failing=False, horizon=1.0) <= 1.0
