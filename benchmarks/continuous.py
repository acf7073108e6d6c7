"""The continuous-time system's speed (`make bench`): figures printed and written to
benchmarks/continuous.json.

1. A 10^4-run continuous-time region map from the command line, as a whole process
   (`polarsmc sweep --map line --grid 50 --system continuous`); target <= 30 s.
2. The adaptive solver against the sampled system at the largest control period that
   gives the same verdicts on the same runs (1000 random postures against Scenario 1's
   line, 10 s, no disturbance; "same" = at least 99 % of the runs agree); target: the
   adaptive solver at least 3x faster.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from polarsmc import Case, Disturbance, Options, scenario, simulate
from polarsmc.studies.experiments import CONVERGED, random_postures

OUT = Path(__file__).resolve().parent / "continuous.json"


def _verdicts(cases, options):
    t0 = time.perf_counter()
    r = simulate(cases, options=options, disturbance=Disturbance(kind="none"),
                 record_interval=None, duration=10.0)
    return CONVERGED.met(r.summary()).to_numpy(), time.perf_counter() - t0


def main() -> int:
    exe = Path(sys.executable).with_name("polarsmc")
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [str(exe), "sweep", "--map", "line", "--grid", "50", "--no-progress",
               "--out", str(Path(tmp) / "line.parquet")]
        warm = [c if c != "50" else "2" for c in cmd]
        subprocess.run(warm, check=True, capture_output=True)   # compile and cache first
        t0 = time.perf_counter()
        out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
        t_map = time.perf_counter() - t0
    verdict = json.loads(out)

    cases = [Case(scenario(1).reference, p) for p in random_postures(1000, seed=1)]
    _verdicts(cases[:2], Options(system="continuous"))
    cont, t_cont = _verdicts(cases, Options(system="continuous"))
    rows = []
    for dt in (1e-3, 5e-4, 2.5e-4, 1e-4, 5e-5):
        v, t = _verdicts(cases, Options(dt=dt))
        rows.append({"dt": dt, "agreement": float(np.mean(v == cont)), "seconds": t})
    same = [r for r in rows if r["agreement"] >= 0.99]
    match = same[0] if same else rows[-1]
    figures = {
        "map_10000_runs_cli_process_s": round(t_map, 2),
        "map_converged": verdict["converged"],
        "continuous_1000_runs_s": round(t_cont, 3),
        "sampled": [{"dt": r["dt"], "agreement": round(r["agreement"], 4),
                     "seconds": round(r["seconds"], 3)} for r in rows],
        "sampled_dt_with_same_verdicts": match["dt"],
        "speedup_over_that_sampled_system": round(match["seconds"] / t_cont, 2),
        "targets": {"map_s": 30.0, "speedup": 3.0},
    }
    for k, v in figures.items():
        print(f"{k:40s} {v}")
    figures["all_targets_met"] = bool(t_map <= 30.0 and match["seconds"] / t_cont >= 3.0)
    OUT.write_text(json.dumps(figures, indent=2) + "\n")
    print(f"{'all_targets_met':40s} {figures['all_targets_met']}\nwritten to {OUT}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
