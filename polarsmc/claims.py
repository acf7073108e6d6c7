"""The paper's claims, each checked by a function that returns its evidence and verdict.

:func:`ledger` runs every check and is what the book's introduction tabulates; each
chapter examines one claim at length.  A check's ``passed`` says whether the evidence
supports the verdict written beside it, so a change in the package that alters a verdict
makes the book's assertion fail.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .experiments import (AT_POINT, CONVERGED, follows_negative_speed,
                          initial_posture_study, random_postures, remark3_margin)
from .metrics import total_variation
from .params import Disturbance, Options, Switching
from .scenarios import scenario, scenario5_toward_origin, scenarios
from .simulate import simulate

__all__ = ["Claim", "ledger", "ledger_table"]

NO_DISTURBANCE = Disturbance(kind="none")


@dataclass(frozen=True)
class Claim:
    """One line of the ledger.

    Parameters
    ----------
    claim : str
        What the paper claims, in our words.
    page : str
        The book's page that examines it.
    verdict : str
        The verdict the book defends.
    passed : bool
        Whether this build's evidence supports the verdict.
    evidence : dict
        The numbers the verdict rests on.
    """

    claim: str
    page: str
    verdict: str
    passed: bool
    evidence: dict = field(default_factory=dict)


def _summary(result):
    import pandas as pd

    return pd.DataFrame(result.summary_records()).set_index("label")


def _theorem1(S, exact):
    failed = [i + 1 for i, s in enumerate(exact.status) if s != "ok"]
    return Claim("Theorem 1: position errors converge, heading error bounded", "04_theorem1",
                 "holds only under the kinematic reading of (20)",
                 bool((S.position_error < CONVERGED.distance).all()
                      and (S.status == "ok").all() and len(failed) == 4),
                 {"exact reading stops in scenarios": failed})


def _heading_forward(S):
    h = S.loc[["Scenario 1", "Scenario 3", "Scenario 5", "Scenario 6"], "heading_error"]
    return Claim("theta_e -> 0 for v_r >= 0 (analysis of (31))", "05_heading", "holds",
                 bool((h.abs() < CONVERGED.heading).all()),
                 {"largest final |theta_e| (rad)": float(h.abs().max())})


def _n_surface(S):
    no_n = simulate(scenario(4), switching=Switching(n_surface=False),
                    record_interval=None).summary_records()[0]
    return Claim("for v_r < 0, (17) gives theta_e -> pi and the N-surface (32) gives "
                 "theta_e -> 0", "05_heading", "holds",
                 bool(abs(abs(no_n["heading_error"]) - np.pi) < 0.01
                      and abs(S.loc["Scenario 4", "heading_error"]) < CONVERGED.heading),
                 {"final theta_e with (17) (rad)": no_n["heading_error"]})


def _heading_mode():
    import pandas as pd

    seeds = list(range(10))
    out = {}
    for brake in (False, True):
        res = simulate([scenario(2)] * 10, seed=seeds, switching=Switching(brake=brake),
                       record_interval=None)
        out[brake] = int(AT_POINT.met(pd.DataFrame(res.summary_records())).sum())
    return Claim("heading control at a fixed point after position control (Table I, Fig. 2)",
                 "05_heading", "holds only with our braking change to (35)",
                 out[True] == 10 and out[False] <= 5,
                 {"seeds converged, literal (35)": out[False],
                  "seeds converged, braking": out[True]})


def _chattering():
    tv = {}
    for signum in ("sat", "sign"):
        r = simulate(scenario(4), options=Options(signum=signum), disturbance=NO_DISTURBANCE,
                     record_interval=1e-3)
        tv[signum] = total_variation(r["v"][0][r.time >= 10])
    return Claim("no chattering with saturation (Section IV)", "07_reproducibility",
                 "holds without disturbance; the Gaussian noise itself roughens v and omega",
                 bool(tv["sat"] < 1e-2 and tv["sign"] > 10),
                 {"TV of v, last 20 s, saturation": tv["sat"], "... signum": tv["sign"]})


def _remark1(S):
    freeze6 = simulate(scenario(6), options=Options(origin="freeze"),
                       record_interval=None).summary_records()[0]
    return Claim("Remark 1: s well defined at the origin; Scenario 6 starts there",
                 "03_surfaces", "holds",
                 bool(S.loc["Scenario 6", "position_error"] < CONVERGED.distance
                      and freeze6["position_error"] > 20),
                 {"Scenario 6 final distance, literal freeze rule (m)":
                  freeze6["position_error"]})


def _remark2(S):
    return Claim("Remark 2: with saturation, bounded errors", "04_theorem1",
                 "holds; the signum version does not even stay bounded",
                 bool((S.position_error < CONVERGED.distance).all()),
                 {"largest final distance (m)": float(S.position_error.max())})


def _remark3(six, S):
    margin = remark3_margin(six)
    return Claim("Remark 3: no constraint on |phi_c - theta_c| as in [14]", "06_scenarios",
                 "holds", bool(margin < 0.01 and (S.status == "ok").all()),
                 {"smallest | |phi_c - theta_c| - pi/2 | (rad)": margin})


def _scenario4(six):
    ev = follows_negative_speed(six, 3)
    return Claim("Scenario 4: v_c follows the negative v_r", "06_scenarios", "holds",
                 ev["holds"], ev)


def _scenario5(six):
    import pandas as pd

    toward = pd.DataFrame(simulate([scenario5_toward_origin()] * 5, seed=list(range(5)),
                                   record_interval=None).summary_records())
    recedes = bool(np.all(np.diff(six["rho_r"][4]) > 0))
    return Claim("Scenario 5: the distance from the origin becomes small",
                 "07_reproducibility",
                 "fails as printed (the reference recedes); holds with theta_r(0) turned by pi",
                 recedes and bool((toward.position_error < 0.01).all()),
                 {"printed reference recedes": recedes,
                  "largest final distance, toward the origin (m)":
                  float(toward.position_error.max())})


def _region():
    from .regions import map_verdict, region_map

    cont = Options(system="continuous")
    line = map_verdict(region_map("line", n=16, options=cont))
    far = map_verdict(region_map("far-line", n=16, options=cont))
    return Claim("convergence from any initial posture but a small region around the origin",
                 "10_region",
                 f"fails in continuous time: {line['converged']:.0%} of a 16 x 16 x 4 grid "
                 "of starts around Scenario 1's line converge, the failures not near the "
                 f"origin; the same line 50 m away converges from {far['converged']:.0%}",
                 line["converged"] < 0.95 and far["converged"] >= 0.99
                 and line["failed near the origin"] <= line["failed farther out"],
                 {"line map converged": line["converged"],
                  "far-line map converged": far["converged"]})


def _large_errors():
    study = initial_posture_study(scenario(1).reference, random_postures(200, seed=2004),
                                  disturbance=Disturbance(kind="clipped"), seed=7, label="mc")
    share = study["converged"]
    return Claim("large initial errors and bounded disturbances are tolerated", "10_region",
                 f"holds in {share:.0%} of 200 random initial postures for the 1 kHz "
                 "sampled controller, not all; the continuous-time law converges from "
                 "fewer (region maps)",
                 0.9 <= share < 1.0, {"converged share": share, "runs": 200})


def ledger(seed: int = 0) -> list[Claim]:
    """Check every claim; returns the ledger's lines in the book's order.

    Parameters
    ----------
    seed : int
        Seed of the six scenarios' disturbance.

    Returns
    -------
    list of Claim
    """
    six = simulate(scenarios(), seed=seed, record_interval=0.01)
    S = _summary(six)
    exact = simulate(scenarios(), seed=seed, options=Options(derivative="exact"),
                     record_interval=None)
    return [_theorem1(S, exact), _heading_forward(S), _n_surface(S), _heading_mode(),
            _chattering(), _remark1(S), _remark2(S), _remark3(six, S), _scenario4(six),
            _scenario5(six), _region(), _large_errors()]


def ledger_table(claims: list[Claim]):
    """The ledger as a DataFrame: claim, page, verdict, whether the check passed.

    Parameters
    ----------
    claims : list of Claim
        From :func:`ledger`.

    Returns
    -------
    DataFrame
    """
    import pandas as pd

    return pd.DataFrame([(c.claim, c.page.replace("_", " ", 1), c.verdict, c.passed)
                         for c in claims],
                        columns=["claim", "checked in", "verdict", "check passed"])
