"""Issue 22, input a hostile user tries: nonsense that used to run as "ok", conflicting
flags, negative numbers, empty arguments, bad scheduler addresses, an empty selection,
a forked process pool."""

import json

import numpy as np
import pytest

from polarsmc import Case, Options, ParameterError, Posture, Reference, scenario, simulate
from polarsmc.outputs.cli import main

CUSTOM = ["run", "--vr", "1", "--wr", "0", "--reference", "5,0,1", "--robot", "3,1,0",
          "--duration", "0.1"]


def _cli(args, capsys):
    code = main(args)
    out, err = capsys.readouterr()
    return code, out, err


def _refused(args, capsys, *fragments):
    code, out, err = _cli(args, capsys)
    assert code == 2, (code, out, err)
    assert out == ""
    assert err.count("\n") == 1 and err.startswith("polarsmc: "), err
    for f in fragments:
        assert f in err, err
    return err


@pytest.mark.parametrize("rtol", ["0.5", "5", "1e300", "1e-322", "1e-14"])
def test_rtol_outside_its_meaningful_range_is_refused_naming_the_flag(rtol, capsys):
    """0.5, 5, 1e300 switched error control off (status ok); 1e-322 said 'atol'."""
    assert f"--rtol {float(rtol)!r}:" in _refused(["run", "--scenario", "1", "--rtol", rtol],
                                                  capsys)
    err = _refused(["run", "--scenario", "1", "--system", "continuous", "--rtol", rtol,
                    "--duration", "0.1"], capsys, "--rtol", "1e-13", "0.01")
    assert "atol" not in err


def test_rtol_bounds_in_the_api():
    assert Options(rtol=1e-13, atol=1e-16).rtol == 1e-13
    assert Options(rtol=1e-2).rtol == 1e-2                           # the bounds themselves
    for bad in (0.5, 1.1e-2, 9e-14):
        with pytest.raises(ParameterError, match=r"rtol must be .*1e-13.*0\.01"):
            Options(rtol=bad)


