"""`polarsmc run --scenario all --json` as a whole process beside a minimal numba
program running the same six closed loops (benchmarks/minimal_loop.py), side by side in
one run (`make bench`); figures printed and written to benchmarks/cli_floor.json.

Both read their compiled code from a warm cache (a first run of each writes it).  The
two commands alternate, ``REPEAT`` times each, so that a change in the machine's load
reaches both alike; the figures are the best and the median wall time of each, and its
CPU time (user + system).  The processes may write bytecode caches (a user's Python does;
``PYTHONDONTWRITEBYTECODE`` is dropped from their environment), else each would compile
the package's sources again.  Target (issue 21): polarsmc's best <= 1.3 x the minimal
program's best.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
OUT = HERE / "cli_floor.json"
REPEAT = 7
TARGET = 1.3


ENV = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}


def _timed(cmd) -> tuple[float, float]:
    before = os.times()
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, capture_output=True, env=ENV)
    wall = time.perf_counter() - t0
    after = os.times()
    return wall, (after.children_user - before.children_user
                  + after.children_system - before.children_system)


def main() -> int:
    commands = {"polarsmc": [sys.executable, "-m", "polarsmc", "run", "--scenario", "all",
                             "--json"],
                "minimal": [sys.executable, str(HERE / "minimal_loop.py")]}
    for cmd in commands.values():
        subprocess.run(cmd, check=True, capture_output=True, env=ENV)   # write the caches
    times = {name: [] for name in commands}
    for _ in range(REPEAT):
        for name, cmd in commands.items():
            times[name].append(_timed(cmd))
    figures = {}
    for name, pairs in times.items():
        wall, cpu = np.array(pairs).T
        figures[f"{name}_process_s"] = round(float(wall.min()), 3)
        figures[f"{name}_process_median_s"] = round(float(np.median(wall)), 3)
        figures[f"{name}_process_cpu_s"] = round(float(cpu.min()), 3)
    ratio = figures["polarsmc_process_s"] / figures["minimal_process_s"]
    figures["ratio"] = round(ratio, 3)
    figures["ratio_cpu"] = round(figures["polarsmc_process_cpu_s"]
                                 / figures["minimal_process_cpu_s"], 3)
    figures["target_ratio"] = TARGET
    for k, v in figures.items():
        print(f"{k:40s} {v}")
    figures["target_met"] = bool(ratio <= TARGET)
    OUT.write_text(json.dumps(figures, indent=2) + "\n")
    print(f"{'target_met':40s} {figures['target_met']}\nwritten to {OUT}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
