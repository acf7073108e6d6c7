"""Time the book (`make bench`): where the build's time goes.

1. A clean `make book` (the venv kept), and then the reproducibility check `make test`
   adds, nbval's second execution and comparison of every notebook on both cores.
2. Per notebook: the seconds jupyter-cache recorded for its execution in that build
   (each cache record's ``execution_seconds``; `jcache cache -p _build/.jupyter_cache
   list` names them).
3. Per cell, for the slowest notebooks: each is executed once more by nbclient with
   ``record_timing`` on, and a cell's time is its ``shell.execute_reply`` less its
   ``iopub.execute_input`` timestamp (the kernel's own work, not the queueing).

4. With --alone, every chapter on its own, one after another, each in a new kernel
   (compiled code warm): once reading the build's results store (a reader who opens a
   chapter after `make book`) and once with an empty store of its own (the chapter
   computing every number it shows, as on a fresh clone); ``--alone warm`` times only
   the first.  The target (issue 21) is <= 30 s for every chapter.

Prints the tables and writes them to benchmarks/book.json.  Targets (issue 21): the book
from a clean _build in <= 180 s.  Options: --reuse reads the current build's cache
instead of building afresh (no build or nbval timing); --cells N times the cells of the
N slowest notebooks (default 3); --no-nbval skips the reproducibility check's timing.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import time
from datetime import datetime
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "benchmarks" / "book.json"
CACHE = ROOT / "_build" / ".jupyter_cache"


def timed(cmd, env=None):
    t0 = time.perf_counter()
    subprocess.run(cmd, cwd=ROOT, check=True, stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL, env=env)
    return time.perf_counter() - t0


def notebook_seconds() -> dict:
    """``{notebook: seconds}`` of the executions the book's jupyter-cache recorded."""
    from jupyter_cache import get_cache

    cache = get_cache(CACHE)
    seconds = {Path(r.uri).relative_to(ROOT).as_posix():
               round((r.data or {}).get("execution_seconds", float("nan")), 1)
               for r in cache.list_cache_records() if Path(r.uri).is_relative_to(ROOT)}
    return dict(sorted(seconds.items(), key=lambda kv: -kv[1]))


def _stamp(text):
    return datetime.fromisoformat(text.replace("Z", "+00:00"))


def _execute(notebook, timeout, **options):
    """Execute ``notebook`` in a new kernel, in its own directory; returns it executed."""
    import nbformat
    from nbclient import NotebookClient

    path = ROOT / notebook
    nb = nbformat.read(path, as_version=4)
    NotebookClient(nb, timeout=timeout, kernel_name="python3", **options,
                   resources={"metadata": {"path": str(path.parent)}}).execute()
    return nb


def cell_seconds(notebook) -> list:
    """Execute a notebook with nbclient's timing records; one row per code cell."""
    nb = _execute(notebook, 900, record_timing=True)
    rows = []
    for i, cell in enumerate(nb.cells):
        if cell.cell_type != "code":
            continue
        md = cell.metadata.get("execution", {})
        start = md.get("iopub.execute_input") or md.get("shell.execute_reply.started")
        if start is None or "shell.execute_reply" not in md:
            continue
        first = next((ln for ln in cell.source.splitlines()
                      if ln.strip() and not ln.startswith("#")), "")
        rows.append({"notebook": notebook, "cell": i,
                     "seconds": round((_stamp(md["shell.execute_reply"])
                                       - _stamp(start)).total_seconds(), 2),
                     "first_line": first[:60]})
    return rows


def alone_seconds(notebooks, store: str | None) -> dict:
    """``{notebook: seconds}`` of each notebook executed alone in a new kernel, from the
    kernel's start to its shutdown; ``store`` is ``$POLARSMC_STORE`` for the kernels
    (None: the build's), a new empty directory per notebook when it is ``"empty"``."""
    import tempfile

    seconds = {}
    saved = os.environ.get("POLARSMC_STORE")
    try:
        for notebook in notebooks:
            with tempfile.TemporaryDirectory() as empty:
                if store == "empty":
                    os.environ["POLARSMC_STORE"] = empty
                t0 = time.perf_counter()
                _execute(notebook, 1800)
                seconds[notebook] = round(time.perf_counter() - t0, 1)
            print(f"  {notebook:32s} {seconds[notebook]:7.1f}", flush=True)
    finally:
        os.environ.pop("POLARSMC_STORE", None)
        if saved is not None:
            os.environ["POLARSMC_STORE"] = saved
    return seconds


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reuse", action="store_true")
    ap.add_argument("--no-nbval", action="store_true")
    ap.add_argument("--cells", type=int, default=3)
    ap.add_argument("--alone", nargs="?", const="both", choices=["both", "warm"])
    args = ap.parse_args(argv)
    figures = {"reused_build": args.reuse}
    figures["load_average_at_start"] = [round(x, 2) for x in os.getloadavg()]
    figures["cpus"] = os.cpu_count()
    if not args.reuse:
        shutil.rmtree(ROOT / "_build", ignore_errors=True)
        figures["book_clean_build_s"] = round(timed(["make", "book"]), 1)
    if not args.no_nbval:
        env = dict(os.environ, POLARSMC_REPRODUCE="all")
        figures["nbval_reproduction_s"] = round(timed(
            [sys.executable, "-m", "pytest", "-q", "-n", "2", "--dist", "loadfile",
             "_build/jupyter_execute/book"], env=env), 1)
    per_nb = notebook_seconds()
    figures["notebook_execution_s"] = per_nb
    figures["notebook_execution_total_s"] = round(sum(per_nb.values()), 1)
    print(f"{'notebook':32s} {'s':>7s}")
    for nb, s in per_nb.items():
        print(f"{nb:32s} {s:7.1f}")
    print(f"{'total (two run at a time)':32s} {figures['notebook_execution_total_s']:7.1f}")
    cells = []
    for nb in list(per_nb)[:args.cells]:
        cells += cell_seconds(nb)
    cells.sort(key=lambda r: -r["seconds"])
    if cells:
        figures["slowest_cells"] = cells[:10]
        figures["cells_of"] = list(per_nb)[:args.cells]
        print(f"\n{'notebook':28s} {'cell':>4s} {'s':>7s}  first line")
        for r in cells[:10]:
            print(f"{r['notebook']:28s} {r['cell']:4d} {r['seconds']:7.2f}  {r['first_line']}")
    if args.alone:
        readings = {"the build's store": None, "an empty store": "empty"}
        if args.alone == "warm":
            readings.pop("an empty store")
        figures["alone_s"] = {}
        for reading, store in readings.items():
            print(f"\neach chapter alone, reading {reading}:")
            times = alone_seconds(list(per_nb), store)
            figures["alone_s"][reading] = times
            slow = {k: v for k, v in times.items() if v > 30.0}
            print(f"  slowest {max(times.values()):.1f} s; over 30 s: "
                  + (", ".join(f"{k} {v:.0f} s" for k, v in slow.items()) or "none"))
    figures["load_average_at_end"] = [round(x, 2) for x in os.getloadavg()]
    figures["targets"] = {"book_clean_build_s": 180, "chapter_alone_s": 30}
    if "book_clean_build_s" in figures:
        figures["all_targets_met"] = figures["book_clean_build_s"] <= 180
    OUT.write_text(json.dumps(figures, indent=2) + "\n")
    print(f"written to {OUT}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
