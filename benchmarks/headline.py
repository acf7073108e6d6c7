"""A floor under the book's build time (`make bench`): the twelve headline maps and the
compilation of the loops, which every clean `make book` must do.

Every law's headline map (`polarsmc.studies.regions.headline_map`: 50 x 50 positions x 8
headings, 2 x 10^4 runs in continuous time, the book's settle and max_step) is computed
once per clean build by the results store, for the three laws the book maps (the
paper's, the repaired and the velocity-level law) and the four maps of
`polarsmc.studies.regions.MAPS`: twelve maps.  This computes each as the store does,
one after another in this process on ONE thread (numba's threads set to 1, the store
off, compiled code warm), so that a map's wall time is the work it takes, with no thread
waiting on another.  It also compiles the two loops into an empty compiled-code cache as
`make book` does first (`python -m polarsmc.sim.warm`, one process per loop) and takes
their CPU time.

The floor is (work of the twelve maps + CPU of the compilation) / cores: no schedule of
that work on this machine's cores finishes sooner, and `make book` also makes the venv,
computes the book's other studies, starts the kernels and writes the HTML.  Issue 21's
target for the whole of `make book` is 180 s.

With --looser (on by default; --no-looser skips it) the twelve maps are computed again
at rtol 1e-5, atol 1e-8 (ten times the package's), each map's verdicts (``kind``) are
compared run by run with those at the package's tolerances, and every run whose verdict
changed is run again at rtol 1e-8, atol 1e-11, steps up to 0.01 s, to the full horizon:
how many of the changed verdicts that reference shares with each side (or with
neither).  About 10 minutes in all on the 2-core machine.  Figures printed and written
to benchmarks/headline.json.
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

import numba
import numpy as np

from polarsmc import Options
from polarsmc.studies import store
from polarsmc.studies.regions import HEADLINE, MAPS, headline_map, region_map

ROOT = Path(__file__).resolve().parents[1]
OUT = Path(__file__).resolve().parent / "headline.json"
TARGET_BOOK_S = 180.0
LAWS = ("chwa", "repaired", "velocity")
LOOSER = {"rtol": 1e-5, "atol": 1e-8}
#: The referee of a changed verdict: 100 times tighter than the package, short steps.
REFERENCE = {"rtol": 1e-8, "atol": 1e-11, "max_step": 0.01}


def _maps(options):
    """Every headline map at ``options``: {(law, map): (seconds, tries, kinds)}."""
    out = {}
    for law in LAWS:
        for name in MAPS:
            t0 = time.perf_counter()
            table = headline_map(name, law, options=options)
            seconds = time.perf_counter() - t0
            out[(law, name)] = (seconds, int(table["solver_steps"].sum()),
                                table["kind"].to_numpy())
            print(f"  {law:9s} {name:9s} {seconds:6.1f} s "
                  f"{table['solver_steps'].mean():5.0f} tries/run", flush=True)
    return out


def _compile() -> dict:
    """Wall and CPU seconds of `python -m polarsmc.sim.warm` into an empty cache."""
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        before, t0 = os.times(), time.perf_counter()
        subprocess.run([sys.executable, "-m", "polarsmc.sim.warm"], env=env, check=True,
                       capture_output=True)
        wall, after = time.perf_counter() - t0, os.times()
    cpu = (after.children_user - before.children_user
           + after.children_system - before.children_system)
    return {"wall_s": round(wall, 1), "cpu_s": round(cpu, 1)}


def _referee(key, package, looser):
    """The runs of map ``key`` whose verdict the looser tolerances changed, run again
    at :data:`REFERENCE` to the full horizon: how many verdicts it shares with each."""
    law, name = key
    cells = np.flatnonzero(package != looser)
    row = {"changed": len(cells), "reference_with_package": 0,
           "reference_with_looser": 0, "reference_with_neither": 0}
    if len(cells):
        ref = region_map(name, **HEADLINE, cells=cells, options=Options(
            system="continuous", controller=law, **REFERENCE))["kind"].to_numpy()
        row["reference_with_package"] = int(np.sum(ref == package[cells]))
        row["reference_with_looser"] = int(np.sum(ref == looser[cells]))
        row["reference_with_neither"] = len(cells) - row["reference_with_package"] \
            - row["reference_with_looser"]
    return row


def _work(maps):
    return {"work_s": round(sum(m[0] for m in maps.values()), 1),
            "solver_tries": sum(m[1] for m in maps.values())}


def _commit() -> str:
    """The commit measured, marked when the tree differs from it."""
    def git(*args):
        return subprocess.run(["git", *args], cwd=ROOT, capture_output=True,
                              text=True).stdout.strip()

    head = git("rev-parse", "HEAD") or "unknown"
    return head + (" (tree modified)" if git("status", "--porcelain") else "")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--looser", action=argparse.BooleanOptionalAction, default=True,
                        help="also run the maps at rtol 1e-5, atol 1e-8 (default: on)")
    args = parser.parse_args(argv)
    with store.disabled():                          # every map computed here
        return _run(args.looser)


def _run(looser: bool) -> int:
    t_start = time.perf_counter()
    cores = os.cpu_count()
    figures = {"commit": _commit(),
               "when": datetime.now(timezone.utc).isoformat(timespec="seconds"),
               "cores": cores, "load_average_at_start": [round(x, 2)
                                                         for x in os.getloadavg()]}
    print("compiling the two loops into an empty cache (python -m polarsmc.sim.warm):")
    figures["compile"] = _compile()
    print(f"  {figures['compile']['wall_s']} s wall, {figures['compile']['cpu_s']} s CPU")
    for law in LAWS:                                # compiled before any timing
        region_map("line", n=2, headings=2, options=Options(system="continuous",
                                                             controller=law))
    numba.set_num_threads(1)
    figures["numba_threads"] = numba.get_num_threads()
    print("the twelve headline maps, one after another on one thread:")
    base = _maps(None)
    figures["runs_per_map"] = len(base[("chwa", "line")][2])
    figures["maps"] = {f"{k[0]} {k[1]}": {"s": round(v[0], 2), "tries": v[1]}
                       for k, v in base.items()}
    work = _work(base)
    floor = (work["work_s"] + figures["compile"]["cpu_s"]) / cores
    figures["package_tolerances"] = {**work, "floor_s": round(floor, 1)}
    figures["target_book_s"] = TARGET_BOOK_S
    figures["floor_exceeds_target"] = bool(floor > TARGET_BOOK_S)
    print(f"the twelve maps: {work['work_s']} s of work; with the compilation, a floor of "
          f"{floor:.1f} s on {cores} cores\n(the target for the whole of make book: "
          f"{TARGET_BOOK_S:.0f} s)")
    if looser:
        print(f"again at rtol {LOOSER['rtol']:g}, atol {LOOSER['atol']:g}:")
        loose = _maps(Options(**LOOSER))
        lw = _work(loose)
        l_floor = (lw["work_s"] + figures["compile"]["cpu_s"]) / cores
        figures["looser"] = {**LOOSER, **lw, "floor_s": round(l_floor, 1),
                             "verdicts_changed": {}}
        print(f"the twelve maps at the looser tolerances: {lw['work_s']} s of work "
              f"({1 - lw['work_s'] / work['work_s']:.0%} less), a floor of "
              f"{l_floor:.1f} s.\nVerdicts changed, of {figures['runs_per_map']} per "
              f"map, and which a reference run shares\n(rtol {REFERENCE['rtol']:g}, "
              f"steps up to {REFERENCE['max_step']} s, the full horizon):")
        for k in base:
            figures["looser"]["verdicts_changed"][f"{k[0]} {k[1]}"] = row = \
                _referee(k, base[k][2], loose[k][2])
            print(f"  {k[0] + ' ' + k[1]:18s} {row['changed']:4d} changed: the "
                  f"package's {row['reference_with_package']}, the looser "
                  f"{row['reference_with_looser']}, neither "
                  f"{row['reference_with_neither']}")
    figures["load_average_at_end"] = [round(x, 2) for x in os.getloadavg()]
    figures["benchmark_s"] = round(time.perf_counter() - t_start, 1)
    OUT.write_text(json.dumps(figures, indent=2) + "\n")
    print(f"{'floor_exceeds_target':40s} {figures['floor_exceeds_target']}\n"
          f"written to {OUT}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
