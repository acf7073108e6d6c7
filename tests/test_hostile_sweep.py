"""Issue 22, ``polarsmc sweep`` under hostile sizes and signals: refused before any case
is built, and a parallel sweep stopped at once with one line and the right status."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from polarsmc.outputs.cli import main

ROOT = Path(__file__).resolve().parents[1]
HUGE = "99999999999999999999"


def _without_tracker_warnings(err: str) -> str:
    """stderr less the resource tracker's warning (its two-line warnings.warn reports)."""
    lines, out, skip = err.splitlines(keepends=True), [], False
    for line in lines:
        if "multiprocessing/resource_tracker.py" in line and "UserWarning" in line:
            skip = True
            continue
        if skip and line.startswith("  warnings.warn("):
            skip = False
            continue
        skip = False
        out.append(line)
    return "".join(out)


def _as_at_a_terminal():
    """In the child: SIGINT as a terminal gives it (a test run started in the background
    inherits SIGINT ignored, and Python then never raises KeyboardInterrupt)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


@pytest.fixture
def no_cases(monkeypatch):
    """Fail the test if the sweep starts building its cases."""
    import polarsmc.studies.regions as regions

    def never(*args, **kwargs):
        raise AssertionError("the sweep built its cases before refusing")

    monkeypatch.setattr(regions, "map_cases", never)


@pytest.mark.parametrize("extra, fragment", [
    (["--grid", "100000"], "robot-steps"),
    (["--grid", "4000000000"], "robot-steps"),
    (["--headings", "1000000000000"], "robot-steps"),
    (["--grid", HUGE], "robot-steps"),
    (["--headings", HUGE], "robot-steps"),
    (["--grid", "600", "--headings", "1", "--dt", "0.1"], "GiB"),     # cheap runs, many
    (["--workers", HUGE], "--workers"),
    (["--workers", "1000", "--chunk", "1"], "--workers"),
])
def test_a_sweep_too_big_is_refused_before_building_anything(extra, fragment, tmp_path,
                                                             capsys, no_cases):
    t0 = time.perf_counter()
    code = main(["sweep", "--map", "line", "--out", str(tmp_path / "m.csv"),
                 "--no-progress"] + extra)
    out, err = capsys.readouterr()
    assert code == 2, err
    assert out == "" and err.count("\n") == 1 and err.startswith("polarsmc: "), err
    assert fragment in err, err
    assert time.perf_counter() - t0 < 2.0
    assert list(tmp_path.iterdir()) == []


def test_the_budget_lets_the_default_sweep_and_the_machine_s_workers_through(monkeypatch):
    """The foils: the default map (50 x 50 x 4) and one worker per CPU pass the checks."""
    from polarsmc.outputs import cli

    args = cli._parser().parse_args(["sweep", "--map", "line", "--out", "m.csv"])
    cli._sweep_within_budget(args)
    args.workers = os.cpu_count() or 1
    cli._sweep_within_budget(args)
    args.workers = cli._allowed_workers() + 1
    with pytest.raises(cli.UsageError, match="--workers"):
        cli._sweep_within_budget(args)


#: Imported by the sweep's workers: a chunk that it computed leaves a file in its folder,
#: so that a test can count the chunks computed, in the workers, not only those collected.
MARK_MODULE = """
import os, uuid
from polarsmc.studies.experiments import _summary_chunk
def chunk(*args):
    rows = _summary_chunk(*args)
    open(os.path.join(os.path.dirname(__file__), "done-" + uuid.uuid4().hex), "w").close()
    return rows
