"""The continuous-time closed loop: the limit of the sampled one as its period goes to 0."""

import numpy as np
import pytest

from polarsmc import Case, Disturbance, Options, ParameterError, scenario, scenarios, simulate
from polarsmc.studies.experiments import CONVERGED, random_postures

NO_DIST = Disturbance(kind="none")
CONT = Options(system="continuous")


def test_continuous_needs_saturation():
    with pytest.raises(ParameterError, match="signum='sat'"):
        Options(system="continuous", signum="sign")
    with pytest.raises(ParameterError, match="system must be one of"):
        Options(system="hybrid")


def test_six_scenarios_agree_with_the_finely_sampled_system():
    c = simulate(scenarios(), options=CONT, disturbance=NO_DIST, record_interval=None)
    s = simulate(scenarios(), options=Options(dt=1e-4), disturbance=NO_DIST,
                 record_interval=None)
    for a, b in zip(c.summary_records(), s.summary_records()):
        assert a["status"] == b["status"] == "ok"
        # Scenario 2 ends where the supervisor switched to the heading mode, an event the
        # two systems see at different instants (0.1 ms apart, or a step of the solver)
        assert abs(a["position_error"] - b["position_error"]) < 1e-3, (a, b)
        assert abs(a["heading_error"] - b["heading_error"]) < 1e-4, (a, b)
        assert abs(a["settling_time"] - b["settling_time"]) < 0.02, (a, b)


@pytest.mark.parametrize("duration, interval", [(120.0, 0.01), (120.0, 0.02), (60.0, 0.01)])
def test_every_record_of_an_ok_run_is_finite(duration, interval):
    """A robot at rest takes steps of ``max_step``: with ``max_step`` the record interval,
    ``t + max_step`` falls a rounding short of the record instant, and the shortfalls
    must not add up until the record test misses (Scenario 2 recorded NaN over 25 s)."""
    r = simulate(scenarios(duration=duration), options=CONT, disturbance=NO_DIST,
                 record_interval=interval)
    assert r.status == ["ok"] * 6
    assert np.isfinite(r.signals).all(), [int((~np.isfinite(s).all(axis=1)).sum())
                                          for s in r.signals]


@pytest.fixture(scope="module")
def random_cases():
    ref = scenario(1).reference
    return [Case(ref, p, label=f"p{i}") for i, p in enumerate(random_postures(150, seed=5))]


def _verdicts(cases, options):
    r = simulate(cases, options=options, disturbance=NO_DIST, record_interval=None,
                 duration=10.0)
    return CONVERGED.met(r.summary()).to_numpy()


def test_random_postures_continuous_is_the_limit_of_sampled(random_cases):
    """Verdicts of the continuous system match the sampled one at 0.1 ms and no longer
    move when the tolerance is refined, while the 1 ms controller's differ: the sampled
    system converges from postures where the continuous law diverges."""
    cont = _verdicts(random_cases, CONT)
    finer = _verdicts(random_cases, Options(system="continuous", rtol=1e-8, atol=1e-11))
    fine = _verdicts(random_cases, Options(dt=1e-4))
    coarse = _verdicts(random_cases, Options(dt=1e-3))
    assert np.mean(cont == finer) >= 0.98
    assert np.mean(cont == fine) >= 0.97
    assert np.mean(coarse == cont) < np.mean(fine == cont)
    assert coarse.sum() > cont.sum()             # the digital controller looks better


def test_the_disturbance_does_not_depend_on_the_step():
    d = Disturbance(kind="clipped")
    a = simulate(scenario(3, duration=2.0), options=CONT, disturbance=d, seed=4,
                 record_interval=1e-3)
    b = simulate(scenario(3, duration=2.0), options=Options(system="continuous", rtol=1e-9),
                 disturbance=d, seed=4, record_interval=1e-3)
    s = simulate(scenario(3, duration=2.0), disturbance=d, seed=4, record_interval=1e-3)
    for name in ("f1", "f2"):
        np.testing.assert_array_equal(a[name], b[name])
        np.testing.assert_array_equal(a[name][0][:-1], s[name][0][:-1])
    assert a.status == b.status == ["ok"]
    assert abs(a.final_value("distance")[0] - b.final_value("distance")[0]) < 1e-3


