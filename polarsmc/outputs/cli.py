"""Command line: ``polarsmc run``, ``polarsmc sweep`` and ``polarsmc reproduce`` (also
``python -m polarsmc``).

A thin layer: it parses and explains, the package validates.  Bad input exits with status 2
and one line on stderr.
"""

from __future__ import annotations

import argparse
import contextlib
import gc
import json
import math
import multiprocessing.context
import os
import re
import signal
import sys
import threading
from pathlib import Path

from ..base.enums import System
from ..sim.params import (CONTROLLERS, DERIVATIVES, DISTURBANCE_KINDS, SETTLE, SYSTEMS,
                          Disturbance, Gains, Options, ParameterError, Repaired)

__all__ = ["main"]


class UsageError(Exception):
    """Bad command-line input; reported as one line, exit status 2."""


class Terminated(BaseException):
    """SIGTERM arrived; unwinds like KeyboardInterrupt so that temporary files go."""


class WorkerDied(Exception):
    """A worker process of ``sweep --workers`` died; reported as one line, exit status 1."""


#: The worker processes started by the current ``sweep --workers`` pool.
_WORKERS: list = []


class _QuietProcess(multiprocessing.context.SpawnProcess):
    """A spawned worker that ignores SIGINT from its first instruction: Ctrl-C reaches the
    whole process group, and only the command line must answer it (by cancelling the
    work).  SIGINT is ignored around the fork, which the new interpreter inherits, and
    blocked meanwhile so that one arriving then reaches this process afterwards."""

    def start(self):
        if threading.current_thread() is not threading.main_thread():
            super().start()
        else:
            signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
            try:
                previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
                try:
                    super().start()
                finally:
                    signal.signal(signal.SIGINT, previous)
            finally:
                signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})
        _WORKERS.append(self)


class _QuietSpawn(multiprocessing.context.SpawnContext):
    """The ``spawn`` start method, with :class:`_QuietProcess` workers."""

    Process = _QuietProcess


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, no usage block
        raise UsageError(message)


#: A number as a person types it: ASCII digits, no underscores, no "inf" or "nan".
_NUMBER = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?", re.ASCII)


def _float(text: str, what: str) -> float:
    if text.strip().lower().lstrip("+-") in ("nan", "inf", "infinity"):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text[:40]!r}")
    if not _NUMBER.fullmatch(text.strip()):
        raise argparse.ArgumentTypeError(f"expected {what}, got {text[:40]!r}")
    x = float(text)
    if not math.isfinite(x):             # 1e999
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text[:40]!r}")
    return x


def _triple(text: str):
    parts = text.split(",")
    if len(parts) != 3:
        raise argparse.ArgumentTypeError(f"expected RHO,PHI,THETA, got {text[:40]!r}")
    return tuple(_float(p, "three numbers RHO,PHI,THETA") for p in parts)


def _number(text: str):
    return _float(text, "a number")


def _width_or_none(text: str):
    return None if text.lower() == "none" else _number(text)


def _scenario_arg(text: str):
    if text == "all":
        return "all"
    if text in {"1", "2", "3", "4", "5", "6"}:
        return int(text)
    raise argparse.ArgumentTypeError(f"scenario must be 1-6 or 'all', got {text[:40]!r}")


def _seed(text: str):
    if not re.fullmatch(r"\d+", text, re.ASCII):
        raise argparse.ArgumentTypeError(f"seed must be an integer >= 0, got {text[:40]!r}")
    return int(text)


def _count(text: str):
    if not re.fullmatch(r"\d+", text, re.ASCII) or int(text) < 1:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 1, got {text[:40]!r}")
    return int(text)


def _join_negative_triples(argv):
    """``--vr -1e-3`` or ``--reference -5,0,1`` would read the value as a flag (argparse
    takes only ``-1`` or ``-.5`` for a negative number): join it to its option.  An empty
    argument is refused, not dropped."""
    out = list(argv)
    for i, a in enumerate(out):
        if a == "":
            raise UsageError(f"an empty argument (number {i + 1}) is not allowed: quote a "
                             "value or leave the argument out")
    joined, i = [], 0
    while i < len(out):
        a = out[i]
        if (a.startswith("--") and "=" not in a and i + 1 < len(out)
                and re.fullmatch(r"-[\d.][^ ]*", out[i + 1])):
            joined.append(f"{a}={out[i + 1]}")
            i += 2
        else:
            joined.append(a)
            i += 1
    return joined


