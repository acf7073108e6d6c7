"""The floor under the book's build time (`make bench`): the twelve headline maps alone.

Every law's headline map (`polarsmc.studies.regions.headline_map`: 50 x 50 positions x 8
headings, 2 x 10^4 runs in continuous time, the book's settle and max_step) is computed
once per build by the results store, for the three laws the book maps (the paper's, the
repaired and the velocity-level law) and the four maps of
`polarsmc.studies.regions.MAPS`: twelve maps.  This times each as the store computes it,
one after another in this process on every core (compiled code warm, the store off), and
prints each map's wall and CPU seconds (`time.process_time`, all threads) and solver tries.

Their sum is a floor for `make book`: no schedule of the notebooks can finish before the
cores have done this work, and it comes on top of the venv, the compilation, the other
studies and the HTML.  Issue 21's target for the whole of `make book` is 180 s.

With --looser (on by default; --no-looser skips it) the twelve maps are timed again at
rtol 1e-5, atol 1e-8 (ten times the package's), and each map's verdicts (``kind``) are
compared run by run with those at the package's tolerances: what a looser solver would
buy, and what it would change.  Each run whose verdict changed is run again at rtol 1e-8,
atol 1e-11, steps up to 0.01 s, to the full horizon, and the table says which of the two
verdicts that reference shares.  Figures printed and written to benchmarks/headline.json.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

from polarsmc import Options
from polarsmc.studies import store
from polarsmc.studies.regions import HEADLINE, MAPS, headline_map, region_map

OUT = Path(__file__).resolve().parent / "headline.json"
TARGET_BOOK_S = 180.0
LAWS = ("chwa", "repaired", "velocity")
LOOSER = {"rtol": 1e-5, "atol": 1e-8}
#: The referee of a changed verdict: 100 times tighter than the package, short steps.
REFERENCE = {"rtol": 1e-8, "atol": 1e-11, "max_step": 0.01}


def _maps(options):
    """Every headline map at ``options``: {(law, map): (wall s, CPU s, tries, kinds)}."""
    out = {}
    for law in LAWS:
        for name in MAPS:
            w0, c0 = time.perf_counter(), time.process_time()
            table = headline_map(name, law, options=options)
            wall, cpu = time.perf_counter() - w0, time.process_time() - c0
            out[(law, name)] = (wall, cpu, int(table["solver_steps"].sum()),
                                table["kind"].to_numpy())
            print(f"  {law:9s} {name:9s} {wall:6.1f} s wall {cpu:6.1f} s CPU "
                  f"{table['solver_steps'].mean():5.0f} tries/run", flush=True)
    return out


def _referee(key, package, looser):
    """The runs of map ``key`` whose verdict the looser tolerances changed, run again
    at :data:`REFERENCE` to the full horizon: how many verdicts it shares with each."""
    law, name = key
    cells = np.flatnonzero(package != looser)
    row = {"changed": len(cells), "reference_with_package": 0, "reference_with_looser": 0}
    if len(cells):
        ref = region_map(name, **HEADLINE, cells=cells, options=Options(
            system="continuous", controller=law, **REFERENCE))["kind"].to_numpy()
        row["reference_with_package"] = int(np.sum(ref == package[cells]))
        row["reference_with_looser"] = int(np.sum(ref == looser[cells]))
    return row


def _totals(maps):
    return {"wall_s": round(sum(m[0] for m in maps.values()), 1),
            "cpu_s": round(sum(m[1] for m in maps.values()), 1),
            "solver_tries": sum(m[2] for m in maps.values())}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--looser", action=argparse.BooleanOptionalAction, default=True,
                        help="also time the maps at rtol 1e-5, atol 1e-8 (default: on)")
    args = parser.parse_args(argv)
    with store.disabled():                          # every map computed here
        return _run(args.looser)


def _run(looser: bool) -> int:
    for law in LAWS:                                # compiled before any timing
        region_map("line", n=2, headings=2, options=Options(system="continuous",
                                                             controller=law))
    print(f"the twelve headline maps, {os.cpu_count()} cores, one after another:")
    base = _maps(None)
    figures = {"cores": os.cpu_count(), "runs_per_map": len(base[("chwa", "line")][3]),
               "maps": {f"{k[0]} {k[1]}": {"wall_s": round(v[0], 2),
                                           "cpu_s": round(v[1], 2), "tries": v[2]}
                        for k, v in base.items()},
               "package_tolerances": _totals(base), "target_book_s": TARGET_BOOK_S}
    floor = figures["package_tolerances"]["wall_s"]
    figures["floor_exceeds_target"] = bool(floor > TARGET_BOOK_S)
    print(f"twelve maps: {floor} s wall, {figures['package_tolerances']['cpu_s']} s CPU; "
          f"the whole of make book's target: {TARGET_BOOK_S:.0f} s")
    if looser:
        print(f"again at rtol {LOOSER['rtol']:g}, atol {LOOSER['atol']:g}:")
        loose = _maps(Options(**LOOSER))
        figures["looser"] = {**LOOSER, **_totals(loose), "verdicts_changed": {}}
        lw = figures["looser"]["wall_s"]
        print(f"twelve maps at the looser tolerances: {lw} s wall "
              f"({1 - lw / floor:.0%} less); verdicts changed, of "
              f"{figures['runs_per_map']} per map, and which side a reference run "
              f"(rtol {REFERENCE['rtol']:g}, steps up to {REFERENCE['max_step']} s, "
              f"the full horizon) takes:")
        for k in base:
            figures["looser"]["verdicts_changed"][f"{k[0]} {k[1]}"] = row = \
                _referee(k, base[k][3], loose[k][3])
            print(f"  {k[0] + ' ' + k[1]:20s} {row['changed']:4d} changed; the reference "
                  f"sides with the package's {row['reference_with_package']}, with the "
                  f"looser {row['reference_with_looser']}")
    OUT.write_text(json.dumps(figures, indent=2) + "\n")
    print(f"{'floor_exceeds_target':40s} {figures['floor_exceeds_target']}\n"
          f"written to {OUT}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
