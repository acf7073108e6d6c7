"""The command line and the API under hostile input and faults: every class of the
reliability review, each ending in a clear status and leaving no partial file."""

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from polarsmc import Limits, Options, ParameterError, scenario, simulate
from polarsmc.outputs.cli import main

ROOT = Path(__file__).resolve().parents[1]
CLI = [sys.executable, "-m", "polarsmc"]
CUSTOM = ["run", "--vr", "1", "--wr", "0", "--reference", "5,0,1"]


def _cli(args, capsys):
    code = main(args)
    out, err = capsys.readouterr()
    return code, out, err


def _one_line_error(code, out, err, status=2):
    assert code == status, (code, err)
    assert out == ""
    assert err.count("\n") == 1 and err.startswith("polarsmc: "), err
    assert "Traceback" not in err


BAD_NUMBERS = ["١", "1_0", "", " ", "nan", "-inf", "1e999", "0x10", "1,5", "1e", "--",
               "५", "1.2.3", "1e5e5", "½"]


@pytest.mark.parametrize("flag", ["--vr", "--wr", "--dt", "--duration", "--k0"])
@pytest.mark.parametrize("text", BAD_NUMBERS)
def test_numbers_are_ascii_decimals(flag, text, capsys):
    args = CUSTOM + ["--robot=3,1,0", flag, text]
    _one_line_error(*_cli(args, capsys))


@pytest.mark.parametrize("text", ["١,0,0", "1_0,0,0", "1,2", "1,2,3,4", "a,b,c", "nan,0,0"])
def test_postures_are_three_ascii_numbers(text, capsys):
    _one_line_error(*_cli(CUSTOM + ["--robot", text], capsys))


@pytest.mark.parametrize("seed", ["-1", "1.5", "١", "1_0", "x"])
def test_seed_is_a_plain_integer(seed, capsys):
    _one_line_error(*_cli(["run", "--scenario", "1", "--seed", seed], capsys))


def test_a_negative_first_number_is_a_value_not_a_flag(capsys):
    code, out, err = _cli(["run", "--vr", "1", "--wr", "0", "--reference", "-5,0,1",
                           "--robot", "3,1,0", "--duration", "1", "--json"], capsys)
    assert code == 2 and "rho must be >= 0" in err          # parsed, then validated
    code, out, err = _cli(["run", "--vr", "1", "--wr", "0", "--reference", "5,-0.5,1",
                           "--robot", "-3e-0,1,0"], capsys)
    assert code == 2 and "rho must be >= 0" in err
    code, out, err = _cli(["run", "--vr", "-1", "--wr", "-0.1", "--reference", "5,-0.5,1",
                           "--robot", "3,-1,-0.2", "--duration", "1", "--json"], capsys)
    assert code == 0 and json.loads(out)["status"] == "ok"


LIMITS = [["--dt", "1e-12"], ["--duration", "1e9"], ["--dt", "1e-300"], ["--dt", "2e-18"],
          ["--duration", "1e6", "--csv", "x.csv"], ["--duration", "1e300"]]


