"""The paper's claims, each decided by checks that can fail.

A :class:`Claim` carries the named checks it ran (each a statement about a stated system
that this build's numbers make true or false), the evidence behind them, and a verdict
that a rule *computes* from the checks' outcomes: no verdict is typed in beside its
evidence.  A rule reads its checks by name (:class:`Checks`), never by position, so the
order in which a claim lists them is only the ledger's order; each threshold is one
constant, which both the check's sentence and its comparison use.

The rules.  A claim about every start ("from any initial posture") holds only if every
start of its map converges (:data:`LINE_SHARE` is 1): a share short of all is reported
as the share, never as "holds".  A start whose run stalled is *undetermined* and is
counted apart, neither as converging nor as failing.  A verdict names the runs it rests
on when they are few, and states no cause that none of its checks tested.

"Check" here means a claim check, a statement and its outcome; not an argument check
(:mod:`polarsmc.base.validation`), :meth:`polarsmc.sim.params.Repaired.check` or
:func:`polarsmc.oracles.symbolic.check_position_law`.  :func:`ledger` runs them all; the
book's introduction tabulates the verdicts and links each claim to the section with its
evidence, and each chapter examines one claim at length.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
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
from .store import stored

__all__ = ["Claim", "Checks", "RULES", "ledger", "ledger_table"]

NO_DISTURBANCE = Disturbance(kind="none")
CONT = Options(system="continuous")

#: The thresholds of the checks, each written once (the sentences are formatted from them).
LINE_SHARE = 1.0        #: share of the line map's starts that must converge (all)
FAR_SHARE = 1.0         #: the same for the line 50 m from the origin
NEAR = 5.0              #: "near the origin" for a robot's start (m), as map_verdict's
LARGE_SHARE = 0.8       #: share of the random postures, the weaker check
N_POSTURES = 200        #: random postures of the large-errors claim
N_SEEDS = 10            #: seeds of Scenario 2 in the heading-mode claim
N_TOWARD = 5            #: seeds of the path toward the origin
NEAR_PI = 0.01          #: |theta_e| within this of pi counts as the saddle's pi (rad)
TOWARD_DISTANCE = 0.01  #: final distance on the path toward the origin (m)
TV_SAT = 1e-2           #: TV of v_c with the saturation, below (m/s)
TV_SIGN = 10.0          #: TV of v_c with the signum, above (m/s)
TV_RATIO = 1.5          #: [9]'s early TV over the paper's law's, at least
CHATTER_DECADE = -2     #: chattering index below 10**CHATTER_DECADE (1/s)
PEAK_SPREAD = 2.0       #: factor within which Scenario 6's peak |u1| may vary with phi_c(0)
REMARK3_MARGIN = 0.01   #: "passes within" this of |phi_c - theta_c| = pi/2 (rad)


def _pct(share: float) -> str:
    return f"{100 * share:g} %"


def _cm(metres: float) -> str:
    return f"{100 * metres:g} cm"


def _starts(share: float) -> str:
    """The sentence of a share threshold: "every start converges" at 1."""
    return ("every start converges" if share >= 1.0 else
            f"at least {_pct(share)} of starts converge")


def _map_evidence(name: str, m: dict) -> dict:
    """A map's numbers for a verdict (:func:`~polarsmc.studies.regions.map_verdict`'s;
    a number missing from ``m`` is NaN)."""
    return {f"{name} {k}": m.get(k, np.nan) for k in ("converged", "failed", "undetermined",
                                                       "runs")}


def _outcome(ev: dict, name: str) -> str:
    """A map's outcome in words: how many starts converge, fail, are undetermined."""
    return (f"{ev[name + ' converged']:.1%} of its {ev[name + ' runs']:.0f} starts "
            f"converge, {ev[name + ' failed']:.1%} are shown not to and "
            f"{ev[name + ' undetermined']:.0f} are undetermined (stalled)")


