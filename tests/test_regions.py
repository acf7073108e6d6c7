"""Region-of-attraction maps and sweeps that any executor can run."""

import multiprocessing
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

import numpy as np
import pandas as pd
import pytest

from polarsmc import Options, scenario, simulate
from polarsmc.studies.experiments import parallel_summary, random_postures
from polarsmc.studies.regions import MAPS, map_cases, map_verdict, region_map

from polarsmc import Case


def test_map_grid_is_centred_on_the_reference_start():
    spec, cases, grid = map_cases("line", n=5, headings=4)
    assert len(cases) == len(grid) == 100
    xr, yr, _ = spec.reference.start.cartesian()
    assert grid["x0"].mean() == pytest.approx(xr) and grid["y0"].mean() == pytest.approx(yr)
    assert grid["x0"].max() - grid["x0"].min() == pytest.approx(2 * spec.half_width)
    # half a step off the reference's heading (pi / 4 for the line)
    assert sorted(grid["theta0"].unique()) == pytest.approx(
        [0, np.pi / 2, np.pi, 1.5 * np.pi])
    t_e = sorted(np.mod(grid["theta0"].unique() - spec.reference.start.theta, 2 * np.pi))
    assert t_e == pytest.approx([np.pi / 4, 3 * np.pi / 4, 5 * np.pi / 4, 7 * np.pi / 4])
    x, y, th = cases[7].robot.cartesian()
    assert (x, y, th) == pytest.approx(tuple(grid.iloc[7]))


def test_map_cells_run_heading_then_x_then_y_with_each_posture_exact():
    """The grid made in one array call equals the posture-by-posture loop, cell by cell
    and bit for bit (a foil: the loop with x and y swapped differs)."""
    from polarsmc.model.kinematics import cartesian_to_polar
    from polarsmc.studies.regions import map_headings

    spec, cases, grid = map_cases("circle", n=4, headings=2)
    xr, yr, _ = spec.reference.start.cartesian()
    side = np.linspace(-spec.half_width, spec.half_width, 4)

    def loop(swap=False):
        out = []
        for th in map_headings(2, spec.reference.start.theta):
            for a in side:
                for b in side:
                    dx, dy = (b, a) if swap else (a, b)
                    out.append((xr + dx, yr + dy, th))
        return out

    assert list(grid.itertuples(index=False, name=None)) == loop()
    assert list(grid.itertuples(index=False, name=None)) != loop(swap=True)
    for (x0, y0, th), case in zip(loop(), cases):
        rho, phi, _ = cartesian_to_polar(x0, y0, th)
        assert (case.robot.rho, case.robot.phi, case.robot.theta) == (rho, phi, th)
    assert [c.label for c in cases] == [f"circle-{j}" for j in range(len(cases))]


@pytest.fixture(scope="module")
def cases():
    ref = scenario(1).reference
    return [Case(ref, p, duration=4.0) for p in random_postures(40, seed=9)]


def test_parallel_summary_is_bit_identical_whatever_runs_it(cases):
    kw = dict(options=Options(system="continuous"), seed=3)
    whole = pd.DataFrame(simulate(cases, record_interval=None, seed=3,
                                  options=kw["options"]).summary_records())
    here = parallel_summary(cases, chunk=7, **kw)
    with ThreadPoolExecutor(2) as ex:
        threads = parallel_summary(cases, chunk=11, executor=ex, **kw)
    # numba's worker threads make fork unsafe: a process pool must spawn its workers
    with ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("spawn")) as ex:
        procs = parallel_summary(cases, chunk=9, executor=ex, **kw)
    for other in (here, threads, procs):
        pd.testing.assert_frame_equal(other.drop(columns="label"),
                                      whole.drop(columns="label"), check_exact=True)


def test_progress_counts_every_run(cases):
    seen = []
    parallel_summary(cases, chunk=15, progress=seen.append)
    assert seen == [15, 15, 10]