@pytest.mark.parametrize("extra", LIMITS, ids=lambda a: " ".join(a))
def test_too_big_is_refused_before_work_starts(extra, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    t0 = time.perf_counter()
    code, out, err = _cli(["run", "--scenario", "1"] + extra, capsys)
    _one_line_error(code, out, err)
    assert time.perf_counter() - t0 < 5.0
    assert "limit" in err or "beyond any simulation" in err
    assert list(tmp_path.iterdir()) == []                   # nothing created


def test_no_limits_lifts_the_bound(capsys):
    code, out, err = _cli(["run", "--scenario", "1", "--duration", "2", "--dt", "1e-6",
                           "--no-limits", "--json"], capsys)
    assert code == 0, err


def test_api_limits_and_memory():
    with pytest.raises(ParameterError, match="GiB"):
        simulate(scenario(1), record_interval=1e-3, duration=1e5)
    with pytest.raises(ParameterError, match="GiB"):
        simulate([scenario(1)] * 50_000)
    with pytest.raises(ParameterError, match="robot-steps"):
        simulate(scenario(1), options=Options(dt=1e-9))
    r = simulate(scenario(1), duration=0.01, options=Options(dt=1e-8),
                 limits=Limits(max_steps=None), record_interval=None)
    assert r.status == ["ok"]
    with pytest.raises(ParameterError, match="limits must be a Limits"):
        simulate(scenario(1), limits=(1, 2))


@pytest.mark.parametrize("extra", [["--duration", "0.005"], ["--dt", "0.02"],
                                   ["--dt", "0.003", "--duration", "0.009"]])
def test_csv_for_short_or_coarse_runs(extra, tmp_path, capsys):
    import pandas as pd

    csv = tmp_path / "x.csv"
    code, out, err = _cli(["run", "--scenario", "1", "--csv", str(csv)] + extra, capsys)
    assert code == 0, err
    frame = pd.read_csv(csv)
    assert len(frame) >= 1 and frame["t"].iloc[0] == 0.0


@pytest.mark.parametrize("target", ["/dev/full", "/nonexistent/dir/x.csv", "DIR"])
def test_unwritable_csv_is_one_line(target, tmp_path, capsys):
    target = str(tmp_path) if target == "DIR" else target
    _one_line_error(*_cli(["run", "--scenario", "1", "--duration", "1", "--csv", target],
                          capsys))


@pytest.mark.parametrize("out", ["", " ", "FILE", "FOREIGN", "."])
def test_reproduce_refuses_unsafe_outputs(out, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "notes.txt").write_text("mine")
    (tmp_path / "FILE").write_text("a file")
    (tmp_path / "FOREIGN").mkdir()
    (tmp_path / "FOREIGN" / "data.csv").write_text("mine too")
    before = sorted(p.name for p in tmp_path.rglob("*"))
    _one_line_error(*_cli(["reproduce", "--out", out], capsys))
    assert sorted(p.name for p in tmp_path.rglob("*")) == before


def test_non_finite_metrics_in_text_output(capsys, monkeypatch):
    """A robot 1e200 m away is refused before running (issue 22: beyond the divergence
    bound); let it through to see the text output of the non-finite metrics."""
    args = ["run", "--vr", "1", "--wr", "0", "--reference", "5,0,0", "--robot=1e200,0,0",
            "--duration", "1"]
    _one_line_error(*_cli(args, capsys))
    import polarsmc.outputs.cli as cli

    import polarsmc.sim.arguments as arguments

    monkeypatch.setattr(cli, "_within_bound", lambda cases, options: None)
    monkeypatch.setattr(arguments, "within_bound", lambda cases, options: None)
    code, out, err = _cli(args, capsys)
    assert code == 0, err
    assert "status=diverged" in out and "nan" in out


def _subprocess(args, **kw):
    env = dict(os.environ, PYTHONWARNINGS="ignore")
    return subprocess.run(CLI + args, capture_output=True, text=True, env=env, cwd=ROOT, **kw)


def test_version_and_help_from_python_m():
    r = _subprocess(["--version"])
    assert r.returncode == 0 and r.stdout.strip().startswith("polarsmc 0.")
    r = _subprocess(["--help"])
    assert r.returncode == 0 and "reproduce" in r.stdout


def test_full_stdout_and_closed_pipe():
    with open("/dev/full", "w") as full:
        r = subprocess.run(CLI + ["run", "--scenario", "1", "--duration", "1", "--json"],
                           stdout=full, stderr=subprocess.PIPE, text=True, cwd=ROOT)
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "Traceback" not in r.stderr
    p = subprocess.Popen(CLI + ["run", "--scenario", "all", "--duration", "1"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=ROOT)
    p.stdout.close()                                       # the reader goes away at once
    err = p.stderr.read().decode()
    p.stderr.close()
    assert p.wait() == 0 and "Traceback" not in err and "BrokenPipe" not in err


def _as_at_a_terminal():
    """In the child: SIGINT as a terminal gives it.  A test run started in the background
    (``make test &``) inherits SIGINT ignored, and Python then never raises
    KeyboardInterrupt: the test would measure how it was launched, not the CLI."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _catches(pid: int, sig) -> bool:
    """Whether process ``pid`` has a handler for ``sig`` (its ``SigCgt`` mask)."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("SigCgt:"):
            return bool(int(line.split()[1], 16) >> (sig - 1) & 1)
    return False


def _interrupt_while_starting(args, sig):
    """Signal the command line as soon as the package's start-up handler exists (the
    first thing ``import polarsmc`` does), while numba is still being imported."""
    p = subprocess.Popen(CLI + args, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True, cwd=ROOT, preexec_fn=_as_at_a_terminal)
    deadline = time.monotonic() + 60
    while p.poll() is None and not _catches(p.pid, signal.SIGTERM) \
            and time.monotonic() < deadline:
        time.sleep(0.001)
    assert p.poll() is None, "the command line ended before it could be signalled"
    p.send_signal(sig)
    out, err = p.communicate(timeout=120)
    return p.returncode, err


@pytest.mark.parametrize("sig, status, word", [(signal.SIGINT, 130, "interrupted"),
                                               (signal.SIGTERM, 143, "terminated")])
def test_a_signal_while_the_cli_starts_gives_its_status_and_one_line(sig, status, word):
    """While the process is still importing numba, before cli.main's handlers exist, the
    package answers for it (found under load by xdist).  The signal used to come 0.3 s
    in, which under load could be before Python had reached the package (exit -15)."""
    code, err = _interrupt_while_starting(["run", "--scenario", "1", "--duration", "1"],
                                          sig)
    assert code == status, err
    assert err.count("\n") == 1 and f"{word} while starting" in err, err
    assert "Traceback" not in err


#: The command line (a script named ``polarsmc``), with an import hook that does what
#: numpy's C import did in b27: Ctrl-C arrives while numba is being imported, and the
#: KeyboardInterrupt comes out of the import as an ImportError.
SWALLOWING = "\n".join([
    "import importlib.abc, os, signal, sys",
    "class Swallow(importlib.abc.MetaPathFinder):",
    "    def find_spec(self, name, path=None, target=None):",
    "        if name == 'numba' and 'polarsmc' in sys.modules:",
    "            try:",
    "                os.kill(os.getpid(), signal.SIGINT)",
    "                for _ in range(10 ** 6):",
    "                    pass",
    "            except KeyboardInterrupt:",
    "                raise ImportError('an extension turned the interrupt into this')",
    "        return None",
    "sys.meta_path.insert(0, Swallow())",
    "import polarsmc.outputs.cli as cli",
    "sys.exit(cli.main())"])


def test_ctrl_c_turned_into_another_error_by_an_import_still_gives_130(tmp_path):
    """Found in b27: SIGINT 44 ms into the start, inside numpy's C import of datetime,
    came out as an ImportError (a traceback, status 1).  The package's start-up handler
    now ends the process itself, so nothing is raised for an extension to convert."""
    script = tmp_path / "polarsmc"
    script.write_text(SWALLOWING)
    done = subprocess.run([sys.executable, str(script), "run", "--scenario", "1"],
                          capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert done.returncode == 130, done.stderr
    assert done.stderr == "polarsmc: interrupted while starting; nothing was written\n"


#: The command line, saying on stdout when it starts simulating, so that a test can signal
#: it mid-work rather than after a guessed delay.
MARKED = [sys.executable, "-c", "\n".join([
    "import sys, polarsmc.outputs.cli as cli",
    "module = sys.modules['polarsmc.sim.simulate']",
    "simulate = module.simulate",
    "def marked(*args, **kwargs):",
    "    print('simulating', flush=True)",
    "    return simulate(*args, **kwargs)",
    "module.simulate = marked",
    "sys.exit(cli.main())"])]


def _interrupt_during(args, sig, phase, where):
    """Run the command line and, once it is simulating, or writing (a temporary output
    has appeared in ``where``), signal it; the work must not have ended first."""
    p = subprocess.Popen(MARKED + args, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True, cwd=ROOT, preexec_fn=_as_at_a_terminal)
    assert p.stdout.readline() == "simulating\n", p.communicate(timeout=120)
    while phase == "writing" and not any(q.name.endswith(".tmp") for q in where.iterdir()):
        assert p.poll() is None, "the work ended before it could be interrupted"
        time.sleep(0.005)
    assert p.poll() is None, "the work ended before it could be interrupted"
    p.send_signal(sig)
    out, err = p.communicate(timeout=120)
    return p.returncode, err


SIGNALS = [(signal.SIGINT, 130, "interrupted"), (signal.SIGTERM, 143, "terminated")]


def _interrupted(code, err, status, word):
    assert code == status, err
    assert err.startswith(f"polarsmc: {word}; ") and err.count("\n") == 1, err


@pytest.mark.parametrize("sig, status, word", SIGNALS)
@pytest.mark.parametrize("phase", ["simulating", "writing"])
def test_interrupted_csv_leaves_the_old_file(sig, status, word, phase, tmp_path):
    """A 240 s horizon takes about 6 s here, most of it writing 70 MB of CSV; the signal
    comes once the simulation, or the writing, has started, and the old file survives."""
    csv = tmp_path / "x.csv"
    csv.write_text("t,x\n0,1\n")
    good = csv.read_bytes()
    code, err = _interrupt_during(["run", "--scenario", "all", "--duration", "240", "--csv",
                                   str(csv)], sig, phase, tmp_path)
    _interrupted(code, err, status, word)
    assert csv.read_bytes() == good
    assert [p.name for p in tmp_path.iterdir()] == ["x.csv"]        # no temporary left


@pytest.fixture(scope="module")
def reproduced(tmp_path_factory):
    """An output directory of ``polarsmc reproduce --seed 0``."""
    out = tmp_path_factory.mktemp("reproduced") / "out"
    first = _subprocess(["reproduce", "--out", str(out), "--seed", "0"])
    assert first.returncode == 0, first.stderr
    return out


@pytest.mark.parametrize("sig, status, word", SIGNALS)
@pytest.mark.parametrize("phase", ["simulating", "writing"])
def test_interrupted_reproduce_leaves_the_old_output(sig, status, word, phase, reproduced,
                                                     tmp_path):
    """The signal comes once the simulation, or the writing of figures and tables, has
    started: the previous output stays, whole, and no temporary directory is left."""
    out = tmp_path / "out"
    shutil.copytree(reproduced, out)
    manifest0 = (out / "manifest.json").read_text()
    code, err = _interrupt_during(["reproduce", "--out", str(out), "--seed", "5"], sig,
                                  phase, tmp_path)
    _interrupted(code, err, status, word)
    assert (out / "manifest.json").read_text() == manifest0
    manifest = json.loads(manifest0)
    from polarsmc.outputs.files import sha256

    names = sorted(p.name for p in out.iterdir())
    assert names == sorted(list(manifest["files"]) + ["manifest.json"])
    assert all(sha256(out / n) == h for n, h in manifest["files"].items())
    assert [p.name for p in tmp_path.iterdir()] == ["out"]          # no temporary left


@pytest.mark.parametrize("sig, status, word", SIGNALS)
def test_a_signal_swallowed_on_the_way_still_keeps_the_old_output(
        sig, status, word, reproduced, tmp_path, monkeypatch, capsys):
    """Library code can swallow the exception that a signal's handler raises (a
    fresh-clone run once saw SIGTERM during reproduce's writing end with status 0); the
    command line raises it again before the rename, so the old output stays.  Without
    that check the command finishes with status 0 and replaces it."""
    import polarsmc.outputs.plotting as plotting

    out = tmp_path / "out"
    shutil.copytree(reproduced, out)
    manifest0 = (out / "manifest.json").read_text()
    figure = plotting.scenario_figure

    def swallowing(*args, **kwargs):
        try:
            os.kill(os.getpid(), sig)
            time.sleep(2)                  # the handler runs (and raises) in here
        except BaseException:              # swallowed, as library code might
            pass
        return figure(*args, **kwargs)

    monkeypatch.setattr(plotting, "scenario_figure", swallowing)
    code = main(["reproduce", "--out", str(out), "--seed", "5"])
    _interrupted(code, capsys.readouterr().err, status, word)
    assert (out / "manifest.json").read_text() == manifest0
    assert [p.name for p in tmp_path.iterdir()] == ["out"]          # no temporary left


@pytest.mark.parametrize("sig, status, word", SIGNALS)
def test_a_signal_turned_into_another_error_still_gives_its_status(
        sig, status, word, monkeypatch, capsys):
    """As numpy's import did at start-up (b27), library code may turn the exception a
    signal's handler raises into another error; the command line reports the signal,
    in one line, not that error's traceback.  Without the check an ImportError escapes."""
    import polarsmc.sim.simulate as module

    def converting(*args, **kwargs):
        try:
            os.kill(os.getpid(), sig)
            time.sleep(2)                  # the handler runs (and raises) in here
        except BaseException:
            raise ImportError("an extension turned the signal into this") from None

    monkeypatch.setattr(module, "simulate", converting)
    code = main(["run", "--scenario", "1", "--duration", "1"])
    _interrupted(code, capsys.readouterr().err, status, word)


def test_api_cases_seed_and_block_hostile_values():
    for bad in (dict(seed=True), dict(seed=1.5), dict(seed="1"), dict(seed=[1, -1]),
                dict(block=0), dict(block=2.0), dict(block=True), dict(duration="1"),
                dict(duration=float("nan")), dict(record_interval=0.0),
                dict(record_interval=float("inf"))):
        with pytest.raises(ParameterError):
            simulate(scenario(1), **bad)
    with pytest.raises(ParameterError):
        simulate("Scenario 1")
    with pytest.raises(ParameterError):
        simulate([scenario(1), "x"])
    assert simulate(scenario(1), duration=0.1, block=np.int64(7),
                    record_interval=None).status == ["ok"]
