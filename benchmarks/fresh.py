"""Time the newcomer's two commands from a fresh clone (`make bench-fresh`; issue 21).

1. ``git clone`` of this repository's HEAD into a temporary directory, then ``make book``
   there (the venv included): target <= 180 s.
2. ``make test`` in the same clone right after: target <= 300 s.
3. With ``--alone``, a second fresh clone runs ``make test`` alone (it builds the book
   first): target <= 420 s.

Each command runs exactly as the README gives it, with the machine's environment; the
script prints the seconds and the load average at the start (the targets are for a quiet
2-core machine) and writes them to benchmarks/fresh.json.  It takes as long as the
commands do: about ten minutes, twice that with --alone.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from datetime import datetime, timezone
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "benchmarks" / "fresh.json"
TARGETS = {"make book": 180.0, "make test after make book": 300.0,
           "make test alone": 420.0}


def _clone(where: Path) -> Path:
    subprocess.run(["git", "clone", "--quiet", str(ROOT), str(where)], check=True)
    return where


def _timed(target: str, cwd: Path, log: Path) -> float:
    t0 = time.perf_counter()
    with open(log, "ab") as f:
        done = subprocess.run(["make", target], cwd=cwd, stdout=f, stderr=subprocess.STDOUT)
    seconds = time.perf_counter() - t0
    if done.returncode != 0:
        sys.exit(f"make {target} failed in {cwd} (exit {done.returncode}); see {log}")
    return seconds


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--alone", action="store_true",
                        help="also time make test alone from a second fresh clone")
    args = parser.parse_args()
    commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True,
                            text=True, check=True).stdout.strip()
    figures = {"commit": commit, "load_average_at_start": list(os.getloadavg()),
               "cpus": os.cpu_count(), "date": datetime.now(timezone.utc).isoformat()}
    with tempfile.TemporaryDirectory(prefix="polarsmc-fresh-") as tmp:
        log = Path(tmp) / "log.txt"
        first = _clone(Path(tmp) / "a")
        figures["make book"] = _timed("book", first, log)
        figures["make test after make book"] = _timed("test", first, log)
        if args.alone:
            second = _clone(Path(tmp) / "b")
            figures["make test alone"] = _timed("test", second, log)
    print(f"fresh clone of {commit[:12]}, load average at start "
          f"{figures['load_average_at_start'][0]:.2f} on {figures['cpus']} cpus")
    for name, target in TARGETS.items():
        if name in figures:
            seconds = figures[name]
            verdict = "met" if seconds <= target else "MISSED"
            print(f"  {name:28s} {seconds:7.1f} s   target <= {target:.0f} s: {verdict}")
    tmp_out = OUT.with_name(OUT.name + ".tmp")
    tmp_out.write_text(json.dumps(figures, indent=2) + "\n")
    os.replace(tmp_out, OUT)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