class _Given(argparse._StoreAction):
    """Stores like ``store`` and notes that the flag was given (``args.given_``), so
    that a flag the chosen command would ignore is refused rather than dropped."""

    def __call__(self, parser, namespace, values, option_string=None):
        super().__call__(parser, namespace, values, option_string)
        setattr(namespace, "given_", getattr(namespace, "given_", frozenset()) | {self.dest})


def _given(args, dest: str) -> bool:
    return dest in getattr(args, "given_", frozenset())


def _refuse_conflicts(args) -> None:
    """Refuse flags that contradict each other, or that the chosen controller ignores."""
    if getattr(args, "no_disturbance", False) and _given(args, "disturbance"):
        raise UsageError("give --no-disturbance or --disturbance KIND, not both")
    if _given(args, "k0") and args.controller != "chwa":
        own = ("--repaired-k0" if args.controller == "repaired"
               else "its own gains (Options)")
        raise UsageError(f"--k0 is the gain of --controller chwa, not of --controller "
                         f"{args.controller}, which takes {own}")
    for dest in ("repaired_k0", "repaired_smooth_width"):
        if _given(args, dest) and args.controller != "repaired":
            flag = "--" + dest.replace("_", "-")
            raise UsageError(f"{flag} applies to --controller repaired, not to "
                             f"--controller {args.controller}")
    if getattr(args, "scheduler", None) is not None and _given(args, "workers"):
        raise UsageError("give --workers N (processes here) or --scheduler ADDRESS (a dask "
                         "cluster), not both")


#: The actuator options of ``run`` and ``sweep``: flag, Actuators field, help.
_ACTUATOR_FLAGS = (("--speed-limit", "speed", "bound on |v_c| (m/s); none by default"),
                   ("--turn-limit", "turn_rate", "bound on |omega_c| (rad/s)"),
                   ("--accel-limit", "wheel_acceleration",
                    "bound on each wheel's angular acceleration (rad/s^2)"),
                   ("--torque-limit", "torque", "bound on each wheel's torque (N m)"))


def _add_repaired_flags(parser) -> None:
    r = Repaired()
    parser.add_argument("--repaired-k0", type=_number, default=r.k0, action=_Given,
                        help=f"k0 of --controller repaired, < 1/sqrt(2) ({r.k0})")
    parser.add_argument("--repaired-smooth-width", type=_width_or_none, action=_Given,
                        default=r.smooth_width,
                        help="width of the smoothed |s_theta| of --controller repaired, or "
                             f"'none' for the surfaces' |s_theta| ({r.smooth_width})")


def _add_actuator_flags(parser) -> None:
    for flag, _, text in _ACTUATOR_FLAGS:
        parser.add_argument(flag, type=_number, default=None, help=text)


def _actuators(args):
    """The Actuators of the parsed flags (validated by the package: a bound must be > 0)."""
    from ..sim.params import Actuators

    bounds = {name: getattr(args, flag[2:].replace("-", "_"))
              for flag, name, _ in _ACTUATOR_FLAGS}
    try:
        return Actuators(**bounds)
    except ParameterError as exc:
        flag = next(f for f, name, _ in _ACTUATOR_FLAGS if str(exc).startswith(name))
        raise UsageError(f"{flag}: {exc}") from None


def _options(args) -> Options:
    """The :class:`Options` of ``run``'s or ``sweep``'s flags (``atol`` follows ``rtol``)."""
    try:
        return Options(dt=args.dt, derivative=args.derivative, system=args.system,
                       rtol=args.rtol, atol=args.rtol * 1e-3, controller=args.controller,
                       early_exit=getattr(args, "early_exit", None),
                       max_step=getattr(args, "max_step", Options().max_step),
                       repaired=Repaired(k0=args.repaired_k0,
                                         smooth_width=args.repaired_smooth_width))
    except ParameterError as exc:
        if str(exc).startswith(("rtol", "atol")):   # atol is rtol / 1000: the user's flag
            raise UsageError(f"--rtol {args.rtol!r}: {exc}") from None
        raise