@pytest.mark.parametrize("args, fragment", [
    (["run", "--scenario", "1", "--no-disturbance", "--disturbance", "sine"],
     "--no-disturbance"),
    (["run", "--scenario", "1", "--controller", "repaired", "--k0", "5"], "--k0"),
    (["run", "--scenario", "2", "--controller", "kanayama", "--k0", "5"], "--k0"),
    (["run", "--scenario", "1", "--repaired-k0", "0.5"], "--repaired-k0"),
    (["sweep", "--map", "point", "--grid", "2", "--headings", "1", "--out", "m.csv",
      "--scheduler", "tcp://127.0.0.1:9", "--workers", "2"], "--scheduler"),
])
def test_conflicting_flags_are_refused(args, fragment, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    _refused(args, capsys, fragment, "not")
    assert list(tmp_path.iterdir()) == []


def test_the_flags_that_agree_still_run(capsys):
    code, out, err = _cli(["run", "--scenario", "1", "--duration", "0.1", "--controller",
                           "repaired", "--repaired-k0", "0.5", "--json"], capsys)
    assert code == 0, err
    code, out, err = _cli(["run", "--scenario", "1", "--duration", "0.1", "--k0", "1.5",
                           "--disturbance", "sine", "--json"], capsys)
    assert code == 0, err


def test_negative_numbers_with_exponents_are_values(capsys):
    """``--vr -1e-3`` failed as 'expected one argument' while ``--vr=-1e-3`` worked."""
    spaced = _cli(CUSTOM[:2] + ["-1e-3"] + CUSTOM[3:] + ["--json"], capsys)
    joined = _cli(CUSTOM[:1] + ["--vr=-1e-3"] + CUSTOM[3:] + ["--json"], capsys)
    assert spaced[0] == 0, spaced
    assert spaced == joined
    _refused(["run", "--scenario", "1", "--dt", "-1e-3"], capsys, "dt must be > 0")


@pytest.mark.parametrize("where", [0, 2, -1])
def test_empty_arguments_are_refused_not_dropped(where, capsys):
    args = ["run", "--scenario", "1", "--duration", "0.1"]
    args.insert(where if where >= 0 else len(args), "")
    _refused(args, capsys, "empty argument")


@pytest.mark.parametrize("flag, value", [("--reference", "1e8,0,0"), ("--robot", "1e8,0,0"),
                                         ("--vr", "1e7")])
def test_a_start_beyond_the_divergence_bound_is_refused_before_running(flag, value, capsys,
                                                                      monkeypatch):
    """It ran and reported 'diverged at t = 0'."""
    import polarsmc.sim.simulate as module

    def never(*args, **kwargs):
        raise AssertionError("simulated a case beyond the divergence bound")

    monkeypatch.setattr(module, "simulate", never)
    args = list(CUSTOM)
    args[args.index(flag) + 1] = value
    _refused(args, capsys, flag, "diverge")


def test_a_start_within_the_bound_still_runs(capsys):
    args = list(CUSTOM)
    args[args.index("--reference") + 1] = "9e5,0,0"                 # the foil: inside
    args[args.index("--robot") + 1] = "9e5,0.001,0"
    code, out, err = _cli(args + ["--json"], capsys)
    assert code == 0, err


@pytest.mark.parametrize("velocity", [{1: 0, 2: 0}, {0.0, 1.0}, "00", b"00"])
def test_case_velocity_is_a_sequence_of_two_numbers(velocity):
    """A dict's keys were taken as the velocity."""
    ref = Reference.constant(Posture(1, 0, 0), v=1, omega=0)
    with pytest.raises(ParameterError, match="velocity"):
        Case(ref, Posture(2, 0, 0), velocity=velocity)
    assert Case(ref, Posture(2, 0, 0), velocity=[1, 2]).velocity == (1.0, 2.0)
    assert Case(ref, Posture(2, 0, 0), velocity=np.array([1.0, 2.0])).velocity == (1.0, 2.0)


@pytest.mark.parametrize("address", ["garbage", "tcp://127.0.0.1", "foo://x:1",
                                     "tls://127.0.0.1:1"])
def test_bad_scheduler_addresses_are_one_line(address, tmp_path, capsys):
    pytest.importorskip("distributed")
    _refused(["sweep", "--map", "point", "--grid", "2", "--headings", "1", "--out",
              str(tmp_path / "m.csv"), "--scheduler", address, "--no-progress"], capsys,
             "dask scheduler", address)
    assert list(tmp_path.iterdir()) == []


def test_a_refused_scheduler_leaves_no_half_built_client(tmp_path, capsys):
    """distributed's LoopRunners share one lock, and a half-built Client that the
    garbage collector freed later, inside the next Client's start, deadlocked a test
    run; the CLI collects it before it reports the address."""
    pytest.importorskip("distributed")
    import gc

    from distributed import Client

    gc.collect()
    enabled = gc.isenabled()
    gc.disable()                      # only the CLI's own collection may free it
    try:
        _refused(["sweep", "--map", "point", "--grid", "2", "--headings", "1", "--out",
                  str(tmp_path / "m.csv"), "--scheduler", "garbage", "--no-progress"],
                 capsys, "dask scheduler", "garbage")
        left = [o for o in gc.get_objects() if isinstance(o, Client)]
    finally:
        if enabled:
            gc.enable()
    assert left == [], left


def test_an_empty_selection_gives_an_empty_frame_with_the_columns():
    r = simulate(scenario(1), duration=0.02)
    full = r.to_frame()
    empty = r.select().to_frame()
    assert len(empty) == 0 and list(empty.columns) == list(full.columns)
    assert (empty.dtypes == full.dtypes).all()
    assert r.select(0).to_frame().equals(full)                      # the foil: one run


def test_a_forked_process_pool_is_refused_before_any_work():
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    from polarsmc.studies.experiments import parallel_summary

    with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("fork")) as pool:
        with pytest.raises(ParameterError, match="fork.*spawn.*forkserver"):
            parallel_summary([scenario(1)], executor=pool, duration=0.01)
        assert not pool._processes                                  # nothing started


def test_a_spawned_pool_is_accepted():
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    from polarsmc.studies.experiments import parallel_summary

    with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn")) as pool:
        frame = parallel_summary([scenario(1)], executor=pool, duration=0.01)
    assert frame["status"].tolist() == ["ok"]
