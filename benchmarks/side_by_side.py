"""Time this tree against another commit in one run (`make bench-compare REV=...`).

The other commit is checked out into a temporary git worktree and imported from there
(PYTHONPATH), in the same virtual environment; the two are timed in alternation, each
figure the best of several rounds, so that the machine's load affects both alike.  Figures:
the six scenarios warm (30 s at dt = 1 ms, recorded every 10 ms), a batch of 1,000 runs of
Scenario 1 (summary only), and the whole `python -m polarsmc run --scenario all --json`
process with the compiled code cached.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

from _worktree import ROOT, worktree

PROBE = r"""
import json, sys, time
from polarsmc import scenario, scenarios, simulate
simulate(scenarios(), duration=0.1)
def best(fn, n):
    out = []
    for _ in range(n):
        t0 = time.perf_counter(); fn(); out.append(time.perf_counter() - t0)
    return min(out)
six = best(lambda: simulate(scenarios(), record_interval=0.01), 7)
batch = best(lambda: simulate([scenario(1)] * 1000, seed=0, record_interval=None), 2)
print(json.dumps({"six": six, "batch": batch}))
"""


def _env(tree: Path) -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(tree)
    return env


def _probe(tree: Path) -> dict:
    out = subprocess.run([sys.executable, "-c", PROBE], env=_env(tree), cwd=tree,
                         check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def _cli(tree: Path) -> float:
    cmd = [sys.executable, "-m", "polarsmc", "run", "--scenario", "all", "--json"]
    t0 = time.perf_counter()
    subprocess.run(cmd, env=_env(tree), cwd=tree, check=True, capture_output=True)
    return time.perf_counter() - t0


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("rev", help="the commit to compare with, e.g. HEAD~3 or a hash")
    p.add_argument("--rounds", type=int, default=3)
    args = p.parse_args(argv)
    with worktree(args.rev) as other:
        trees = {"this tree": ROOT, args.rev: other}
        for tree in trees.values():              # compile and cache both before timing
            _probe(tree)
            _cli(tree)
        best = {name: {"six": 1e9, "batch": 1e9, "cli": 1e9} for name in trees}
        for _ in range(args.rounds):
            for name, tree in trees.items():
                fig = _probe(tree)
                fig["cli"] = min(_cli(tree) for _ in range(3))
                for k, v in fig.items():
                    best[name][k] = min(best[name][k], v)
    print(f"{'figure (best of rounds, s)':34s}" + "".join(f"{n:>16s}" for n in best))
    labels = {"six": "six scenarios, warm", "batch": "batch of 1000 x Scenario 1",
              "cli": "run --scenario all --json process"}
    for k, label in labels.items():
        row = "".join(f"{best[n][k]:16.4f}" for n in best)
        ratio = best["this tree"][k] / best[args.rev][k]
        print(f"{label:34s}{row}   ratio {ratio:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
