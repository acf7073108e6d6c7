"""Time the book (`make bench`): a clean `make book` and nbval's comparison.

nbval re-runs the notebooks the build executed (_build/jupyter_execute/book) and compares
their outputs, as `make test` does.  Targets: the whole book from a clean _build in
<= 180 s (issue #7); nbval in <= 180 s (no more than the build's own execution).
Prints the figures and writes them to benchmarks/book.json.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "benchmarks" / "book.json"


def timed(cmd):
    t0 = time.perf_counter()
    subprocess.run(cmd, cwd=ROOT, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - t0


def main() -> int:
    shutil.rmtree(ROOT / "_build", ignore_errors=True)
    # what a reader runs: the notebooks executed two at a time, then the build (Makefile)
    build = timed(["make", "book"])
    # serially, as `make test` runs it (the Makefile's XDIST is empty by default)
    nbval = timed([sys.executable, "-m", "pytest", "-q", "_build/jupyter_execute/book"])
    figures = {"book_clean_build_s": round(build, 1), "nbval_book_s": round(nbval, 1),
               "targets": {"book_clean_build_s": 180, "nbval_book_s": 180}}
    figures["all_targets_met"] = build <= 180 and nbval <= 180
    for k, v in figures.items():
        print(f"{k:24s} {v}")
    OUT.write_text(json.dumps(figures, indent=2) + "\n")
    print(f"written to {OUT}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