def _parser() -> _Parser:
    o, g, d = Options(), Gains(), Disturbance()     # the flags' defaults are the dataclasses'
    p = _Parser(prog="polarsmc", description="Chwa (2004) sliding-mode tracking, reproduced.")
    p.add_argument("--version", action="version", version=f"polarsmc {_version()}")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    run = sub.add_parser("run", help="simulate a scenario of Table II or a custom case")
    run.add_argument("--scenario", type=_scenario_arg, help="1-6 or 'all'")
    run.add_argument("--vr", type=_number, help="reference linear velocity v_r (m/s)")
    run.add_argument("--wr", type=_number, help="reference angular velocity omega_r (rad/s)")
    run.add_argument("--reference", type=_triple, help="reference posture RHO,PHI,THETA")
    run.add_argument("--robot", type=_triple, help="robot posture RHO,PHI,THETA")
    run.add_argument("--duration", type=_number, default=None, help="horizon in s (default 30)")
    run.add_argument("--dt", type=_number, default=o.dt, help=f"control period in s ({o.dt:g})")
    run.add_argument("--seed", type=_seed, default=0, help="seed of the disturbance (0)")
    run.add_argument("--no-disturbance", action="store_true", help="f = 0")
    run.add_argument("--disturbance", choices=DISTURBANCE_KINDS, default=d.kind,
                     action=_Given,
                     help=f"kind of f (Section IV's gaussian); bounded kinds at {d.bound:g}")
    run.add_argument("--derivative", choices=DERIVATIVES, default=o.derivative,
                     help="reading of d/dt|s_theta| in (20)/(33)")
    run.add_argument("--k0", type=_number, default=g.k0, action=_Given,
                     help=f"k0 > 1 ({g.k0}) of --controller chwa")
    run.add_argument("--controller", choices=CONTROLLERS, default=o.controller,
                     help="the paper's (chwa, default), the repaired one (k0 < 1/sqrt 2, "
                          "exact reading) or a comparison controller; with "
                          "--scenario all, the scenarios it applies to (aicardi: 2)")
    _add_repaired_flags(run)
    run.add_argument("--system", choices=SYSTEMS, default=o.system,
                     help="the law sampled every dt (default), or evaluated at every "
                          "instant and integrated adaptively")
    run.add_argument("--rtol", type=_number, default=o.rtol,
                     help=f"relative tolerance of the continuous system ({o.rtol:g})")
    run.add_argument("--csv", type=Path, help="write the time series to this CSV file")
    run.add_argument("--json", action="store_true", help="print one JSON object per run")
    run.add_argument("--no-limits", action="store_true",
                     help="lift the bounds on steps and memory checked before running")
    _add_actuator_flags(run)
    sw = sub.add_parser("sweep", help="a region-of-attraction map: one summary row per run")
    sw.add_argument("--map", required=True, choices=("line", "far-line", "circle", "point"),
                    help="which reference (see polarsmc.studies.regions.MAPS)")
    sw.add_argument("--grid", type=_count, default=50, help="grid points per side (50)")
    sw.add_argument("--headings", type=_count, default=4, help="initial headings (4)")
    sw.add_argument("--system", choices=SYSTEMS, default=System.CONTINUOUS.label,
                    help="a map asks about the law itself: continuous by default")
    sw.add_argument("--derivative", choices=DERIVATIVES, default=o.derivative)
    sw.add_argument("--controller", choices=CONTROLLERS, default=o.controller,
                    help="the paper's (chwa, default), the repaired one or a comparison "
                         "controller (aicardi: the point map only)")
    _add_repaired_flags(sw)
    sw.add_argument("--dt", type=_number, default=o.dt, help="control period (s)")
    sw.add_argument("--rtol", type=_number, default=o.rtol,
                    help=f"continuous system ({o.rtol:g})")
    sw.add_argument("--max-step", type=_number, default=o.max_step,
                    help=f"continuous system: the largest step (s; {o.max_step:g}); a map "
                         "records nothing, so only this and the error control bound "
                         "its steps (the book's headline maps take 0.05)")
    sw.add_argument("--early-exit", type=_number, default=o.early_exit,
                    help="stop a run once its errors are within tolerance this long (s); "
                         "off by default")
    sw.add_argument("--settle", type=_width_or_none, default=None,
                    help="continuous system: stop a run once it is settled for good this "
                         "long (s), for the verdict alone (polarsmc.simulate's settle; "
                         f"{SETTLE:g} s leaves every verdict unchanged in "
                         "benchmarks/settle.py); off by default")
    sw.add_argument("--out", type=Path, required=True,
                    help="the table: .parquet (pyarrow) or .csv")
    sw.add_argument("--workers", type=_count, default=1, action=_Given,
                    help="processes on this machine (default: this process)")
    sw.add_argument("--scheduler", default=None,
                    help="address of a running dask scheduler, e.g. tcp://10.0.0.5:8786")
    sw.add_argument("--chunk", type=_count, default=1000, help="runs per task (1000)")
    sw.add_argument("--no-progress", action="store_true", help="no progress bar")
    _add_actuator_flags(sw)
    rep = sub.add_parser("reproduce", help="the six scenarios as CSV, a summary and figures")
    rep.add_argument("--out", type=Path, required=True, help="output directory")
    rep.add_argument("--seed", type=_seed, default=0, help="seed of the disturbance (0)")
    rep.add_argument("--animate", type=int, nargs="?", const=4, default=None,
                     choices=range(1, 7), metavar="N",
                     help="also write scenario N (default 4) as an animated GIF, "
                          "scenario_N.gif")
    return p