class Checks(Mapping):
    """A claim's checks, each under a name that its verdict rule reads.

    A check here (a claim check) is a statement about a stated system and whether this
    build's numbers make it true.  As a mapping, a :class:`Checks` goes from each
    statement to its outcome, in the order given (the ledger's); a rule reads an outcome
    by name, as an attribute, so the order changes no verdict, and a name that is not
    there raises :exc:`AttributeError` instead of reading another check.

    Parameters
    ----------
    **named : tuple of (str, bool)
        Name -> (statement, outcome).

    Examples
    --------
    >>> c = Checks(small=("x < 1", 0.5 < 1), big=("x > 2", 0.5 > 2))
    >>> c.small, c.big, list(c.values())
    (True, False, [True, False])
    >>> c.huge
    Traceback (most recent call last):
    ...
    AttributeError: no check named 'huge'; the checks are ('small', 'big')
    """

    def __init__(self, **named):
        clash = [n for n in named if hasattr(Mapping, n) or n.startswith("_")]
        if clash:
            raise ValueError(f"check names must not shadow the mapping's methods: {clash}")
        self._named = {n: (str(text), bool(ok)) for n, (text, ok) in named.items()}
        self._by_text = {text: ok for text, ok in self._named.values()}
        if len(self._by_text) != len(self._named):
            raise ValueError("two checks share a statement")

    def __getattr__(self, name):
        if name.startswith("_"):
            raise AttributeError(name)
        try:
            return self._named[name][1]
        except KeyError:
            raise AttributeError(f"no check named {name!r}; the checks are "
                                 f"{self.names}") from None

    @property
    def names(self) -> tuple[str, ...]:
        """The checks' names, in order."""
        return tuple(self._named)

    def reordered(self, names) -> Checks:
        """The same checks in the order of ``names`` (all of them, each once)."""
        if sorted(names) != sorted(self._named):
            raise ValueError(f"{names} is not an order of {self.names}")
        return Checks(**{n: self._named[n] for n in names})

    def __getitem__(self, text) -> bool:
        return self._by_text[text]

    def __iter__(self):
        return iter(self._by_text)

    def __len__(self) -> int:
        return len(self._by_text)

    def __repr__(self) -> str:
        return f"Checks({', '.join(f'{n}={ok}' for n, (_, ok) in self._named.items())})"


@dataclass(frozen=True)
class _Rule:
    names: tuple[str, ...]                  #: the checks the claim must run
    decide: Callable[[Checks, dict], str]   #: (checks, evidence) -> verdict
    shown: tuple[str, ...] = ()             #: of ``names``, those the verdict ignores


#: Claim key -> its verdict rule: the names of the checks the claim runs and the
#: function of the checks and the claim's evidence that returns the verdict.
RULES: dict[str, _Rule] = {}


def _rule(key: str, *names: str, shown: tuple[str, ...] = ()):
    def register(decide):
        RULES[key] = _Rule(names, decide, shown)
        return decide
    return register


def _all_hold(key: str, *names: str) -> None:
    """Register the rule "holds if every check is true, else fails" for ``key``."""
    def decide(c: Checks, ev: dict) -> str:
        return "holds" if all(getattr(c, n) for n in names) else "fails"
    _rule(key, *names)(decide)