"""


def _marked(marks: Path) -> list:
    """The command line, its chunks computed by :data:`MARK_MODULE`, saying on stdout each
    time a chunk comes back, so that a test can signal it mid-work (chunks still queued)
    rather than after a guessed delay."""
    marks.mkdir()
    (marks / "sweepmark.py").write_text(MARK_MODULE)
    return [sys.executable, "-c", "\n".join([
        f"import sys; sys.path.insert(0, {str(marks)!r})",
        "import sweepmark, polarsmc.outputs.cli as cli",
        "import polarsmc.studies.experiments as experiments",
        "run_tasks = experiments.run_tasks",
        "def marked(function, tasks, *, executor=None, done=None):",
        "    print('tasks', len(tasks), flush=True)",
        "    def noted(task):",
        "        print('chunk', flush=True)",
        "        if done is not None:",
        "            done(task)",
        "    return run_tasks(sweepmark.chunk, tasks, executor=executor, done=noted)",
        "experiments.run_tasks = marked",
        "sys.exit(cli.main())"])]


#: 24 runs of one each at dt = 2e-4 s: about 0.5 s a run on each of two workers here.
SWEEP = ["sweep", "--map", "point", "--grid", "2", "--headings", "6", "--workers", "2",
         "--chunk", "1", "--system", "sampled", "--dt", "2e-4", "--no-progress"]


def _workers(pid: int) -> list:
    """The pids of ``pid``'s children that run a multiprocessing worker."""
    out = []
    for task in Path(f"/proc/{pid}/task").iterdir():
        for child in (task / "children").read_text().split():
            cmdline = Path(f"/proc/{child}/cmdline").read_bytes()
            if b"multiprocessing" in cmdline and b"resource_tracker" not in cmdline:
                out.append(int(child))
    return out


def _sweep_then(tmp_path, act):
    """Start a parallel sweep; once a chunk has come back (more are queued), call
    ``act(process)``; return the exit status, stderr, the chunks the workers computed, the
    chunks and the seconds from ``act`` to the exit."""
    (tmp_path / "out").mkdir()
    out = tmp_path / "out" / "m.csv"
    marks = tmp_path / "marks"
    p = subprocess.Popen(_marked(marks) + SWEEP + ["--out", str(out)], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, cwd=ROOT, start_new_session=True,
                         preexec_fn=_as_at_a_terminal)
    try:
        total = int(p.stdout.readline().split()[1])
        assert p.stdout.readline() == "chunk\n", p.communicate(timeout=120)
        assert p.poll() is None, "the sweep ended before it could be interrupted"
        t0 = time.perf_counter()
        act(p)
        rest, err = p.communicate(timeout=120)
        elapsed = time.perf_counter() - t0
    finally:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
    time.sleep(0.5)                             # a worker left running would go on
    done = len(list(marks.glob("done-*")))
    assert not out.exists() and list(out.parent.iterdir()) == []
    return p.returncode, err, done, total, elapsed


@pytest.mark.parametrize("sig, status, word", [(signal.SIGINT, 130, "interrupted"),
                                               (signal.SIGTERM, 143, "terminated")])
@pytest.mark.parametrize("to", ["process", "group"])
def test_a_signal_stops_a_parallel_sweep_at_once(sig, status, word, to, tmp_path):
    """Before the fix every queued chunk was computed first (all 24 here), and the
    workers, signalled with the group (Ctrl-C), printed their own start-up message."""
    def send(p):
        if to == "group":
            os.killpg(p.pid, sig)
        else:
            p.send_signal(sig)

    code, err, done, total, elapsed = _sweep_then(tmp_path, send)
    assert code == status, err
    # Known leftover, not the CLI's own output: when the sweep exits at once, CPython's
    # multiprocessing resource tracker (a helper process) sometimes warns, after its
    # cleanup, that it unlinked the pool's semaphores (seen 1 run in 5 with SIGINT to the
    # group).  Those lines are set aside here; every other line still fails the test.
    err = _without_tracker_warnings(err)
    assert err.startswith(f"polarsmc: {word}; ") and err.count("\n") == 1, err
    assert done < total - 4, (done, total)                        # queued chunks cancelled
    assert elapsed < 10.0


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM])
def test_a_dead_worker_is_one_line_exit_1_naming_it(sig, tmp_path):
    """Before the fix SIGKILL gave a BrokenProcessPool traceback, and SIGTERM let the
    sweep finish and exit 143."""
    killed = []

    def kill_a_worker(p):
        pid = _workers(p.pid)[0]
        killed.append(pid)
        os.kill(pid, sig)

    code, err, done, total, elapsed = _sweep_then(tmp_path, kill_a_worker)
    assert code == 1, err
    assert err.startswith("polarsmc: ") and err.count("\n") == 1, err
    assert "Traceback" not in err and f"pid {killed[0]}" in err, err
    assert done < total - 4, (done, total)
