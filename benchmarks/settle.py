"""Early exit of settled runs (`make bench`): the 50 x 50 x 8 continuous-time line map
(2 x 10^4 runs) from `polarsmc sweep` as a whole process, with `--settle` and to the full
horizon, side by side; figures printed and written to benchmarks/settle.json.

The refinement check: every run's verdict (the map's ``kind``) with early exit must equal
its verdict to the horizon.  Target (issue 21): the map with early exit in <= 10 s.
Wall time is shared with whatever else runs on the machine, so each process's CPU time
(user + system, both cores) is printed too.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pandas as pd

from polarsmc.outputs.cli import SETTLE

OUT = Path(__file__).resolve().parent / "settle.json"
TARGET_S = 10.0


def _sweep(out: Path, extra: list[str]) -> tuple[float, float]:
    """Wall and CPU seconds of one `polarsmc sweep` process."""
    cmd = [sys.executable, "-m", "polarsmc", "sweep", "--map", "line", "--grid", "50",
           "--headings", "8", "--no-progress", "--out", str(out)] + extra
    before = os.times()
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, capture_output=True)
    wall = time.perf_counter() - t0
    after = os.times()
    cpu = (after.children_user - before.children_user
           + after.children_system - before.children_system)
    return wall, cpu


def main() -> int:
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        warm = [sys.executable, "-m", "polarsmc", "sweep", "--map", "line", "--grid", "2",
                "--no-progress", "--settle", str(SETTLE), "--out", str(tmp / "w.csv")]
        subprocess.run(warm, check=True, capture_output=True)   # compile and cache first
        wall_e, cpu_e = _sweep(tmp / "early.parquet", ["--settle", str(SETTLE)])
        wall_f, cpu_f = _sweep(tmp / "full.parquet", [])
        early = pd.read_parquet(tmp / "early.parquet")
        full = pd.read_parquet(tmp / "full.parquet")
    differ = int((early["kind"] != full["kind"]).sum())
    figures = {
        "runs": len(full),
        "settle_s": SETTLE,
        "map_settle_process_s": round(wall_e, 2),
        "map_settle_process_cpu_s": round(cpu_e, 2),
        "map_full_horizon_process_s": round(wall_f, 2),
        "map_full_horizon_process_cpu_s": round(cpu_f, 2),
        "solver_steps_settle": int(early["solver_steps"].sum()),
        "solver_steps_full_horizon": int(full["solver_steps"].sum()),
        "converged_settle": float((early["kind"] == "converged").mean()),
        "converged_full_horizon": float((full["kind"] == "converged").mean()),
        "verdicts_differing": differ,
        "target_s": TARGET_S,
    }
    for k, v in figures.items():
        print(f"{k:40s} {v}")
    figures["verdicts_identical"] = differ == 0
    figures["target_met"] = bool(differ == 0 and wall_e <= TARGET_S)
    OUT.write_text(json.dumps(figures, indent=2) + "\n")
    print(f"{'verdicts_identical':40s} {figures['verdicts_identical']}\n"
          f"{'target_met':40s} {figures['target_met']}\nwritten to {OUT}")
    return 0 if differ == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
