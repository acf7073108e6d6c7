"""The paper's claims, each decided by checks that can fail.

A :class:`Claim` carries the named checks it ran (each a statement about a stated system
that this build's numbers make true or false), the evidence behind them, and a verdict
that a rule *computes* from the checks' outcomes: no verdict is typed in beside its
evidence.  :func:`ledger` runs them all; the book's introduction tabulates the verdicts and
links each claim to the section with its evidence, and each chapter examines one claim at
length.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from ..model.case import Case
from .experiments import (AT_POINT, CONVERGED, follows_negative_speed,
                          initial_posture_study, random_postures, remark3_margin,
                          stays_bounded)
from ..sim.metrics import total_variation
from ..sim.params import Disturbance, Options, Switching
from ..model.reference import Posture, Reference
from ..model.scenarios import scenario, scenario5_toward_origin, scenarios
from ..sim.simulate import simulate

__all__ = ["Claim", "ledger", "ledger_table"]

NO_DISTURBANCE = Disturbance(kind="none")
CONT = Options(system="continuous")


@dataclass(frozen=True)
class Claim:
    """One line of the ledger.

    Parameters
    ----------
    key : str
        Short name (the book glues the verdict as ``verdict_<key>``).
    claim : str
        What the paper claims, in our words (MyST Markdown, math allowed).
    section : str
        The book's label of the section that examines it.
    checks : dict
        Each check's statement and whether this build's numbers make it true.
    verdict : str
        Computed from ``checks`` by the claim's rule.
    evidence : dict
        The numbers the checks rest on.
    """

    key: str
    claim: str
    section: str
    checks: dict
    verdict: str
    evidence: dict = field(default_factory=dict)


def _summary(result):
    import pandas as pd

    return pd.DataFrame(result.summary_records()).set_index("label")


def _converged(options, disturbance=NO_DISTURBANCE, cases=None):
    res = simulate(scenarios() if cases is None else cases, options=options,
                   disturbance=disturbance, record_interval=None, seed=0)
    return res, CONVERGED.met(_summary(res)).to_numpy()


def _theorem1(maps):
    checks = {
        "kinematic reading, sampled 1 ms: all six converge":
            bool(_converged(Options())[1].all()),
        "kinematic reading, continuous time: all six converge":
            bool(_converged(CONT)[1].all()),
        "exact reading (20) as printed, continuous time: all six converge":
            bool(_converged(replace(CONT, derivative="exact"))[1].all()),
        "continuous time, line map: at least 95 % of starts converge":
            maps["line"]["converged"] >= 0.95,
    }
    kin = list(checks.values())
    if all(kin):
        verdict = "holds"
    elif kin[0] and kin[1] and not kin[2]:
        verdict = ("the scenarios converge only under the kinematic reading, which the "
                   "proof does not cover; ")
        verdict += ("and from most starts of the line map" if kin[3] else
                    f"and from {maps['line']['converged']:.0%} of the line map's starts")
    else:
        verdict = "fails"
    return Claim("theorem1", "Theorem 1: $\\rho_e, \\phi_e \\to 0$ and $\\theta_e$ bounded",
                 "theorem1-lyapunov", checks, verdict,
                 {"line map converged": maps["line"]["converged"]})


def _on_reference(v_r, n_surface=True):
    """A robot on a straight reference with theta_e(0) = pi - 0.01 (the saddle)."""
    ref = Reference.constant(Posture(20.0, 0.0, 0.5 * np.pi), v_r, 0.0)
    case = Case(ref, Posture(20.0, 0.0, 0.5 * np.pi + np.pi - 0.01), label="saddle")
    r = simulate(case, switching=Switching(n_surface=n_surface), duration=30.0,
                 disturbance=NO_DISTURBANCE, record_interval=None)
    return float(r.summary()["heading_error"].iloc[0])


def _heading(S):
    forward = ["Scenario 1", "Scenario 3", "Scenario 5", "Scenario 6"]
    h = S.loc[forward, "heading_error"].abs()
    saddle = _on_reference(5.0)
    checks = {"final $|\\theta_e| < 0.02$ rad in Scenarios 1, 3, 5, 6":
              bool((h < CONVERGED.heading).all()),
              "from $\\theta_e(0) = \\pi - 0.01$ on a $v_r = 5$ line, $\\theta_e \\to 0$":
              abs(saddle) < CONVERGED.heading}
    verdict = "holds" if all(checks.values()) else "fails"
    return Claim("heading", "$\\theta_e \\to 0$ for $v_r \\ge 0$ (analysis of (31))",
                 "heading-saddle", checks, verdict,
                 {"largest final |theta_e| (rad)": float(h.max()),
                  "final theta_e from the saddle (rad)": saddle})


def _n_surface(S):
    no_n = simulate(scenario(4), switching=Switching(n_surface=False),
                    record_interval=None).summary_records()[0]
    checks = {"Scenario 4 with (17): final $|\\theta_e|$ within 0.01 rad of $\\pi$":
              bool(abs(abs(no_n["heading_error"]) - np.pi) < 0.01),
              "Scenario 4 with (32): final $|\\theta_e| < 0.02$ rad":
              bool(abs(S.loc["Scenario 4", "heading_error"]) < CONVERGED.heading)}
    verdict = "holds" if all(checks.values()) else "fails"
    return Claim("nsurface", "for $v_r < 0$: (17) gives $\\theta_e \\to \\pi$, "
                 "the $N$-surface (32) gives $\\theta_e \\to 0$", "heading-saddle", checks,
                 verdict, {"final theta_e with (17) (rad)": no_n["heading_error"]})


def _heading_mode():
    import pandas as pd

    out = {}
    for brake in (False, True):
        res = simulate([scenario(2)] * 10, seed=list(range(10)),
                       switching=Switching(brake=brake), record_interval=None)
        out[brake] = int(AT_POINT.met(pd.DataFrame(res.summary_records())).sum())
    checks = {"literal (35): 10 of 10 seeds within 5 cm and 0.01 rad": out[False] == 10,
              "braking heading mode: 10 of 10 seeds": out[True] == 10}
    if all(checks.values()):
        verdict = "holds"
    elif out[True] == 10:
        verdict = f"holds only with our braking change to (35) (literal: {out[False]} of 10)"
    else:
        verdict = "fails"
    return Claim("headingmode", "heading control at a fixed point after position control "
                 "(Table I, Fig. 2)", "heading-table1", checks, verdict,
                 {"seeds converged, literal (35)": out[False],
                  "seeds converged, braking": out[True]})


def _chattering():
    tv = {}
    for signum in ("sat", "sign"):
        r = simulate(scenario(4), options=Options(signum=signum), disturbance=NO_DISTURBANCE,
                     record_interval=1e-3)
        tv[signum] = total_variation(r["v"][0][r.time >= 10])
    checks = {"saturation, $f = 0$: TV of $v_c$ over the last 20 s below 0.01 m/s":
              tv["sat"] < 1e-2,
              "signum, $f = 0$: TV of $v_c$ above 10 m/s": tv["sign"] > 10}
    verdict = ("holds without disturbance; the signum version chatters"
               if all(checks.values()) else "fails")
    return Claim("chattering", "no chattering with saturation (Section IV)",
                 "repro-chattering", checks, verdict,
                 {"TV of v, last 20 s, saturation": tv["sat"], "... signum": tv["sign"]})


def _vibration():
    from .sensitivity import chattering_index

    paths = [scenario(1), scenario(4), scenario5_toward_origin()]
    runs = {name: simulate(paths, options=replace(CONT, controller=name),
                           disturbance=NO_DISTURBANCE, record_interval=CONT.dt)
            for name in ("chwa", "dixon")}
    early = {n: np.array([total_variation(v[r.time <= 5.0]) for v in r["v"]])
             for n, r in runs.items()}
    late = {n: chattering_index(r, after=20.0) for n, r in runs.items()}
    ratio = early["dixon"] / early["chwa"]
    checks = {"continuous, $f = 0$: the paper's law converges on the line, the circle "
              "and the path toward the origin":
              bool(CONVERGED.met(runs["chwa"].summary()).all()),
              "TV of $v$ over the first 5 s: [9] (our reconstruction) at least 1.5 times "
              "the paper's law's on all three": bool((ratio >= 1.5).all()),
              "chattering index over the last 10 s below $10^{-2}$ s$^{-1}$ for both":
              bool(max(late["chwa"].max(), late["dixon"].max()) < 1e-2)}
    c = list(checks.values())
    if c[0] and c[1]:
        verdict = ("holds in the transient, against our reconstruction of [9]; "
                   + ("neither vibrates afterwards" if c[2] else "[9] keeps vibrating"))
    else:
        verdict = "fails against our reconstruction of [9]"
    return Claim("vibration", "velocities do not vibrate as in [9] (line, circle, path "
                 "toward the origin)", "comparison-verdict", checks, verdict,
                 {"TV ratio [9] / paper, first 5 s": [float(x) for x in ratio]})


def _remark1(S):
    from ..laws.sliding import position_control
    from ..base.enums import Mode
    from ..sim.packing import kernel_options, law_gains
    from ..sim.params import Gains

    par = law_gains(Gains())
    ref = (25.0, np.pi / 2, 0.0, 4.0, 0.0)

    def size(rho):
        o = kernel_options(Options(rho_eps=1e-12))
        return np.hypot(*position_control(rho, 0.4, -0.2, 1.5, 0.3, *ref, par, o,
                                          Mode.POSITION)[:2])

    slope = float(np.log10(size(1e-5) / size(1e-3)) / -2.0)
    sc6 = scenario(6)
    six = [Case(sc6.reference, replace(sc6.robot, phi=p))
           for p in np.linspace(-np.pi, np.pi, 8, endpoint=False)]
    peak = simulate(six, disturbance=NO_DISTURBANCE, record_interval=None).summary()
    spread = float(peak["peak_u1"].max() / peak["peak_u1"].min())
    checks = {"Scenario 6 (robot at the origin) converges, regularised law":
              bool(S.loc["Scenario 6", "position_error"] < CONVERGED.distance),
              "the law's $|u|$ stays bounded as $\\rho_c \\to 0$ ($\\rho_\\varepsilon \\to 0$)":
              slope > -0.5,
              "Scenario 6's peak $|u_1|$ independent of the arbitrary $\\phi_c(0)$ "
              "(within a factor 2)": spread < 2.0}
    c = list(checks.values())
    if all(c):
        verdict = "holds"
    elif c[0]:
        verdict = ("$s$ is finite at the origin, but the law grows like $1/\\rho_c$; "
                   "Scenario 6 converges through the regularisation, its peak input "
                   f"varying {spread:.0f}-fold with $\\phi_c(0)$")
    else:
        verdict = "fails"
    return Claim("remark1", "Remark 1: no singularity at the origin; Scenario 6 starts "
                 "there", "surfaces-remark1-law", checks, verdict,
                 {"log-log slope of |u|": slope, "peak u1 spread": spread})


def _remark2():
    checks = {"saturation, Gaussian: errors within their first-30 s envelope for 120 s":
              all(stays_bounded(Options(), Disturbance()).values()),
              "saturation, worst case at the bound: the same":
              all(stays_bounded(Options(), Disturbance(kind="worst")).values()),
              "signum, Gaussian: the same":
              all(stays_bounded(Options(signum="sign"), Disturbance()).values())}
    c = list(checks.values())
    verdict = ("holds over 120 s; the signum version does not stay bounded"
               if c[0] and c[1] and not c[2] else "holds" if all(c) else "fails")
    return Claim("remark2", "Remark 2: with saturation, bounded errors",
                 "theorem1-remark2", checks, verdict)


def _remark3(six, S):
    margin = remark3_margin(six)
    checks = {"runs pass within 0.01 rad of $|\\phi_c - \\theta_c| = \\pi/2$":
              margin < 0.01,
              "all six converge": bool((S.status == "ok").all())}
    return Claim("remark3", "Remark 3: no constraint on $|\\phi_c - \\theta_c|$ as in "
                 "{cite:t}`yang1999`", "scenarios-remark3", checks,
                 "holds" if all(checks.values()) else "fails",
                 {"smallest | |phi_c - theta_c| - pi/2 | (rad)": margin})


def _scenario4(six):
    ev = follows_negative_speed(six, 3)
    checks = {"after the transient, $v_c$ stays within the tolerance of $v_r = -12$ m/s":
              bool(ev["holds"])}
    return Claim("scenario4", "Scenario 4: $v_c$ follows the negative $v_r$",
                 "scenarios-4", checks, "holds" if ev["holds"] else "fails", ev)


def _scenario5(six):
    import pandas as pd

    toward = pd.DataFrame(simulate([scenario5_toward_origin()] * 5, seed=list(range(5)),
                                   record_interval=None).summary_records())
    checks = {"as printed, $\\rho_r$ decreases at some time":
              not bool(np.all(np.diff(six["rho_r"][4]) > 0)),
              "with $\\theta_r(0)$ turned by $\\pi$: 5 seeds end within 1 cm":
              bool((toward.position_error < 0.01).all())}
    c = list(checks.values())
    verdict = ("holds" if c[0] else
               "fails as printed (the reference recedes); holds with $\\theta_r(0)$ turned "
               "by $\\pi$" if c[1] else "fails")
    return Claim("scenario5", "Scenario 5: a path toward the origin", "scenarios-5",
                 checks, verdict,
                 {"largest final distance, toward the origin (m)":
                  float(toward.position_error.max())})


def _region(maps):
    line, far = maps["line"], maps["far-line"]
    checks = {"continuous time, line map: at least 95 % of starts converge":
              line["converged"] >= 0.95,
              "failures concentrated near the origin (a larger failing share within 5 m)":
              line["failed near the origin"] > line["failed farther out"],
              "the same line 50 m from the origin: at least 99 % converge":
              far["converged"] >= 0.99}
    c = list(checks.values())
    if all(c[:2]):
        verdict = "holds"
    else:
        verdict = (f"fails in continuous time: {line['converged']:.0%} of the line map "
                   "converges, and the failing starts are not closer to the origin")
        if c[2]:
            verdict += (f"; the same line 50 m away converges from {far['converged']:.0%}, "
                        "so the failures come from the reference's passage near the origin")
    return Claim("region", "convergence from any initial posture but a small region around "
                 "the origin", "region-verdict", checks, verdict,
                 {"line map converged": line["converged"],
                  "far-line map converged": far["converged"]})


def _large_errors():
    postures = random_postures(200, seed=2004)
    ref = scenario(1).reference
    share = {}
    for name, opt in (("continuous", replace(CONT, early_exit=2.0)),
                      ("sampled", Options(early_exit=2.0))):
        share[name] = initial_posture_study(ref, postures, options=opt, seed=7,
                                            label="mc")["converged"]
    checks = {"continuous time: all of 200 random postures converge":
              share["continuous"] == 1.0,
              "continuous time: at least 80 % converge": share["continuous"] >= 0.8,
              "sampled 1 ms: at least as many as in continuous time":
              share["sampled"] >= share["continuous"]}
    c = list(checks.values())
    verdict = ("holds" if c[0] else
               f"holds for {share['continuous']:.0%} of 200 random postures in "
               f"continuous time ({share['sampled']:.0%} for the 1 kHz controller), "
               "not all" if c[1] else "fails")
    return Claim("large", "large initial errors are tolerated", "beyond-large", checks,
                 verdict, {"continuous": share["continuous"], "sampled": share["sampled"]})


def _disturbances():
    kinds = {"constant": Disturbance(kind="constant"),
             "worst": Disturbance(kind="worst"),
             "sine": Disturbance(kind="sine")}
    status, met = {}, {}
    for name, d in kinds.items():
        res, ok = _converged(CONT, d)
        status[name], met[name] = all(s == "ok" for s in res.status), int(ok.sum())
    checks = {"bounded classes at $f_m = 0.5$: no run diverges": all(status.values()),
              "bounded classes at $f_m = 0.5$: all six meet 5 cm / 0.02 rad":
              all(m == 6 for m in met.values())}
    c = list(checks.values())
    verdict = ("holds" if all(c) else
               "bounded, but not to the paper's accuracy: "
               + ", ".join(f"{k} {v} of 6" for k, v in met.items()) if c[0] else "fails")
    return Claim("disturbances", "bounded disturbances are tolerated (Assumption 1)",
                 "beyond-disturbances", checks, verdict, met)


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
    from .regions import map_verdict, region_map

    six = simulate(scenarios(), seed=seed, record_interval=0.01)
    S = _summary(six)
    maps = {name: map_verdict(region_map(name, n=16, options=CONT))
            for name in ("line", "far-line")}
    return [_theorem1(maps), _heading(S), _n_surface(S), _heading_mode(), _chattering(),
            _remark1(S), _remark2(), _remark3(six, S), _scenario4(six), _scenario5(six),
            _region(maps), _large_errors(), _disturbances(), _vibration()]


def ledger_table(claims: list[Claim]) -> str:
    """The ledger as a MyST Markdown table: claim, verdict, the checks, and a link to the
    section with the evidence.

    Parameters
    ----------
    claims : list of Claim
        From :func:`ledger`.

    Returns
    -------
    str
    """
    rows = ["| claim | verdict | checks (✓ true, ✗ false) | evidence |",
            "|---|---|---|---|"]
    for c in claims:
        checks = "<br>".join(f"{'✓' if ok else '✗'} {name}" for name, ok in c.checks.items())
        rows.append(f"| {c.claim} | {c.verdict} | {checks} | {{ref}}`{c.section}` |")
    return "\n".join(rows)
