"""polarsmc.studies.comparison: the comparison controllers beside the paper's."""

from dataclasses import replace

import numpy as np
import pytest

from polarsmc import Disturbance, Options, scenarios, simulate
from polarsmc.studies.comparison import (COLUMNS, KANAYAMA_CASES, comparison_rows,
                                         comparison_table, designed_for,
                                         early_variation, verdicts)

NODIST = Disturbance(kind="none")
SHORT = Options(system="continuous")


def test_kanayama_cases_are_the_forward_references():
    forward = {c.number for c in scenarios()
               if min(np.min(c.reference.v), 0.0) == 0.0 and np.max(c.reference.v) > 0}
    assert KANAYAMA_CASES == forward
    assert [c.number for c in scenarios()
            if designed_for(Options(controller="aicardi"), c)] == [2]
    assert all(designed_for(Options(), c) for c in scenarios())


def test_table_marks_what_a_law_is_not_designed_for(monkeypatch):
    import polarsmc.studies.comparison as comparison

    short = [c for c in scenarios()]
    monkeypatch.setattr(comparison, "scenarios",
                        lambda: [replace(c, duration=2.0) for c in short])
    laws = {"polar": SHORT, "aicardi": replace(SHORT, controller="aicardi")}
    t = comparison_table(laws, {"f = 0": dict(disturbance=NODIST)}, after=1.0)
    assert len(t) == 12 and list(t.columns) == list(COLUMNS.values())
    na = t["status"] == "not applicable"
    assert na.sum() == 5 and not na.loc[("f = 0", 2, "aicardi")]
    assert t.loc[na, "final distance (m)"].isna().all()
    rows = comparison_rows(laws["polar"], disturbance=NODIST, after=1.0)
    assert rows["scenario"].tolist() == [1, 2, 3, 4, 5, 6]
    assert t.loc[("f = 0", 4, "polar"), "IAE (m s)"] == rows["iae"].iloc[3]
    v = verdicts(laws)
    assert v["polar"] == rows["converged"].tolist() and len(v["aicardi"]) == 1


def test_early_variation_by_hand():
    res = simulate(scenarios()[0], duration=2.0, record_interval=0.1)
    v = res["v"][0][res.time <= 1.0]
    assert early_variation(res, 1.0)[0] == pytest.approx(np.abs(np.diff(v)).sum())