def _cases(args):
    from ..sim.registry import applies
    from ..model.reference import Posture, Reference
    from ..model.scenarios import scenario, scenarios
    from ..model.case import Case

    custom = [args.vr, args.wr, args.reference, args.robot]
    if args.scenario is not None:
        if any(x is not None for x in custom):
            raise UsageError("give either --scenario or --vr/--wr/--reference/--robot, not both")
        if args.scenario == "all":
            return [c for c in scenarios() if applies(args.controller, c)]
        return [scenario(args.scenario)]
    if any(x is None for x in custom):
        raise UsageError("give --scenario N, or all of --vr, --wr, --reference and --robot")
    ref = Reference.constant(Posture(*args.reference), args.vr, args.wr)
    return [Case(reference=ref, robot=Posture(*args.robot), label="custom")]


#: The flag that sets each quantity :func:`polarsmc.sim.arguments.within_bound` checks.
_BOUND_FLAGS = {"reference rho": "--reference", "robot rho": "--robot",
                "reference v_r": "--vr", "reference omega_r": "--wr"}


def _within_bound(cases, options) -> None:
    from ..sim.arguments import within_bound

    try:
        within_bound(cases, options)
    except ParameterError as exc:
        flag = next((f for q, f in _BOUND_FLAGS.items() if str(exc).startswith(q)), None)
        if flag is None or cases[0].label != "custom":
            raise
        raise UsageError(f"{flag}: {exc}") from None


def _record(row, number):
    keys = ("status", "position_error", "heading_error", "final_v", "final_omega",
            "mode_switches", "settling_time", "t_end")
    out = {"scenario": number}
    for k in keys:
        v = row[k]
        out[k] = None if isinstance(v, float) and not math.isfinite(v) else v
    return out


def _fmt(x) -> str:
    return "nan" if x is None else f"{x:.4g}"


#: Memory for the disturbance draws of one call into the compiled loop (bytes): ``run``
#: passes the whole horizon of a few runs in one call.
RUN_BLOCK_BYTES = 2 ** 24


