"""The six scenarios for several variants, as one table."""

import numpy as np

from polarsmc import Disturbance, Options, scenarios, simulate
from polarsmc.studies.experiments import CONVERGED, Tolerance
from polarsmc.studies.scenario_runs import disturbance_verdicts, six_scenarios


def test_six_scenarios_stacks_each_variants_summary_with_its_verdict():
    variants = {("1 kHz", "a"): Options(), ("continuous", "b"): Options(system="continuous")}
    t = six_scenarios(variants, names=("system", "tag"), numbers=[1, 2])
    assert t.index.names == ["system", "tag", "scenario"]
    assert list(t.index) == [("1 kHz", "a", 1), ("1 kHz", "a", 2),
                             ("continuous", "b", 1), ("continuous", "b", 2)]
    one = simulate(scenarios([1, 2]), options=Options(system="continuous"),
                   disturbance=Disturbance(kind="none"), record_interval=None).summary()
    got = t.loc[("continuous", "b")]
    assert np.array_equal(got["settling_time"].to_numpy(), one["settling_time"].to_numpy())
    assert list(got["converged"]) == list(CONVERGED.met(one)) == [True, True]
    # the verdict follows the tolerance: none converges within zero distance
    strict = six_scenarios({"x": Options()}, tolerance=Tolerance(0.0, 0.0), numbers=[1])
    assert not strict["converged"].any()


def test_disturbance_verdicts_show_the_fixed_point_losing_to_a_constant_force():
    t = disturbance_verdicts({"paper": Options(system="continuous")}, ["none", "constant"],
                             numbers=[1, 2])
    assert t.index.names == ["law", "disturbance"]
    assert list(t.columns) == ["Scenario 1", "Scenario 2"]
    assert list(t["Scenario 1"]) == ["ok (yes)", "ok (yes)"]
    assert list(t["Scenario 2"]) == ["ok (yes)", "ok (no)"]


def test_six_scenarios_can_be_indexed_by_label():
    t = six_scenarios({"x": Options()}, numbers=[2, 3], index="label")
    assert list(t.index) == [("x", "Scenario 2"), ("x", "Scenario 3")]
    assert list(t["scenario"]) == [2, 3]
