"""The ledger's verdict rules say exactly what their checks establish (issue 18 item 12):
a claim about every start holds only when every start converges, stalls are counted as
undetermined, no cause is appended that no check tested, and each sentence names its
tolerance and its runs.  Each rule is checked against a foil: the outcome that would
make its sentence wrong."""

import pandas as pd
import pytest

from polarsmc.studies import claims
from polarsmc.studies.claims import RULES, Checks


def decide(key, evidence, **outcomes):
    c = Checks(**{n: (f"statement {n}", outcomes[n]) for n in RULES[key].names})
    return RULES[key].decide(c, evidence)


def a_map(converged, failed, undetermined, runs=1000, near=0.0, far=0.0):
    return {"converged": converged, "failed": failed, "undetermined": undetermined,
            "runs": runs, "failed near the origin": near, "failed farther out": far}


def test_a_global_claim_needs_every_start():
    """95 % used to be enough for "holds": the foil is a map with 3 % failing."""
    assert claims.LINE_SHARE == claims.FAR_SHARE == 1.0
    almost = a_map(0.97, 0.03, 0, far=0.03)
    c = claims._region({"line": almost, "far-line": a_map(1.0, 0.0, 0)})
    assert not c.checks.line_map and not c.verdict.startswith("holds")
    assert "97.0% of its 1000 starts converge" in c.verdict
    every = claims._region({"line": a_map(1.0, 0.0, 0), "far-line": a_map(1.0, 0.0, 0)})
    assert every.checks.line_map and every.verdict.startswith("holds")
    assert claims._starts(1.0) == "every start converges"


def test_the_region_verdict_names_no_cause_and_counts_stalls_apart():
    ev = {**claims._map_evidence("line map", a_map(0.8, 0.15, 50)),
          **claims._map_evidence("far-line map", a_map(0.99, 0.0, 10))}
    for outcomes in [dict(line_map=False, near_origin=n, far_line=f)
                     for n in (False, True) for f in (False, True)]:
        v = decide("region", ev, **outcomes)
        assert "come from" not in v and "passage" not in v, v       # no cause
        assert "50 are undetermined" in v and "15.0% are shown not to" in v
    robot = decide("region", ev, line_map=False, near_origin=True, far_line=False)
    assert robot.startswith("holds with the exception read as the robot's")
    # the foil: failures far from the origin make it fail, and only the far line's own
    # check decides what is said of it
    far = decide("region", ev, line_map=False, near_origin=False, far_line=True)
    assert far.startswith("fails") and "every start converges" in far
    not_far = decide("region", ev, line_map=False, near_origin=False, far_line=False)
    assert "99.0% of its 1000 starts converge" in not_far and "10 are undetermined" in not_far


def test_the_near_origin_check_reads_failures_beyond_5_m():
    line = a_map(0.9, 0.1, 0, near=0.5, far=0.0)
    assert claims._region({"line": line, "far-line": a_map(1, 0, 0)}).checks.near_origin
    line["failed farther out"] = 0.01            # the foil: one failure farther out
    assert not claims._region({"line": line, "far-line": a_map(1, 0, 0)}).checks.near_origin


def test_theorem1_says_every_start_or_gives_the_map_s_counts():
    ev = claims._map_evidence("line map", a_map(0.9, 0.02, 80))
    kin = dict(sampled=True, continuous=True, exact=False)
    assert decide("theorem1", ev, line_map=True, **kin).endswith(
        "and from every start of the line map")
    v = decide("theorem1", ev, line_map=False, **kin)
    assert "90.0% of its 1000 starts converge" in v and "80 are undetermined" in v
    assert "most starts" not in v


def test_remark1_says_only_what_fails():
    ev = {"log-log slope of |u|": -1.02, "peak u1 spread": 7.3}
    v = decide("remark1", ev, scenario6=True, bounded=True, independent=False)
    assert "7.3-fold" in v and "grows" not in v             # was printed whatever held
    w = decide("remark1", ev, scenario6=True, bounded=False, independent=True)
    assert "slope -1.02" in w and "fold" not in w
    assert decide("remark1", ev, scenario6=True, bounded=True, independent=True) == "holds"
    assert decide("remark1", ev, scenario6=False, bounded=True, independent=True).startswith(
        "fails")


def test_remark3_s_convergence_is_the_tolerance_not_the_status(monkeypatch):
    monkeypatch.setattr(claims, "remark3_margin", lambda six: 1e-3)
    ok = pd.DataFrame({"status": ["ok"] * 6, "position_error": [0.01] * 6,
                       "heading_error": [0.001] * 6})
    c = claims._remark3(None, ok)
    assert c.checks.converge and c.verdict.startswith("holds in the six scenarios")
    # the foil: every run ends "ok" but one is 10 cm away
    far = ok.assign(position_error=[0.01] * 5 + [0.1])
    c = claims._remark3(None, far)
    assert not c.checks.converge and c.verdict.startswith("fails")
    assert any("end within 5 cm and 0.02 rad" in s for s in c.checks)


def test_the_disturbance_verdict_names_the_book_s_tolerance():
    v = decide("disturbances", {"constant": 3, "worst": 6, "sine": 5},
               bounded=True, accurate=False)
    assert "paper's accuracy" not in v and "book's tolerance (5 cm, 0.02 rad)" in v
    assert "constant 3 of 6" in v


def test_the_heading_verdict_counts_its_runs():
    v = decide("heading", {}, forward=True, saddle=True)
    assert v.startswith(f"holds in the {len(claims.SADDLE_STARTS) + 4} runs checked")
    assert "not shown for every start" in v
    assert decide("heading", {}, forward=True, saddle=False) == "fails"


@pytest.mark.parametrize("key", ["nsurface", "chattering"])
def test_a_verdict_on_one_scenario_names_it(key):
    names = RULES[key].names
    v = decide(key, {}, **{n: True for n in names})
    assert "Scenario 4" in v
    # the foil: a failing check gives no such sentence
    assert decide(key, {}, **{n: n != names[0] for n in names}) == "fails"


def _vmap(converged, diverged=0, stalled=0, singular=0):
    return {"converged": converged, "diverged": diverged, "stalled": stalled,
            "singular": singular}


def test_the_velocity_row_says_holds_only_for_what_its_maps_show():
    paper = {m: _vmap(0.9) for m in ("line", "far-line", "circle", "point")}
    every = {m: _vmap(1.0) for m in paper}
    c = claims._velocity(paper, every, True)
    assert c.verdict.startswith("holds: every start")
    slow = {**every, "line": _vmap(0.9995)}           # a few runs not settled
    c = claims._velocity(paper, slow, True)
    assert c.verdict.startswith("holds on the six scenarios") and "99.95%" in c.verdict
    assert "line map" in c.verdict and not c.checks.every_start
    # the foils: a map below the paper's law's share, a lost run, a missed scenario
    worse = {**every, "point": _vmap(0.8)}
    assert claims._velocity(paper, worse, True).verdict.startswith("fails")
    lost = {**slow, "circle": _vmap(0.999, diverged=1)}
    v = claims._velocity(paper, lost, True).verdict
    assert v.startswith("fails") and "diverges" in v
    assert claims._velocity(paper, every, False).verdict.startswith("fails")