def test_tolerance_refinement_converges():
    finals = []
    for rtol in (1e-4, 1e-6, 1e-8, 1e-10):
        r = simulate(scenario(3, duration=3.0), disturbance=NO_DIST, record_interval=None,
                     options=Options(system="continuous", rtol=rtol, atol=rtol * 1e-3))
        finals.append(r.final[0, :5])
    gaps = [np.abs(finals[i] - finals[-1]).max() for i in range(3)]
    assert gaps[0] > gaps[1] > gaps[2]
    assert gaps[2] < 1e-5


def test_continuous_batch_equals_one_by_one():
    cases = scenarios([1, 4, 6])
    batch = simulate(cases, options=CONT, seed=2, duration=3.0, record_interval=0.1)
    for i, c in enumerate(cases):
        one = simulate(c, options=CONT, seed=[batch.seeds[i]], duration=3.0,
                       record_interval=0.1)
        assert np.array_equal(one.signals[0], batch.signals[i], equal_nan=True)


def test_exact_reading_stops_in_continuous_time_too():
    r = simulate(scenarios([2, 4]), options=Options(system="continuous", derivative="exact"),
                 disturbance=NO_DIST, record_interval=None)
    assert [s != "ok" for s in r.status] == [True, True]


# -- simulate(settle=...): runs stopped once settled for good, verdicts unchanged --------

def _map_verdicts(name, settle, n=7, headings=4):
    from polarsmc.studies.regions import region_map

    table = region_map(name, n=n, headings=headings, options=CONT, settle=settle)
    return table["kind"].to_numpy(), table["t_end"].to_numpy(), table["solver_steps"].sum()


@pytest.mark.parametrize("name", ["line", "circle", "point"])
def test_settled_runs_stop_early_with_the_verdicts_of_runs_to_the_horizon(name):
    from polarsmc.outputs.cli import SETTLE
    from polarsmc.studies.regions import MAPS

    full, t_full, steps_full = _map_verdicts(name, None)
    early, t_early, steps_early = _map_verdicts(name, SETTLE)
    assert (early == full).all(), np.flatnonzero(early != full)
    stopped = t_early < MAPS[name].duration - 1e-9
    # the check has something to check: converged runs stopped early, and saved steps
    assert stopped[full == "converged"].any() and steps_early < steps_full
    assert (t_full[~stopped] == t_early[~stopped]).all()


def test_settle_needs_a_run_that_nothing_ahead_can_move():
    case = scenario(1)
    with pytest.raises(ParameterError, match="disturbance kind 'none'"):
        simulate(case, options=CONT, settle=0.5, duration=1.0)
    with pytest.raises(ParameterError, match="system='continuous'"):
        simulate(case, disturbance=NO_DIST, settle=0.5, duration=1.0)
    with pytest.raises(ParameterError, match="settle"):
        simulate(case, options=CONT, disturbance=NO_DIST, settle=0.0, duration=1.0)
    # Scenario 1 settles in about 3 s; a change of the reference's velocity at 8 s keeps
    # it running past 8 s, and a dwell longer than what is left to the horizon
    from polarsmc import Reference

    ref = case.reference
    turn = Reference(ref.start, times=(0.0, 8.0), v=(ref.v[0], ref.v[0]),
                     omega=(0.0, 1.0))
    r = simulate([case, Case(turn, case.robot), case], options=CONT, disturbance=NO_DIST,
                 record_interval=None, duration=10.0, settle=None)
    s = simulate([case, Case(turn, case.robot)], options=CONT, disturbance=NO_DIST,
                 record_interval=None, duration=10.0, settle=0.5)
    assert (r.t_end > 10.0 - 1e-9).all()
    assert s.t_end[0] < 5.0 and s.t_end[1] > 8.0      # not before the turn
    assert s.summary()["position_error"][0] <= CONVERGED.distance
    late = simulate(case, options=CONT, disturbance=NO_DIST, record_interval=None,
                    duration=10.0, settle=9.0)
    assert late.t_end[0] == r.t_end[0]