def test_no_start_of_any_map_sits_on_the_wrapped_law_s_discontinuity():
    """theta_e(0) = pi is where the wrapped law jumps; the unshifted grid (headings
    k 2 pi / 4) put a quarter of the point map's starts there: the foil."""
    from polarsmc.model.kinematics import wrap_angle
    from polarsmc.studies.regions import map_headings

    for name, spec in MAPS.items():
        for h in (4, 8):
            t = region_map(name, n=1, headings=h) if h == 4 else map_cases(name, 1, h)[2]
            theta0 = t["theta0"].to_numpy()
            t_e = wrap_angle(theta0 - spec.reference.start.theta)
            assert (np.abs(np.abs(t_e) - np.pi) > 0.1).all(), (name, h)
            if h == 4:
                assert np.allclose(t["theta_e0"], t_e)   # as the map records it
    old = np.arange(4) * (np.pi / 2) - MAPS["point"].reference.start.theta
    assert np.isclose(np.abs(wrap_angle(old)), np.pi).sum() == 1
    # nor half a step off 0: that grid would put the line map's starts there
    off = map_headings(4) - MAPS["line"].reference.start.theta
    assert np.isclose(np.abs(wrap_angle(off)), np.pi).sum() == 1


def test_a_spec_can_fix_the_square_apart_from_the_reference():
    from dataclasses import replace

    spec = replace(MAPS["line"], name="moved", centre=(10.0, -5.0))
    _, cases, grid = map_cases(spec, n=3, headings=1)
    assert grid["x0"].mean() == pytest.approx(10.0) and grid["y0"].mean() == pytest.approx(-5.0)
    assert all(c.reference == MAPS["line"].reference for c in cases)
    assert cases[0].label == "moved-0"


def test_the_verdict_counts_stalls_as_undetermined_not_as_failures():
    t = pd.DataFrame({"kind": ["converged", "stalled", "stalled", "diverged", "not settled"],
                      "rho0": [1.0, 1.0, 9.0, 9.0, 9.0], "D0": [1.0, -1.0, 1.0, 1.0, 1.0]})
    v = map_verdict(t)
    assert v["undetermined"] == v["stalled"] == 2
    assert v["failed"] == pytest.approx(2 / 5) and v["converged"] == pytest.approx(1 / 5)
    assert v["converged at most"] == pytest.approx(3 / 5)
    # a stall near the origin is not a failure there; the two far failures are
    assert v["failed near the origin"] == 0.0 and v["failed farther out"] == pytest.approx(2 / 3)
    # the foil: the same table with the stalls diverged counts them
    w = map_verdict(t.replace("stalled", "diverged"))
    assert w["undetermined"] == 0 and w["failed"] == pytest.approx(4 / 5)


def test_headline_map_sets_the_system_and_controller_over_other_options(monkeypatch):
    import polarsmc.studies.regions as R

    seen = {}
    monkeypatch.setattr(R, "region_map", lambda name, **kw: seen.update(kw, name=name))
    R.headline_map("line", "repaired", "sampled", options=Options(derivative="exact"))
    assert seen["options"] == Options(controller="repaired", derivative="exact")
    assert (seen["n"], seen["headings"], seen["name"]) == (50, 8, "line")
    assert "settle" not in seen                        # the sampled system runs it all
    seen.clear()
    R.headline_map("line", "chwa")
    assert seen["options"] == Options(system="continuous", max_step=R.HEADLINE_MAX_STEP)
    assert seen["settle"] == R.HEADLINE_SETTLE
    seen.clear()
    R.headline_map("line", "chwa", settle=None)        # to the horizon, if asked
    assert seen["settle"] is None


def test_the_headline_settle_is_the_sweeps():
    from polarsmc.outputs.cli import SETTLE
    from polarsmc.studies.regions import HEADLINE_SETTLE

    assert HEADLINE_SETTLE == SETTLE


def test_a_headline_map_keeps_every_verdict_of_runs_to_the_horizon():
    """The two speed-ups of the headline maps (steps up to HEADLINE_MAX_STEP, early exit
    of settled runs) against the default steps and the full horizon, on a small grid of
    each reference where runs converge and fail; also the foil: the early exit stopped
    runs (else it saved nothing and the check proves nothing)."""
    import polarsmc.studies.regions as R

    for name in ("line", "circle", "point"):
        fast = region_map(name, n=6, headings=4, settle=R.HEADLINE_SETTLE,
                          options=Options(system="continuous",
                                          max_step=R.HEADLINE_MAX_STEP))
        full = region_map(name, n=6, headings=4, options=Options(system="continuous"))
        assert (fast["kind"] == full["kind"]).all(), name
        assert (fast["t_end"] < full["t_end"]).any(), name


