"""Speed figures of polarsmc on this machine (`make bench`).

Prints each figure and writes them to benchmarks/results.json.  Targets (issue #2):
six scenarios (30 s, dt = 1 ms) in <= 0.1 s warm; `polarsmc run --scenario all --json`
in <= 1.5 s as a whole process once compiled code is cached; a batch of 1000 runs of
Scenario 1 at >= 5e6 robot-steps per second.
"""

from __future__ import annotations

import json
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from polarsmc import scenario, scenarios, simulate

OUT = Path(__file__).resolve().parent / "results.json"


def best_of(fn, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times), float(np.median(times))


def main() -> int:
    simulate(scenarios(), duration=0.1)                       # compile / load the cache
    six_rec, six_rec_med = best_of(lambda: simulate(scenarios(), record_interval=0.01), 7)
    six_sum, _ = best_of(lambda: simulate(scenarios(), record_interval=None), 7)

    cmd = [sys.executable, "-m", "polarsmc", "run", "--scenario", "all", "--json"]
    exe = Path(sys.executable).with_name("polarsmc")
    if exe.exists():
        cmd = [str(exe), "run", "--scenario", "all", "--json"]
    subprocess.run(cmd, check=True, capture_output=True)       # warm the numba cache on disk
    cli, cli_med = best_of(lambda: subprocess.run(cmd, check=True, capture_output=True), 5)

    n = 1000
    batch = [scenario(1)] * n
    steps = n * 30_000
    t_batch, t_batch_med = best_of(lambda: simulate(batch, seed=0, record_interval=None), 3)
    t_nodist, _ = best_of(
        lambda: simulate(batch, seed=0, record_interval=None,
                         disturbance=__import__("polarsmc").Disturbance(kind="none")), 3)

    figures = {
        "six_scenarios_recorded_s": round(six_rec, 4),
        "six_scenarios_recorded_median_s": round(six_rec_med, 4),
        "six_scenarios_summary_only_s": round(six_sum, 4),
        "cli_run_all_json_process_s": round(cli, 3),
        "cli_run_all_json_process_median_s": round(cli_med, 3),
        "batch_1000_scenario1_s": round(t_batch, 3),
        "batch_1000_robot_steps_per_s": round(steps / t_batch),
        "batch_1000_no_disturbance_robot_steps_per_s": round(steps / t_nodist),
        "targets": {"six_scenarios_s": 0.1, "cli_process_s": 1.5, "robot_steps_per_s": 5e6},
        "machine": {"cpus": os.cpu_count(), "python": platform.python_version(),
                    "processor": platform.machine()},
    }
    for k, v in figures.items():
        print(f"{k:48s} {v}")
    ok = six_rec <= 0.1 and cli <= 1.5 and steps / t_batch >= 5e6
    figures["all_targets_met"] = ok
    OUT.write_text(json.dumps(figures, indent=2) + "\n")
    print(f"{'all_targets_met':48s} {ok}\nwritten to {OUT}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
