"""The repaired controller (with the surfaces' |s_theta|, and with its smoothing h of width
0.05, Repaired(smooth_width=0.05)) beside the paper's (kinematic and exact readings): the six
scenarios (continuous, f = 0), the four region maps of polarsmc.studies.regions (n = 16, 4
headings; continuous and 1 kHz sampled) with a refinement check on 200 random cells
(continuous: rtol 1e-8, atol 1e-11; sampled: T / 2), and the bounded disturbances of
Assumption 1 at the bound 0.5 on the six scenarios (continuous).  Writes
benchmarks/repaired.json.  `python benchmarks/repaired.py [all|scenarios|maps] [LAW ...]`
reruns only the laws named (keys of LAWS), keeping the others' numbers.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np

from polarsmc import Disturbance, Options, Repaired, scenarios, simulate
from polarsmc.studies.experiments import CONVERGED
from polarsmc.studies.regions import MAPS, map_verdict, region_map

LAWS = {"paper, kinematic": dict(derivative="kinematic"),
        "paper, exact": dict(derivative="exact"),
        "repaired, |s_theta|": dict(controller="repaired",
                                    repaired=Repaired(smooth_width=None)),
        "repaired, smooth": dict(controller="repaired", repaired=Repaired(smooth_width=0.05))}
N = 16


def scenarios_table(law, system="continuous", kind="none"):
    r = simulate(scenarios(), options=Options(system=system, **LAWS[law]),
                 disturbance=Disturbance(kind=kind, bound=0.5), record_interval=None)
    s = r.summary()
    ok = CONVERGED.met(s)
    return [dict(scenario=i + 1, status=s["status"][i], converged=bool(ok[i]),
                 **{c: float(s[c][i]) for c in ("settling_time", "peak_v", "peak_omega",
                                                "peak_torque", "min_det")})
            for i in range(6)]


def maps(law, which):
    out = {}
    for name in which:
        for system, extra, finer in (("continuous", dict(system="continuous"),
                                      dict(system="continuous", rtol=1e-8, atol=1e-11)),
                                     ("sampled 1 ms", {}, dict(dt=5e-4))):
            t0 = time.time()
            table = region_map(name, n=N, options=Options(**extra, **LAWS[law]))
            v = map_verdict(table)
            cells = np.random.default_rng(1).choice(len(table), 200, replace=False)
            again = region_map(name, n=N, options=Options(**finer, **LAWS[law]),
                               cells=cells)
            v["refined unchanged"] = float(np.mean(again["kind"].to_numpy()
                                                   == table.loc[cells, "kind"].to_numpy()))
            v["seconds"] = round(time.time() - t0, 1)
            out[f"{name} / {system}"] = v
            print(law, name, system, v, flush=True)
    return out


def main():
    path = Path(__file__).with_name("repaired.json")
    res = json.loads(path.read_text()) if path.exists() else {}
    part = sys.argv[1] if len(sys.argv) > 1 else "all"
    laws = sys.argv[2:] or list(LAWS)
    if part in ("all", "scenarios"):
        res.setdefault("scenarios", {}).update({law: scenarios_table(law) for law in laws})
        res.setdefault("disturbed", {}).update(
            {law: {kind: scenarios_table(law, kind=kind)
                   for kind in ("constant", "sine", "worst")} for law in laws})
        path.write_text(json.dumps(res, indent=1))
    if part in ("all", "maps"):
        res.setdefault("maps", {})
        for law in laws:
            res["maps"][law] = maps(law, MAPS)
            path.write_text(json.dumps(res, indent=1))


if __name__ == "__main__":
    main()
