"""Command line: ``polarsmc run`` and ``polarsmc reproduce`` (also ``python -m polarsmc``).

A thin layer: it parses and explains, the package validates.  Bad input exits with status 2
and one line on stderr.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from .params import ParameterError

__all__ = ["main"]


class UsageError(Exception):
    """Bad command-line input; reported as one line, exit status 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, no usage block
        raise UsageError(message)


def _triple(text: str):
    parts = text.split(",")
    if len(parts) != 3:
        raise argparse.ArgumentTypeError(f"expected RHO,PHI,THETA, got {text!r}")
    try:
        vals = tuple(float(p) for p in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected three numbers RHO,PHI,THETA, got {text!r}")
    if not all(math.isfinite(v) for v in vals):
        raise argparse.ArgumentTypeError(f"RHO,PHI,THETA must be finite, got {text!r}")
    return vals


def _number(text: str):
    try:
        x = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}")
    if not math.isfinite(x):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return x


def _scenario_arg(text: str):
    if text == "all":
        return "all"
    if text in {"1", "2", "3", "4", "5", "6"}:
        return int(text)
    raise argparse.ArgumentTypeError(f"scenario must be 1-6 or 'all', got {text!r}")


def _seed(text: str):
    try:
        s = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"seed must be an integer >= 0, got {text!r}")
    if s < 0:
        raise argparse.ArgumentTypeError(f"seed must be an integer >= 0, got {text!r}")
    return s


def _parser() -> _Parser:
    p = _Parser(prog="polarsmc", description="Chwa (2004) sliding-mode tracking, reproduced.")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    run = sub.add_parser("run", help="simulate a scenario of Table II or a custom case")
    run.add_argument("--scenario", type=_scenario_arg, help="1-6 or 'all'")
    run.add_argument("--vr", type=_number, help="reference linear velocity v_r (m/s)")
    run.add_argument("--wr", type=_number, help="reference angular velocity omega_r (rad/s)")
    run.add_argument("--reference", type=_triple, help="reference posture RHO,PHI,THETA")
    run.add_argument("--robot", type=_triple, help="robot posture RHO,PHI,THETA")
    run.add_argument("--duration", type=_number, default=None, help="horizon in s (default 30)")
    run.add_argument("--dt", type=_number, default=1e-3, help="control period in s (1e-3)")
    run.add_argument("--seed", type=_seed, default=0, help="seed of the disturbance (0)")
    run.add_argument("--no-disturbance", action="store_true", help="f = 0")
    run.add_argument("--derivative", choices=("exact", "kinematic"), default="kinematic",
                     help="reading of d/dt|s_theta| in (20)/(33)")
    run.add_argument("--k0", type=_number, default=1.1, help="k0 > 1 (1.1)")
    run.add_argument("--csv", type=Path, help="write the time series to this CSV file")
    run.add_argument("--json", action="store_true", help="print one JSON object per run")
    rep = sub.add_parser("reproduce", help="the six scenarios as CSV, a summary and figures")
    rep.add_argument("--out", type=Path, required=True, help="output directory")
    rep.add_argument("--seed", type=_seed, default=0, help="seed of the disturbance (0)")
    return p


def _cases(args):
    from .reference import Posture, Reference
    from .scenarios import scenario, scenarios
    from .case import Case

    custom = [args.vr, args.wr, args.reference, args.robot]
    if args.scenario is not None:
        if any(x is not None for x in custom):
            raise UsageError("give either --scenario or --vr/--wr/--reference/--robot, not both")
        return scenarios() if args.scenario == "all" else [scenario(args.scenario)]
    if any(x is None for x in custom):
        raise UsageError("give --scenario N, or all of --vr, --wr, --reference and --robot")
    ref = Reference.constant(Posture(*args.reference), args.vr, args.wr)
    return [Case(reference=ref, robot=Posture(*args.robot), label="custom")]


def _record(row, number):
    keys = ("status", "position_error", "heading_error", "final_v", "final_omega",
            "mode_switches", "settling_time", "t_end")
    out = {"scenario": number}
    for k in keys:
        v = row[k]
        out[k] = None if isinstance(v, float) and not math.isfinite(v) else v
    return out


def _run(args) -> int:
    from .params import Disturbance, Gains, Options
    from .simulate import simulate

    cases = _cases(args)
    options = Options(dt=args.dt, derivative=args.derivative)
    dist = Disturbance(kind="none") if args.no_disturbance else Disturbance()
    duration = args.duration if args.duration is not None else cases[0].duration
    if args.csv is not None:
        _check_writable(args.csv)
    result = simulate(cases, gains=Gains(k0=args.k0), options=options, disturbance=dist,
                      seed=args.seed, duration=duration,
                      record_interval=0.01 if args.csv is not None and duration >= 0.01 else None)
    if args.csv is not None:
        result.to_frame().to_csv(args.csv, index=False)
    rows = result.summary_records()
    numbers = [getattr(c, "number", None) for c in cases]
    records = [_record(r, n) for r, n in zip(rows, numbers)]
    if args.json:
        payload = records if args.scenario == "all" else records[0]
        print(json.dumps(payload))
    else:
        for r in records:
            name = f"scenario {r['scenario']}" if r["scenario"] else "custom"
            print(f"{name}: status={r['status']} position_error={r['position_error']:.4g} m "
                  f"heading_error={r['heading_error']:.4g} rad final_v={r['final_v']:.4g} "
                  f"final_omega={r['final_omega']:.4g} mode_switches={r['mode_switches']}")
    return 0


def _check_writable(path: Path):
    try:
        with open(path, "a"):
            pass
    except OSError as exc:
        raise UsageError(f"cannot write {path}: {exc.strerror}") from None


def _reproduce(args) -> int:
    out = args.out
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UsageError(f"cannot create {out}: {exc.strerror}") from None
    _check_writable(out / "summary.csv")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .plotting import scenario_figure
    from .scenarios import scenarios
    from .simulate import simulate

    cases = scenarios()
    result = simulate(cases, seed=args.seed)
    frame = result.to_frame()
    for i, c in enumerate(cases):
        frame[frame["run"] == i].to_csv(out / f"scenario_{c.number}.csv", index=False)
        fig = scenario_figure(result, run=i)
        fig.savefig(out / f"scenario_{c.number}.png", dpi=120)
        plt.close(fig)
    result.summary().to_csv(out / "summary.csv", index=False)
    print(f"wrote 6 scenarios, summary.csv and 6 figures to {out}")
    return 0


def main(argv=None) -> int:
    """Entry point of the ``polarsmc`` console script."""
    try:
        args = _parser().parse_args(argv)
        return _run(args) if args.command == "run" else _reproduce(args)
    except (UsageError, ParameterError) as exc:
        print(f"polarsmc: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
