"""Compare this tree's results with another commit's, configuration by configuration
(`make identity REV=...`): are the signals and summaries bit-identical, and if not, by how
much do they differ?  Signals and summary columns are compared by name, those that both
trees record.

Twenty-five configurations: the six scenarios with the defaults, the exact reading, the
signum, both readings with signum, each origin rule, the Kanayama baseline, the literal
(35), no N-surface, a model error with substeps, no and clipped disturbance, the
continuous system with the paper's controller and with the baseline, Dixon et al.'s and
the repaired controller in both systems, Aicardi et al.'s on Scenario 2 in both, the
worst-case disturbance, actuator bounds in both systems, Scenario 5 toward the origin
over three seeds, and 100 random initial postures.  The other commit
runs from a temporary git worktree in the same environment.
"""

from __future__ import annotations

import argparse
import os
import pickle
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
from _worktree import ROOT, worktree

PROBE = r"""
import pickle, sys
import numpy as np
import polarsmc as P
from polarsmc import Options, Switching, Disturbance, Case, Posture, scenarios, scenario
from polarsmc import simulate
out = {}
def keep(name, r):
    out[name] = dict(signals=r.signals, names=list(r.names), status=list(r.status),
                     summary=[dict(row) for row in r.summary_records()])
six = scenarios()
runs = {
    "default": {}, "exact": dict(options=Options(derivative="exact")),
    "sign": dict(options=Options(signum="sign")),
    "sign_exact": dict(options=Options(signum="sign", derivative="exact")),
    "freeze": dict(options=Options(origin="freeze")),
    "cartesian": dict(options=Options(origin="cartesian")),
    "kanayama": dict(options=Options(controller="kanayama")),
    "literal_35": dict(seed=3, switching=Switching(brake=False)),
    "no_N": dict(switching=Switching(n_surface=False)),
    "model_error": dict(options=Options(input_gain=(0.5, 2.0), substeps=3)),
    "no_disturbance": dict(disturbance=Disturbance(kind="none")),
    "clipped": dict(disturbance=Disturbance(kind="clipped")),
    "continuous": dict(options=Options(system="continuous")),
    "continuous_kanayama": dict(options=Options(system="continuous", controller="kanayama")),
    "dixon": dict(options=Options(controller="dixon")),
    "continuous_dixon": dict(options=Options(system="continuous", controller="dixon")),
    "repaired": dict(options=Options(controller="repaired")),
    "continuous_repaired": dict(options=Options(system="continuous", controller="repaired")),
    "worst": dict(disturbance=Disturbance(kind="worst")),
    "limited": dict(actuators=P.Actuators(speed=1.0, turn_rate=2.0, torque=5.0)),
    "continuous_limited": dict(options=Options(system="continuous"),
                               actuators=P.Actuators(speed=1.0, turn_rate=2.0, torque=5.0)),
}
for name, kw in runs.items():
    kw.setdefault("seed", 0)
    keep(name, simulate(six, record_interval=0.01, **kw))
for system in ("sampled", "continuous"):
    keep(f"aicardi_{system}", simulate(scenario(2), seed=0, record_interval=0.01,
                                       options=Options(controller="aicardi", system=system)))
keep("toward_origin", simulate([P.scenario5_toward_origin()] * 3, seed=[1, 2, 3],
                               record_interval=0.01))
rng = np.random.default_rng(2004)
robots = [Posture(rng.uniform(0, 60), rng.uniform(-np.pi, np.pi), rng.uniform(-np.pi, np.pi))
          for _ in range(100)]
mc = [Case(reference=scenario(1).reference, robot=p, label=f"mc{i}")
      for i, p in enumerate(robots)]
keep("random_postures", simulate(mc, seed=7, disturbance=Disturbance(kind="clipped"),
                                 record_interval=0.05))
pickle.dump(out, open(sys.argv[1], "wb"))
"""


def _run(tree: Path, path: Path) -> dict:
    env = dict(os.environ, PYTHONPATH=str(tree))
    subprocess.run([sys.executable, "-c", PROBE, str(path)], env=env, cwd=tree, check=True)
    return pickle.loads(path.read_bytes())


def _same_summary(a, b) -> bool:
    def eq(x, y):
        return x == y or (isinstance(x, float) and np.isnan(x) and np.isnan(y))
    return all(eq(x[k], y.get(k)) for x, y in zip(a, b) for k in x if k in y)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("rev", help="the commit to compare with")
    args = p.parse_args(argv)
    with worktree(args.rev) as other, tempfile.TemporaryDirectory() as tmp:
        theirs = _run(other, Path(tmp) / "theirs.pkl")
        ours = _run(ROOT, Path(tmp) / "ours.pkl")
    identical = 0
    for name in ours:
        a, b = ours[name], theirs[name]
        common = [s for s in b["names"] if s in a["names"]]   # signals both trees record
        a["signals"] = a["signals"][..., [a["names"].index(s) for s in common]]
        b["signals"] = b["signals"][..., [b["names"].index(s) for s in common]]
        same = np.array_equal(a["signals"], b["signals"], equal_nan=True)
        if same and a["status"] == b["status"] and _same_summary(a["summary"], b["summary"]):
            identical += 1
            print(f"{name:16s} bit-identical (signals, statuses, summaries)")
            continue
        d = np.abs(a["signals"] - b["signals"]) / np.maximum(np.abs(b["signals"]), 1.0)
        print(f"{name:16s} statuses {'equal' if a['status'] == b['status'] else 'DIFFER'}; "
              f"largest relative difference of a signal {np.nanmax(d):.2e}")
    first = next(iter(ours.values()))
    new = [s for s in first["names"] if s not in next(iter(theirs.values()))["names"]]
    if new:
        print(f"signals only this tree records (not compared): {', '.join(new)}")
    print(f"{identical} of {len(ours)} configurations bit-identical to {args.rev}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