def test_a_reference_that_passes_the_origin_is_not_clear():
    from polarsmc.sim.continuous import reference_clear

    # a line 0.3 m from the origin, reached after 2 s at 5 m/s
    assert not reference_clear(-10.0, 0.3, 0.0, 5.0, 0.0, 3.0, 1.0)
    assert reference_clear(-10.0, 0.3, 0.0, 5.0, 0.0, 1.5, 1.0)
    assert reference_clear(-10.0, 0.3, 0.0, -5.0, 0.0, 3.0, 1.0)   # backwards: away
    assert reference_clear(-10.0, 3.0, 0.0, 5.0, 0.0, 30.0, 1.0)
    # a circle of radius 2 about (0, 2.5) passes 0.5 m from the origin; about (0, 5), 3 m
    assert not reference_clear(0.0, 0.5, 0.0, 2.0, 1.0, 10.0, 1.0)
    assert reference_clear(0.0, 3.0, 0.0, 2.0, 1.0, 10.0, 1.0)
    assert not reference_clear(0.5, 0.0, 0.0, 0.0, 0.0, 10.0, 1.0)    # still, too close


def test_reference_clear_documents_every_argument():
    import inspect

    from numpydoc.docscrape import NumpyDocString

    from polarsmc.sim.continuous import reference_clear

    doc = NumpyDocString(reference_clear.py_func.__doc__)
    named = {n.strip() for p in doc["Parameters"] for n in p.name.split(",")}
    assert named == set(inspect.signature(reference_clear.py_func).parameters)


def test_a_run_stopped_by_settle_says_so_in_its_message():
    from polarsmc import Options, simulate
    from polarsmc.model.scenarios import scenario
    from polarsmc.sim.params import Disturbance

    r = simulate(scenario(1), options=Options(system="continuous"),
                 disturbance=Disturbance(kind="none"), settle=0.5)
    assert r.status == ["ok"] and r.t_end[0] < r.duration      # it did stop early
    assert r.message[0].startswith("stopped at t = ") and "settle = 0.5 s" in r.message[0]


def test_a_crawl_of_200_calls_the_exact_maps_stalls_as_the_default_does():
    """Chapter 09's exact-reading maps call a stall after 200 steps of crawl, not the
    default 2,000: on a small circle map of that reading every run has the same status
    and every run that does not stall the same row, in fewer steps; a crawl of 1 (the
    foil) calls other runs stalled."""
    from dataclasses import replace

    from polarsmc.sim.params import CRAWL_STEPS
    from polarsmc.studies.regions import region_map

    exact = Options(system="continuous", derivative="exact")
    assert exact.crawl_steps == CRAWL_STEPS == 2000
    was, now, foil = (region_map("circle", n=6, headings=4,
                                 options=replace(exact, crawl_steps=c))
                      for c in (2000, 200, 1))
    stalled = now["status"] == "stalled"
    assert stalled.sum() > 10                       # there are stalls to call
    assert (now["status"] == was["status"]).all()
    assert now[~stalled].equals(was[~stalled])
    assert now["solver_steps"].sum() < 0.5 * was["solver_steps"].sum()
    assert (foil["status"] != now["status"]).sum() > 10


@pytest.mark.parametrize("bad", [0, 10**6 + 1, 2.5])
def test_crawl_steps_is_a_whole_number_in_range(bad):
    with pytest.raises(ParameterError, match="crawl_steps must be an integer"):
        Options(crawl_steps=bad)
