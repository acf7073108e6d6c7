"""The 50 x 50 x 8 continuous-time line map (2 x 10^4 runs) from `polarsmc sweep` as a
whole process (`make bench`), four ways side by side: to the full horizon with the default
steps (up to 0.01 s), with early exit of settled runs (`--settle`), with steps up to the
headline maps' 0.05 s (`--max-step`, ``polarsmc.studies.regions.HEADLINE_MAX_STEP``), and
with both; figures printed and written to benchmarks/settle.json.

The refinement check: every run's verdict (the map's ``kind``) in each fast configuration
must equal its verdict in the default one.  Target (issue 21): a fast map in <= 10 s.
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
    from polarsmc.studies.regions import HEADLINE_MAX_STEP

    step = ["--max-step", str(HEADLINE_MAX_STEP)]
    settle = ["--settle", str(SETTLE)]
    configs = {"full_horizon": [], "settle": settle, "max_step": step,
               "max_step_settle": step + settle}
    figures = {"settle_s": SETTLE, "max_step_s": HEADLINE_MAX_STEP, "target_s": TARGET_S}
    tables = {}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        warm = [sys.executable, "-m", "polarsmc", "sweep", "--map", "line", "--grid", "2",
                "--no-progress", *settle, *step, "--out", str(tmp / "w.csv")]
        subprocess.run(warm, check=True, capture_output=True)   # compile and cache first
        for name, extra in configs.items():
            wall, cpu = _sweep(tmp / f"{name}.parquet", extra)
            tables[name] = t = pd.read_parquet(tmp / f"{name}.parquet")
            figures[f"{name}_process_s"] = round(wall, 2)
            figures[f"{name}_process_cpu_s"] = round(cpu, 2)
            figures[f"{name}_solver_steps"] = int(t["solver_steps"].sum())
            figures[f"{name}_converged"] = float((t["kind"] == "converged").mean())
    full = tables["full_horizon"]
    figures["runs"] = len(full)
    differ = {name: int((t["kind"] != full["kind"]).sum()) for name, t in tables.items()
              if name != "full_horizon"}
    for name, n in differ.items():
        figures[f"{name}_verdicts_differing"] = n
    for k, v in figures.items():
        print(f"{k:40s} {v}")
    fast = [n for n in differ if differ[n] == 0
            and figures[f"{n}_process_s"] <= TARGET_S]
    figures["verdicts_identical"] = not any(differ.values())
    figures["target_met_by"] = fast
    figures["target_met"] = bool(fast)
    OUT.write_text(json.dumps(figures, indent=2) + "\n")
    print(f"{'verdicts_identical':40s} {figures['verdicts_identical']}\n"
          f"{'target_met_by':40s} {fast or 'none'}\nwritten to {OUT}")
    return 0 if figures["verdicts_identical"] else 1


if __name__ == "__main__":
    sys.exit(main())