def _claim(key: str, claim: str, section: str, checks: Checks, evidence: dict) -> Claim:
    """The :class:`Claim` whose verdict :data:`RULES` computes from ``checks``."""
    rule = RULES[key]
    if set(checks.names) != set(rule.names):
        raise ValueError(f"claim {key!r} ran the checks {checks.names}; its rule reads "
                         f"{rule.names}")
    return Claim(key, claim, section, checks, rule.decide(checks, evidence), evidence)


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
    checks : Checks
        Each check's statement and whether this build's numbers make it true, under the
        name its rule reads (:data:`RULES`).
    verdict : str
        Computed from ``checks`` by the claim's rule.
    evidence : dict
        The numbers the checks rest on.
    """

    key: str
    claim: str
    section: str
    checks: Checks
    verdict: str
    evidence: dict = field(default_factory=dict)


def _summary(result):
    return result.summary().set_index("label")


def _converged(options, disturbance=NO_DISTURBANCE, cases=None):
    res = simulate(scenarios() if cases is None else cases, options=options,
                   disturbance=disturbance, record_interval=None, seed=0)
    return res, CONVERGED.met(_summary(res)).to_numpy()


@_rule("theorem1", "sampled", "continuous", "exact", "line_map")
def _theorem1_verdict(c: Checks, ev: dict) -> str:
    if c.sampled and c.continuous and c.exact and c.line_map:
        return "holds"
    if c.sampled and c.continuous and not c.exact:
        verdict = ("the scenarios converge only under the kinematic reading, which the "
                   "proof does not cover; ")
        return verdict + ("and from every start of the line map" if c.line_map else
                          f"and on the line map {_outcome(ev, 'line map')}")
    return "fails"


def _theorem1(maps):
    line = maps["line"]["converged"]
    checks = Checks(
        sampled=("kinematic reading, sampled 1 ms: all six converge",
                 _converged(Options())[1].all()),
        continuous=("kinematic reading, continuous time: all six converge",
                    _converged(CONT)[1].all()),
        exact=("exact reading (20) as printed, continuous time: all six converge",
               _converged(replace(CONT, derivative="exact"))[1].all()),
        line_map=(f"continuous time, line map: {_starts(LINE_SHARE)}", line >= LINE_SHARE))
    return _claim("theorem1", "Theorem 1: $\\rho_e, \\phi_e \\to 0$",
                  "theorem1-lyapunov", checks,
                  _map_evidence("line map", maps["line"]))


#: The heading errors theta_e(0) of the saddle starts (rad): beside pi on either side.
SADDLE_STARTS = (np.pi - 0.01, np.pi + 0.01)


def _on_reference(v_r, n_surface=True, theta_e0=SADDLE_STARTS[0]):
    """A robot on a straight reference with theta_e(0) = ``theta_e0`` (near the saddle)."""
    ref = Reference.constant(Posture(20.0, 0.0, 0.5 * np.pi), v_r, 0.0)
    case = Case(ref, Posture(20.0, 0.0, 0.5 * np.pi + theta_e0), label="saddle")
    r = simulate(case, switching=Switching(n_surface=n_surface), duration=30.0,
                 disturbance=NO_DISTURBANCE, record_interval=None)
    return float(r.summary()["heading_error"].iloc[0])


@_rule("heading", "forward", "saddle")
def _heading_verdict(c: Checks, ev: dict) -> str:
    if c.forward and c.saddle:
        return (f"holds in the {len(SADDLE_STARTS) + 4} runs checked (Scenarios 1, 3, 5, 6 "
                "and starts beside the saddle $\\theta_e = \\pi$), not shown for every "
                "start")
    return "fails"


def _heading(S):
    forward = ["Scenario 1", "Scenario 3", "Scenario 5", "Scenario 6"]
    h = S.loc[forward, "heading_error"].abs()
    saddle = max(abs(_on_reference(5.0, theta_e0=t)) for t in SADDLE_STARTS)
    checks = Checks(
        forward=(f"final $|\\theta_e| < {CONVERGED.heading:g}$ rad in Scenarios 1, 3, 5, 6",
                 (h < CONVERGED.heading).all()),
        saddle=("from $\\theta_e(0) = \\pi \\mp 0.01$ on a $v_r = 5$ line: final "
                f"$|\\theta_e| < {CONVERGED.heading:g}$ rad", saddle < CONVERGED.heading))
    return _claim("heading", "$\\theta_e \\to 0$ for $v_r \\ge 0$ (analysis of (31))",
                  "heading-saddle", checks,
                  {"largest final |theta_e| (rad)": float(h.max()),
                   "largest final |theta_e| from the saddle (rad)": saddle})


@_rule("nsurface", "without_n", "with_n")
def _n_surface_verdict(c: Checks, ev: dict) -> str:
    return ("holds in Scenario 4, the one run of each surface checked"
            if c.without_n and c.with_n else "fails")



def _n_surface(S):
    no_n = simulate(scenario(4), switching=Switching(n_surface=False),
                    record_interval=None).summary_records()[0]
    checks = Checks(
        without_n=("Scenario 4 with (17): final $|\\theta_e|$ within "
                   f"{NEAR_PI:g} rad of $\\pi$",
                   abs(abs(no_n["heading_error"]) - np.pi) < NEAR_PI),
        with_n=(f"Scenario 4 with (32): final $|\\theta_e| < {CONVERGED.heading:g}$ rad",
                abs(S.loc["Scenario 4", "heading_error"]) < CONVERGED.heading))
    return _claim("nsurface", "for $v_r < 0$: (17) gives $\\theta_e \\to \\pi$, "
                  "the $N$-surface (32) gives $\\theta_e \\to 0$", "heading-saddle", checks,
                  {"final theta_e with (17) (rad)": no_n["heading_error"]})


@_rule("headingmode", "literal", "braking")
def _heading_mode_verdict(c: Checks, ev: dict) -> str:
    if c.literal and c.braking:
        return "holds"
    if c.braking:
        return (f"holds only with our braking change to (35) (literal: "
                f"{ev['seeds converged, literal (35)']} of {N_SEEDS})")
    return "fails"


def _heading_mode():
    out = {}
    for brake in (False, True):
        res = simulate([scenario(2)] * N_SEEDS, seed=list(range(N_SEEDS)),
                       switching=Switching(brake=brake), record_interval=None)
        out[brake] = int(AT_POINT.met(res.summary()).sum())
    at = f"within {_cm(AT_POINT.distance)} and {AT_POINT.heading:g} rad"
    checks = Checks(
        literal=(f"literal (35): {N_SEEDS} of {N_SEEDS} seeds {at}", out[False] == N_SEEDS),
        braking=(f"braking heading mode: {N_SEEDS} of {N_SEEDS} seeds",
                 out[True] == N_SEEDS))
    return _claim("headingmode", "heading control at a fixed point after position control "
                  "(Table I, Fig. 2)", "heading-table1", checks,
                  {"seeds converged, literal (35)": out[False],
                   "seeds converged, braking": out[True]})


@_rule("chattering", "saturation", "signum")
def _chattering_verdict(c: Checks, ev: dict) -> str:
    return ("holds in Scenario 4 without disturbance; the signum version chatters"
            if c.saturation and c.signum else "fails")


def _chattering():
    tv = {}
    for signum in ("sat", "sign"):
        r = simulate(scenario(4), options=Options(signum=signum), disturbance=NO_DISTURBANCE,
                     record_interval=1e-3)
        tv[signum] = total_variation(r["v"][0][r.time >= 10])
    checks = Checks(
        saturation=("saturation, $f = 0$: TV of $v_c$ over the last 20 s below "
                    f"{TV_SAT:g} m/s", tv["sat"] < TV_SAT),
        signum=(f"signum, $f = 0$: TV of $v_c$ above {TV_SIGN:g} m/s", tv["sign"] > TV_SIGN))
    return _claim("chattering", "no chattering with saturation (Section IV)",
                  "repro-chattering", checks,
                  {"TV of v, last 20 s, saturation": tv["sat"], "... signum": tv["sign"]})


@_rule("vibration", "converges", "transient", "afterwards")
def _vibration_verdict(c: Checks, ev: dict) -> str:
    if c.converges and c.transient:
        return ("holds in the transient, against our reconstruction of [9]; "
                + ("neither vibrates afterwards" if c.afterwards else "[9] keeps vibrating"))
    return "fails against our reconstruction of [9]"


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
    checks = Checks(
        converges=("continuous, $f = 0$: the paper's law converges on the line, the circle "
                   "and the path toward the origin", CONVERGED.met(runs["chwa"].summary()).all()),
        transient=("TV of $v$ over the first 5 s: [9] (our reconstruction) at least "
                   f"{TV_RATIO:g} times the paper's law's on all three",
                   (ratio >= TV_RATIO).all()),
        afterwards=("chattering index over the last 10 s below "
                    f"$10^{{{CHATTER_DECADE}}}$ s$^{{-1}}$ for both",
                    max(late["chwa"].max(), late["dixon"].max()) < 10.0 ** CHATTER_DECADE))
    return _claim("vibration", "velocities do not vibrate as in [9] (line, circle, path "
                  "toward the origin)", "comparison-verdict", checks,
                  {"TV ratio [9] / paper, first 5 s": [float(x) for x in ratio]})


@_rule("remark1", "scenario6", "bounded", "independent")
def _remark1_verdict(c: Checks, ev: dict) -> str:
    if c.scenario6 and c.bounded and c.independent:
        return "holds"
    if not c.scenario6:
        return "fails: Scenario 6 does not converge"
    parts = ["Scenario 6 converges with the regularised law"]
    if not c.bounded:
        parts.append("but the law's $|u|$ grows as $\\rho_c \\to 0$ (log-log slope "
                     f"{ev['log-log slope of |u|']:.2f} without the regularisation)")
    if not c.independent:
        parts.append(f"its peak $|u_1|$ varies {ev['peak u1 spread']:.1f}-fold with the "
                     "arbitrary $\\phi_c(0)$")
    return "; ".join(parts)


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
    checks = Checks(
        scenario6=("Scenario 6 (robot at the origin) converges, regularised law",
                   S.loc["Scenario 6", "position_error"] < CONVERGED.distance),
        bounded=("the law's $|u|$ stays bounded as $\\rho_c \\to 0$ "
                 "($\\rho_\\varepsilon \\to 0$)", slope > -0.5),
        independent=("Scenario 6's peak $|u_1|$ independent of the arbitrary $\\phi_c(0)$ "
                     f"(within a factor {PEAK_SPREAD:g})", spread < PEAK_SPREAD))
    return _claim("remark1", "Remark 1: no singularity at the origin; Scenario 6 starts "
                  "there", "surfaces-remark1-law", checks,
                  {"log-log slope of |u|": slope, "peak u1 spread": spread})


@_rule("remark2", "gaussian", "worst", "signum")
def _remark2_verdict(c: Checks, ev: dict) -> str:
    if c.gaussian and c.worst and not c.signum:
        return "holds over 120 s; the signum version does not stay bounded"
    return "holds" if c.gaussian and c.worst and c.signum else "fails"


def _remark2():
    checks = Checks(
        gaussian=("saturation, Gaussian: errors within their first-30 s envelope for 120 s",
                  all(stays_bounded(Options(), Disturbance()).values())),
        worst=("saturation, worst case at the bound: the same",
               all(stays_bounded(Options(), Disturbance(kind="worst")).values())),
        signum=("signum, Gaussian: the same",
                all(stays_bounded(Options(signum="sign"), Disturbance()).values())))
    return _claim("remark2", "Remark 2: with saturation, bounded errors",
                  "theorem1-remark2", checks, {})


@_rule("remark3", "passes_near", "converge")
def _remark3_verdict(c: Checks, ev: dict) -> str:
    if c.passes_near and c.converge:
        return ("holds in the six scenarios: they pass within "
                f"{ev['smallest | |phi_c - theta_c| - pi/2 | (rad)']:.1e} rad of "
                "$|\\phi_c - \\theta_c| = \\pi/2$ and converge")
    if c.passes_near:
        return "fails: a scenario that passes near $\\pi/2$ does not converge"
    return ("not tested: no scenario passes within "
            f"{REMARK3_MARGIN:g} rad of $|\\phi_c - \\theta_c| = \\pi/2$")



def _remark3(six, S):
    margin = remark3_margin(six)
    checks = Checks(
        passes_near=(f"runs pass within {REMARK3_MARGIN:g} rad of "
                     "$|\\phi_c - \\theta_c| = \\pi/2$", margin < REMARK3_MARGIN),
        converge=(f"all six end within {_cm(CONVERGED.distance)} and {CONVERGED.heading:g} "
                  "rad", CONVERGED.met(S).all()))
    return _claim("remark3", "Remark 3: no constraint on $|\\phi_c - \\theta_c|$ as in "
                  "{cite:t}`yang1999`", "intro-remark3", checks,
                  {"smallest | |phi_c - theta_c| - pi/2 | (rad)": margin})


_all_hold("scenario4", "follows")


def _scenario4(six):
    ev = follows_negative_speed(six, 3)
    checks = Checks(follows=("after the transient, $v_c$ stays within the tolerance of "
                             "$v_r = -12$ m/s", ev["holds"]))
    return _claim("scenario4", "Scenario 4: $v_c$ follows the negative $v_r$",
                  "scenarios-4", checks, ev)


@_rule("scenario5", "as_printed", "turned")
def _scenario5_verdict(c: Checks, ev: dict) -> str:
    if c.as_printed:
        return "holds"
    return ("fails as printed (the reference recedes); holds with $\\theta_r(0)$ turned "
            "by $\\pi$" if c.turned else "fails")


def _scenario5(six):
    toward = simulate([scenario5_toward_origin()] * N_TOWARD, seed=list(range(N_TOWARD)),
                      record_interval=None).summary()
    checks = Checks(
        as_printed=("as printed, $\\rho_r$ decreases at some time",
                    not bool(np.all(np.diff(six["rho_r"][4]) > 0))),
        turned=(f"with $\\theta_r(0)$ turned by $\\pi$: {N_TOWARD} seeds end within "
                f"{_cm(TOWARD_DISTANCE)}", (toward.position_error < TOWARD_DISTANCE).all()))
    return _claim("scenario5", "Scenario 5: a path toward the origin", "scenarios-5",
                  checks, {"largest final distance, toward the origin (m)":
                           float(toward.position_error.max())})


@_rule("region", "line_map", "near_origin", "far_line")
def _region_verdict(c: Checks, ev: dict) -> str:
    if c.line_map:
        return "holds: every start of the line map converges"
    line = _outcome(ev, "line map")
    if c.near_origin:
        return (f"holds with the exception read as the robot's: on the line map {line}, "
                f"and every start shown to fail begins within {NEAR:g} m of the origin")
    verdict = (f"fails in continuous time: on the line map {line}, some of those shown to "
               f"fail beginning farther than {NEAR:g} m from the origin")
    if c.far_line:
        return verdict + "; on a line that stays 50 m from the origin every start converges"
    return verdict + f"; on a line 50 m from the origin {_outcome(ev, 'far-line map')}"


def _region(maps):
    line, far = maps["line"], maps["far-line"]
    checks = Checks(
        line_map=(f"continuous time, line map: {_starts(LINE_SHARE)}",
                  line["converged"] >= LINE_SHARE),
        near_origin=(f"line map: every start shown to fail begins within {NEAR:g} m of the "
                     "origin", line["failed farther out"] == 0),
        far_line=(f"the same line 50 m from the origin: {_starts(FAR_SHARE)}",
                  far["converged"] >= FAR_SHARE))
    return _claim("region", "convergence from any initial posture but a small region around "
                  "the origin", "region-verdict", checks,
                  {**_map_evidence("line map", line), **_map_evidence("far-line map", far)})


@_rule("velocity", "every_start", "at_least_paper", "none_lost", "six")
def _velocity_verdict(c: Checks, ev: dict) -> str:
    worst = ev["velocity worst map"]
    if c.every_start and c.six:
        return ("holds: every start of the four headline maps and all six scenarios "
                "converge")
    if c.at_least_paper and c.none_lost and c.six:
        return (f"holds on the six scenarios; on every map at least as many starts "
                f"converge as under the paper's law, and none diverges or stalls; the "
                f"lowest share, {ev['velocity worst share']:.2%} on the {worst} map, "
                f"leaves runs not settled by the horizon")
    missed = {"at_least_paper": "on a map fewer starts converge than under the paper's law",
              "none_lost": "a run of the maps diverges, stalls or stops singular",
              "six": "a scenario ends outside the tolerance"}
    return "fails: " + "; ".join(text for name, text in missed.items()
                                 if not getattr(c, name))


def _velocity(paper_maps: dict, velocity_maps: dict, six_converged: bool):
    worst = min(velocity_maps, key=lambda m: velocity_maps[m]["converged"])
    lost = sum(velocity_maps[m][k] for m in velocity_maps
               for k in ("diverged", "stalled", "singular"))
    checks = Checks(
        every_start=("continuous time, the four headline maps: every start converges",
                     all(m["converged"] >= 1.0 for m in velocity_maps.values())),
        at_least_paper=("on each map at least the paper's law's share converges",
                        all(velocity_maps[m]["converged"] >= paper_maps[m]["converged"]
                            for m in velocity_maps)),
        none_lost=("no run of the maps diverges, stalls or stops singular", lost == 0),
        six=(f"the six scenarios (1 ms, Gaussian f) end within "
             f"{_cm(CONVERGED.distance)} / {CONVERGED.heading:g} rad", six_converged))
    return _claim("velocity", "beyond the paper: a sliding surface on the velocity errors "
                  "(chapter 14) converges where the paper's law does", "velocity-maps",
                  checks, {"velocity worst map": worst,
                           "velocity worst share": velocity_maps[worst]["converged"]})


@_rule("large", "all_converge", "most_converge", "sampled", shown=("sampled",))
def _large_verdict(c: Checks, ev: dict) -> str:
    if c.all_converge:
        return "holds"
    return (f"holds for {ev['continuous']:.0%} of {N_POSTURES} random postures in "
            f"continuous time ({ev['sampled']:.0%} for the 1 kHz controller), "
            "not all" if c.most_converge else "fails")


def _large_errors():
    postures = random_postures(N_POSTURES, seed=2004)
    ref = scenario(1).reference
    share = {}
    for name, opt in (("continuous", replace(CONT, early_exit=2.0)),
                      ("sampled", Options(early_exit=2.0))):
        share[name] = initial_posture_study(ref, postures, options=opt, seed=7,
                                            label="mc")["converged"]
    checks = Checks(
        all_converge=(f"continuous time: all of {N_POSTURES} random postures converge",
                      share["continuous"] == 1.0),
        most_converge=(f"continuous time: at least {_pct(LARGE_SHARE)} converge",
                       share["continuous"] >= LARGE_SHARE),
        sampled=("sampled 1 ms: at least as many as in continuous time",
                 share["sampled"] >= share["continuous"]))
    return _claim("large", "large initial errors are tolerated", "beyond-large", checks,
                  {"continuous": share["continuous"], "sampled": share["sampled"]})


@_rule("disturbances", "bounded", "accurate")
def _disturbances_verdict(c: Checks, met: dict) -> str:
    if c.bounded and c.accurate:
        return "holds"
    return (f"bounded, but not all within the book's tolerance ({_cm(CONVERGED.distance)}, "
            f"{CONVERGED.heading:g} rad): "
            + ", ".join(f"{k} {v} of 6" for k, v in met.items()) if c.bounded else "fails")


def _disturbances():
    kinds = {"constant": Disturbance(kind="constant"),
             "worst": Disturbance(kind="worst"),
             "sine": Disturbance(kind="sine")}
    status, met = {}, {}
    for name, d in kinds.items():
        res, ok = _converged(CONT, d)
        status[name], met[name] = all(s == "ok" for s in res.status), int(ok.sum())
    at = f"$f_m = {Disturbance().bound:g}$"
    checks = Checks(
        bounded=(f"bounded classes at {at}: no run diverges", all(status.values())),
        accurate=(f"bounded classes at {at}: all six meet {_cm(CONVERGED.distance)} / "
                  f"{CONVERGED.heading:g} rad", all(m == 6 for m in met.values())))
    return _claim("disturbances", "bounded disturbances are tolerated (Assumption 1)",
                  "beyond-disturbances", checks, met)


@stored("ledger")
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
    from .regions import MAPS, headline_map, map_verdict

    six = simulate(scenarios(), seed=seed, record_interval=0.01)
    S = _summary(six)
    # the headline maps (continuous time), which the region chapter shares
    maps = {name: map_verdict(headline_map(name, "chwa", "continuous"), near=NEAR)
            for name in ("line", "far-line")}
    every = {name: map_verdict(headline_map(name, "chwa", "continuous"), near=NEAR)
             for name in MAPS}
    proved = {name: map_verdict(headline_map(name, "velocity", "continuous"), near=NEAR)
              for name in MAPS}
    fast = simulate(scenarios(), options=Options(controller="velocity"), seed=seed)
    return [_theorem1(maps), _heading(S), _n_surface(S), _heading_mode(), _chattering(),
            _remark1(S), _remark2(), _remark3(six, S), _scenario4(six), _scenario5(six),
            _region(maps), _large_errors(), _disturbances(), _vibration(),
            _velocity(every, proved, bool(CONVERGED.met(fast.summary()).all()))]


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
        checks = "<br>".join(f"{'✓' if ok else '✗'} {_cell(name)}"
                             for name, ok in c.checks.items())
        rows.append(f"| {_cell(c.claim)} | {_cell(c.verdict)} | {checks} "
                    f"| {{ref}}`{c.section}` |")
    return "\n".join(rows)


def _cell(text: str) -> str:
    r"""``text`` made safe for a cell of a Markdown table, where a ``|`` ends the cell
    even inside math: in math (between ``$`` signs) it becomes ``\vert``, the same
    symbol, and in prose it is escaped.

    >>> print(_cell("final $|\\theta_e| < 1$ rad | or not"))
    final $\vert \theta_e\vert  < 1$ rad \| or not
    """
    parts = text.split("$")
    return "$".join(part.replace("|", "\\vert ") if i % 2 else part.replace("|", "\\|")
                    for i, part in enumerate(parts))