def test_region_map_kinds_and_verdict():
    t = region_map("point", n=4, headings=2, options=Options(system="continuous"))
    assert len(t) == 32
    assert set(t["kind"]) <= {"converged", "diverged", "singular", "stalled", "not settled"}
    v = map_verdict(t)
    assert v["runs"] == 32
    assert v["converged"] == pytest.approx((t["kind"] == "converged").mean())
    counted = sum(v[k] for k in ("diverged", "singular", "stalled", "not settled"))
    assert counted == (t["kind"] != "converged").sum()
    # D0 is the determinant at t = 0: bounded by 1 +- k0 sqrt(2)
    assert t["D0"].abs().max() <= 1 + 1.1 * np.sqrt(2) + 1e-12


def test_map_failure_kinds_are_told_apart():
    """A failed run keeps its own status as its kind; a finished run outside the
    tolerance is 'not settled', not lumped with the others."""
    from polarsmc.studies.experiments import CONVERGED

    t = region_map("point", n=3, headings=2, options=Options(derivative="exact"))
    failed = t["status"] != "ok"
    assert failed.any()
    assert (t.loc[failed, "kind"] == t.loc[failed, "status"]).all()
    ok = ~failed
    met = CONVERGED.met(t)
    assert (t.loc[ok & met, "kind"] == "converged").all()
    assert (t.loc[ok & ~met, "kind"] == "not settled").all()


def test_cli_sweep_writes_the_map_it_prints(tmp_path, capsys):
    import json

    from polarsmc.outputs.cli import main

    out = tmp_path / "m.parquet"
    code = main(["sweep", "--map", "point", "--grid", "3", "--headings", "2", "--out",
                 str(out), "--no-progress"])
    printed, err = capsys.readouterr()
    assert code == 0, err
    verdict = json.loads(printed)
    table = pd.read_parquet(out)
    api = region_map("point", n=3, headings=2, options=Options(system="continuous"))
    assert len(table) == verdict["runs"] == 18
    np.testing.assert_array_equal(table["position_error"], api["position_error"])
    assert verdict["converged"] == pytest.approx((api["kind"] == "converged").mean())
    csv = tmp_path / "m.csv"
    assert main(["sweep", "--map", "point", "--grid", "2", "--headings", "1", "--out",
                 str(csv), "--system", "sampled", "--workers", "2"]) == 0
    assert len(pd.read_csv(csv)) == 4
    capsys.readouterr()
    assert main(["sweep", "--map", "point", "--out", str(tmp_path / "m.txt")]) == 2
    assert main(["sweep", "--map", "moon", "--out", str(csv)]) == 2
    assert main(["sweep", "--map", "line", "--grid", "0", "--out", str(csv)]) == 2


def test_a_local_dask_cluster_gives_the_same_table(cases):
    import warnings

    distributed = pytest.importorskip("distributed")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1,
                                           processes=True, dashboard_address=None,
                                           host="127.0.0.1")
        with cluster, distributed.Client(cluster) as client:
            kw = dict(options=Options(system="continuous"), seed=3)
            on_dask = parallel_summary(cases, chunk=8, executor=client.get_executor(), **kw)
    here = parallel_summary(cases, chunk=40, **kw)
    pd.testing.assert_frame_equal(on_dask, here, check_exact=True)


def test_cli_reports_an_unreachable_scheduler(tmp_path, capsys):
    from polarsmc.outputs.cli import main

    code = main(["sweep", "--map", "point", "--grid", "2", "--out", str(tmp_path / "m.csv"),
                 "--scheduler", "tcp://127.0.0.1:9"])
    out, err = capsys.readouterr()
    assert code == 2 and "cannot reach the dask scheduler" in err and out == ""