def _block(options, runs: int) -> dict:
    """``simulate``'s ``block`` for ``run``: for the sampled loop as many control steps
    as ``RUN_BLOCK_BYTES`` of draws hold (at least ``simulate``'s default).  Each call
    into the loop ends with its threads meeting, and between calls they wait for Python
    (measured: the six scenarios' loop in 0.083 s of CPU in one call, 0.144 s in
    sixteen).  The sampled loop's results do not depend on the block (tests/test_cli.py);
    the continuous one's steps end at each block's end, so it keeps the default."""
    from ..sim.simulate import BLOCK

    if options.system != "sampled":
        return {}
    return {"block": max(BLOCK, RUN_BLOCK_BYTES // (16 * max(runs, 1)))}


def _record_interval(dt: float, duration: float) -> float:
    """10 ms, or the nearest whole number of control periods, within the horizon."""
    n_steps = max(1, round(duration / dt))
    return dt * max(1, min(round(0.01 / dt), n_steps))


def _name_fits(path: Path, directory: Path) -> None:
    """Refuse a name longer than ``directory``'s file system allows, counting the
    temporary name it is first written under."""
    from .files import temporary_name

    try:
        limit = os.pathconf(directory, "PC_NAME_MAX")
    except (OSError, ValueError):
        limit = 255
    room = limit - (len(os.fsencode(temporary_name(path).name)) - len(os.fsencode(path.name)))
    if len(os.fsencode(path.name)) > room:
        raise UsageError(f"cannot write {path}: the name is too long ({len(path.name)} "
                         f"characters; at most {room} here, allowing for the temporary "
                         "name it is written under first)")


def _probe(path: Path, make, remove, final: Path) -> None:
    """Create and remove ``path``'s temporary sibling, so that a place that cannot take
    it is refused before the work, naming the ``final`` output."""
    from .files import temporary_name

    tmp = temporary_name(path)
    try:
        make(tmp)
    except OSError as exc:
        raise UsageError(f"cannot write {final}: {exc.strerror or exc}") from None
    remove(tmp)


def _create(tmp: Path) -> None:
    os.close(os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600))


def _writable_dir(path: Path) -> None:
    """Refuse early, creating nothing, if ``path`` cannot be written as a new file or
    replace the one there (a read-only file is not replaced); the message names ``path``."""
    from .files import is_read_only

    if str(path).strip() == "":
        raise UsageError("an output file name must not be empty")
    final = Path(os.path.realpath(path)) if path.is_symlink() else path
    if final.exists() and not final.is_file() and not final.is_dir():
        return                       # a device or a pipe: written in place, not replaced
    parent = final.parent if str(final.parent) else Path(".")
    if not parent.exists():
        raise UsageError(f"cannot write {path}: no such directory {parent}")
    if not parent.is_dir():
        raise UsageError(f"cannot write {path}: {parent} is not a directory")
    if final.is_dir():
        raise UsageError(f"cannot write {path}: it is a directory")
    if is_read_only(final):
        raise UsageError(f"cannot write {path}: it is read-only; polarsmc does not replace "
                         "a read-only file (make it writable or choose another name)")
    _name_fits(final, parent)
    if not os.access(parent, os.W_OK | os.X_OK):
        raise UsageError(f"cannot write {path}: permission denied")
    _probe(final, _create, os.unlink, path)


def _writable_output_directory(out: Path) -> None:
    """Refuse early, creating nothing, if ``out`` cannot become ``reproduce``'s output
    directory: the message names ``out``."""
    from .files import foreign_reason, is_output_directory

    if str(out).strip() == "":
        raise UsageError("--out must name a directory, got ''")
    if out.exists() and not out.is_dir():
        raise UsageError(f"--out {out} exists and is not a directory")
    if out.is_dir() and any(out.iterdir()) and not is_output_directory(out):
        raise UsageError(f"--out {out} is a non-empty directory that is not an unchanged "
                         f"output of polarsmc reproduce ({foreign_reason(out)}; its "
                         "manifest.json must list exactly the files there); choose a new "
                         "directory")
    path = out.absolute()
    existing = next(p for p in (path, *path.parents) if p.exists())
    if not existing.is_dir():
        raise UsageError(f"cannot write {out}: {existing} is not a directory")
    # the first directory to create (its temporary sibling is made first), and where
    first = path if existing == path else next(p for p in (path, *path.parents)
                                               if p.parent == existing)
    _name_fits(path, first.parent)
    if not os.access(first.parent, os.W_OK | os.X_OK):
        raise UsageError(f"cannot write {out}: permission denied")
    _probe(first, os.mkdir, os.rmdir, out)


def _run(args) -> int:
    from ..sim.arguments import Limits
    from .files import atomic_file
    from ..sim.simulate import simulate

    _refuse_conflicts(args)
    cases = _cases(args)
    options = _options(args)
    _within_bound(cases, options)
    dist = Disturbance(kind="none" if args.no_disturbance else args.disturbance)
    duration = args.duration if args.duration is not None else cases[0].duration
    if args.csv is not None:
        _writable_dir(args.csv)
    actuators = _actuators(args)
    result = simulate(cases, gains=Gains(k0=args.k0), options=options, disturbance=dist,
                      seed=args.seed, duration=duration, actuators=actuators,
                      **_block(options, len(cases)),
                      limits=Limits(None, None) if args.no_limits else None,
                      record_interval=(_record_interval(args.dt, duration)
                                       if args.csv is not None else None))
    if args.csv is not None:
        with atomic_file(args.csv) as tmp:
            result.to_frame().to_csv(tmp, index=False)
    rows = result.summary_records()
    numbers = [getattr(c, "number", None) for c in cases]
    records = [_record(r, n) for r, n in zip(rows, numbers)]
    if args.json:
        payload = records if args.scenario == "all" else records[0]
        print(json.dumps(payload))
    else:
        for r in records:
            name = f"scenario {r['scenario']}" if r["scenario"] else "custom"
            print(f"{name}: status={r['status']} "
                  f"position_error={_fmt(r['position_error'])} m "
                  f"heading_error={_fmt(r['heading_error'])} rad "
                  f"final_v={_fmt(r['final_v'])} final_omega={_fmt(r['final_omega'])} "
                  f"mode_switches={r['mode_switches']}")
    sys.stdout.flush()
    return 0


def _reproduce(args) -> int:
    from .files import atomic_directory

    out = args.out
    _writable_output_directory(out)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .. import __version__
    from .plotting import scenario_figure
    from ..model.scenarios import scenarios
    from ..sim.simulate import simulate

    cases = scenarios()
    result = simulate(cases, seed=args.seed)
    frame = result.to_frame()
    summary = result.summary()
    summary.insert(0, "seed", args.seed)
    record = {"command": "polarsmc reproduce", "seed": args.seed, "version": __version__,
              "options": _describe(result.options), "switching": _describe(result.switching),
              "disturbance": _describe(result.disturbance)}
    summary["options"] = json.dumps(record["options"], sort_keys=True)
    with atomic_directory(out, record) as tmp:
        for i, c in enumerate(cases):
            frame[frame["run"] == i].to_csv(tmp / f"scenario_{c.number}.csv", index=False)
            fig = scenario_figure(result, run=i)
            fig.savefig(tmp / f"scenario_{c.number}.png", dpi=120)
            plt.close(fig)
        summary.to_csv(tmp / "summary.csv", index=False)
        if args.animate is not None:
            from .animation import write_gif

            run = [c.number for c in cases].index(args.animate)
            write_gif(result, tmp / f"scenario_{args.animate}.gif", run=run)
    gif = "" if args.animate is None else f", scenario_{args.animate}.gif"
    print(f"wrote 6 scenarios, summary.csv, 6 figures{gif} and manifest.json to {out}")
    sys.stdout.flush()
    return 0


def _executor(args):
    """A context manager giving the executor the sweep runs on (None: in-process)."""
    if args.scheduler is not None:
        try:
            from distributed import Client
        except ImportError:
            raise UsageError("--scheduler needs dask.distributed (pip install "
                             "'polarsmc[sweep]')") from None

        @contextlib.contextmanager
        def dask():
            failure = None
            try:
                client = Client(args.scheduler, timeout=10)
            except (OSError, TimeoutError, ValueError, TypeError, AssertionError) as exc:
                # unreachable, or an address it cannot parse (no port, unknown scheme) or
                # use (tls:// without a security configuration); distributed's loop
                # runner can also fail an internal assert when a client does not start
                # (seen once under load with foo://x:1)
                failure = str(exc)
            if failure is not None:
                # The half-built Client, freed with the traceback, is collected here.
                # Left to the garbage collector, its __del__ (close, then LoopRunner.stop)
                # can run inside the next Client's LoopRunner.start, which holds the lock
                # that every LoopRunner shares: a deadlock (a fresh-clone test run hung
                # in test_bad_scheduler_addresses_are_one_line, both workers idle).
                gc.collect()
                raise UsageError(f"cannot reach the dask scheduler {args.scheduler}: "
                                 f"{failure}")
            with client:
                yield client.get_executor()
        return dask()
    if args.workers > 1:
        return _process_pool(args.workers)
    return contextlib.nullcontext(None)


def _died(process) -> str:
    code = process.exitcode
    if code is not None and code < 0:
        try:
            return f"was killed by {signal.Signals(-code).name}"
        except ValueError:
            return f"was killed by signal {-code}"
    return f"exited with status {code}"


def _dead_workers(wait: float) -> list:
    """The workers that have ended with a non-zero status, waiting up to ``wait`` s for
    the first (the pool can report itself broken before the dead worker's status is
    known)."""
    import time

    deadline = time.monotonic() + wait
    while True:
        dead = [p for p in _WORKERS if p.exitcode not in (None, 0)]
        if dead or time.monotonic() >= deadline:
            return dead
        time.sleep(0.01)


@contextlib.contextmanager
def _process_pool(workers: int):
    """A spawn process pool whose workers ignore SIGINT; an exception here (SIGINT,
    SIGTERM, a bad result) cancels the queued chunks and stops the running ones at
    once, and a worker that dies is reported by its pid (:class:`WorkerDied`)."""
    from concurrent.futures import ProcessPoolExecutor
    from concurrent.futures.process import BrokenProcessPool

    _WORKERS.clear()
    pool = ProcessPoolExecutor(workers, mp_context=_QuietSpawn())
    try:
        yield pool
    except BaseException as exc:
        dead = _dead_workers(2.0 if isinstance(exc, BrokenProcessPool) else 0.0)
        pool.shutdown(wait=False, cancel_futures=True)
        for p in _WORKERS:
            if p.exitcode is None:
                p.terminate()
        for p in _WORKERS:
            p.join(timeout=10)
        if isinstance(exc, BrokenProcessPool) and dead:
            raise WorkerDied(f"worker process pid {dead[0].pid} {_died(dead[0])}; the sweep "
                             "stopped and nothing was written") from None
        raise
    else:
        pool.shutdown(wait=True)
    finally:
        _WORKERS.clear()


#: Most worker processes ``sweep --workers`` starts, whatever the machine (a process per
#: core is what numba's compiled loop can use; more only share the cores).
MAX_WORKERS = 61

#: Memory one run of a sweep holds while the map's cases and summary rows are built and
#: tabulated (bytes): its Case and grid row measured 8.5 kB (tracemalloc, map_cases), and
#: its summary row.
BYTES_PER_RUN = 12288


def _allowed_workers() -> int:
    """``--workers`` at most: the machine's CPUs (at least 2), and :data:`MAX_WORKERS`."""
    return min(max(os.cpu_count() or 1, 2), MAX_WORKERS)


def _sweep_within_budget(args) -> None:
    """Refuse, before any case is built, a sweep whose runs x control periods or memory
    break the default :class:`~polarsmc.sim.arguments.Limits`, or more workers than the
    machine has CPUs (:func:`_allowed_workers`)."""
    from ..sim.arguments import Limits, steps
    from ..studies.regions import MAPS

    allowed = _allowed_workers()
    if args.workers > allowed:
        raise UsageError(f"--workers {_short(args.workers)}: at most {allowed} here (the "
                         f"machine's {os.cpu_count()} CPUs, and never more than "
                         f"{MAX_WORKERS}); more processes only share the same cores")
    limits = Limits()
    runs = args.grid ** 2 * args.headings            # Python ints: no overflow
    n_steps = steps(MAPS[args.map].duration, args.dt, "the map's duration")
    what = (f"--grid {_short(args.grid)} and --headings {_short(args.headings)} make "
            f"{_short(runs)} runs")
    if runs * n_steps > limits.max_steps:
        raise UsageError(f"{what} of {n_steps} control periods each, "
                         f"{_short(runs * n_steps)} "
                         f"robot-steps, beyond the limit of {limits.max_steps:.3g} "
                         "(polarsmc.Limits); use a coarser grid or fewer headings")
    if runs * BYTES_PER_RUN > limits.max_bytes:
        raise UsageError(f"{what}, about {_short(runs * BYTES_PER_RUN // 2**30)} GiB to hold, "
                         f"beyond the limit of {limits.max_bytes / 2**30:.3g} GiB "
                         "(polarsmc.Limits); use a coarser grid or fewer headings")


def _short(n: int) -> str:
    """A whole number of any size, shortened for a message (no float: no overflow)."""
    text = str(n)
    return text if len(text) <= 12 else f"{text[0]}.{text[1:3]}e+{len(text) - 1}"


def _settle(args):
    """``--settle`` (the continuous system only)."""
    if args.settle is not None and args.system != "continuous":
        raise UsageError("--settle needs --system continuous")
    return args.settle


def _sweep(args) -> int:
    from .files import atomic_file
    from ..studies.regions import map_verdict, region_map

    _refuse_conflicts(args)
    suffix = args.out.suffix.lower()
    if suffix not in (".parquet", ".csv"):
        raise UsageError(f"--out must end in .parquet or .csv, got {args.out.name!r}")
    _sweep_within_budget(args)
    _writable_dir(args.out)
    options = _options(args)
    settle = _settle(args)
    actuators = _actuators(args)
    from ..sim.registry import applies
    from ..model.case import Case
    from ..studies.regions import MAPS

    spec = MAPS[args.map]
    if not applies(args.controller, Case(spec.reference, spec.reference.start)):
        raise UsageError(f"--controller {args.controller} stabilises a fixed posture; "
                         f"the reference of map {args.map!r} moves (use --map point)")
    total = args.grid ** 2 * args.headings
    bar = None
    if not args.no_progress and sys.stderr.isatty():
        from tqdm import tqdm

        bar = tqdm(total=total, unit="run", desc=f"map {args.map}")
    try:
        with _executor(args) as executor:
            table = region_map(args.map, n=args.grid, headings=args.headings,
                               options=options, executor=executor, chunk=args.chunk,
                               progress=None if bar is None else bar.update,
                               actuators=actuators, settle=settle)
    finally:
        if bar is not None:
            bar.close()
    with atomic_file(args.out) as tmp:
        if suffix == ".parquet":
            table.to_parquet(tmp, index=False)
        else:
            table.to_csv(tmp, index=False)
    verdict = {k: (None if isinstance(v, float) and not math.isfinite(v) else v)
               for k, v in map_verdict(table).items()}
    print(json.dumps(dict(map=args.map, system=args.system, derivative=args.derivative,
                          controller=args.controller, **verdict)))
    sys.stdout.flush()
    return 0


def _describe(obj) -> dict:
    from dataclasses import asdict

    return {k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(obj).items()}


def _version() -> str:
    try:
        from importlib.metadata import version

        return version("polarsmc")
    except Exception:  # noqa: BLE001 - not installed: the source tree's own
        return "unknown"


#: The signals that asked this command line to stop (cleared by :func:`main`).
_STOPPED: list = []


def _stopping(signum) -> BaseException:
    """What a stop signal raises: ``Terminated`` for SIGTERM, ``KeyboardInterrupt`` for
    SIGINT (as Python's own handler)."""
    return Terminated() if signum == signal.SIGTERM else KeyboardInterrupt()


def _on_stop(signum, frame):
    _STOPPED.append(signum)
    raise _stopping(signum)


def _still_wanted() -> None:
    """Before an output is renamed into place (:data:`files.BEFORE_COMMIT`): raise again
    what a signal raised, in case library code swallowed it on the way."""
    if _STOPPED:
        raise _stopping(_STOPPED[0])


def _error(message: str, status: int) -> int:
    try:
        print(f"polarsmc: {message}", file=sys.stderr)
    except OSError:
        pass
    return status


def main(argv=None) -> int:
    """Entry point of the ``polarsmc`` console script.

    Exit status: 0 done; 2 bad input or an output that cannot be written (one line on
    stderr); 1 a worker process of ``sweep --workers`` died (one line naming it); 130
    interrupted (SIGINT), 143 terminated (SIGTERM), leaving no partial file under a final
    name (a parallel sweep cancels its queued work and stops its workers at once).  A closed stdout (``polarsmc run ... | head``) ends quietly.
    """
    from . import files

    called = argv is not None          # from Python: put the handlers back afterwards
    argv = sys.argv[1:] if argv is None else argv
    _STOPPED.clear()
    try:
        previous = signal.signal(signal.SIGTERM, _on_stop)
        previous_int = signal.signal(signal.SIGINT, _on_stop)
    except ValueError:                 # not the main thread: leave the signals alone
        previous = previous_int = None
    files.BEFORE_COMMIT.append(_still_wanted)
    try:
        try:
            args = _parser().parse_args(_join_negative_triples(argv))
            if sys.stdout is None:      # started with stdout closed (>&-)
                raise UsageError("standard output is closed (>&-); nothing could be "
                                 "reported: give it a file or /dev/null")
            command = {"run": _run, "sweep": _sweep, "reproduce": _reproduce}[args.command]
            from ..studies.store import disabled
            with disabled():            # the CLI computes what it is asked, every time
                return command(args)
        except Exception:
            if _STOPPED:                # library code turned the signal's exception into
                raise _stopping(_STOPPED[0]) from None      # another (an ImportError)
            raise
    except (UsageError, ParameterError) as exc:
        return _error(f"error: {exc}", 2)
    except WorkerDied as exc:
        return _error(f"error: {exc}", 1)
    except BrokenPipeError:
        devnull = os.open(os.devnull, os.O_WRONLY)       # the reader has gone: stop quietly
        os.dup2(devnull, sys.stdout.fileno())
        return 0
    except OSError as exc:
        where = f" {exc.filename}" if exc.filename else ""
        return _error(f"error: cannot write{where}: {exc.strerror or exc}", 2)
    except KeyboardInterrupt:
        status = _error("interrupted; no partial output was left", 130)
        if not called:                  # the process is the command line: end it so
            from .. import _end_process

            _end_process(status)        # (CPython could otherwise end it by SIGINT)
        return status
    except Terminated:
        return _error("terminated; no partial output was left", 143)
    finally:
        files.BEFORE_COMMIT.remove(_still_wanted)
        if called:
            if previous is not None:
                signal.signal(signal.SIGTERM, previous)
            if previous_int is not None:
                signal.signal(signal.SIGINT, previous_int)
        else:                           # the work is done: a late signal changes nothing
            signal.signal(signal.SIGINT, signal.SIG_IGN)
            signal.signal(signal.SIGTERM, signal.SIG_IGN)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
