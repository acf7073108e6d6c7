"""One vocabulary (issue 17): each discrete option's names, each default and each
tolerance are written once, and everything that offers or reads them derives from there."""

from __future__ import annotations

import argparse
import collections
import functools
import itertools

import pytest

from polarsmc.base import enums
from polarsmc.outputs import cli
from polarsmc.sim import params as P
from polarsmc.studies import claims


def _flags(command):
    """``{dest: action}`` of one sub-command of the CLI's parser."""
    sub = next(a for a in cli._parser()._actions
               if isinstance(a, argparse._SubParsersAction))
    return {a.dest: a for a in sub.choices[command]._actions}


OPTION_ENUMS = {"derivative": enums.Derivative, "controller": enums.Controller,
                "system": enums.System}


@pytest.mark.parametrize("command", ["run", "sweep"])
def test_cli_choices_are_the_enums_names(command):
    flags = _flags(command)
    for dest, enum in OPTION_ENUMS.items():
        assert tuple(flags[dest].choices) == enum.names(), dest
    if command == "run":
        assert tuple(flags["disturbance"].choices) == enums.DisturbanceKind.names()


def test_parameter_choices_are_the_enums_names():
    assert P.DERIVATIVES == enums.Derivative.names()
    assert P.SIGNUMS == enums.Signum.names()
    assert P.ORIGIN_RULES == enums.Origin.names()
    assert P.CONTROLLERS == enums.Controller.names()
    assert P.SYSTEMS == enums.System.names()
    assert P.DISTURBANCE_KINDS == enums.DisturbanceKind.names()
    for name in P.DISTURBANCE_KINDS:             # every name the enum has is accepted
        assert P.Disturbance(kind=name).kind == name
    for field, enum in (("derivative", enums.Derivative), ("origin", enums.Origin),
                        ("signum", enums.Signum)):
        for name in enum.names():
            assert enum.from_name(getattr(P.Options(**{field: name}), field)).label == name


def _defaults(command):
    flags = _flags(command)
    return {dest: flags[dest].default for dest in
            ("dt", "rtol", "derivative", "controller", "repaired_k0",
             "repaired_smooth_width") + (("k0", "disturbance", "system") if command == "run"
                                         else ("early_exit",))}


def _expected(command, o, g, d, r):
    out = dict(dt=o.dt, rtol=o.rtol, derivative=o.derivative, controller=o.controller,
               repaired_k0=r.k0, repaired_smooth_width=r.smooth_width)
    if command == "run":
        out.update(k0=g.k0, disturbance=d.kind, system=o.system)
    else:
        out.update(early_exit=o.early_exit)
    return out


@pytest.mark.parametrize("command", ["run", "sweep"])
def test_cli_defaults_are_the_dataclasses(command):
    assert _defaults(command) == _expected(command, P.Options(), P.Gains(), P.Disturbance(),
                                           P.Repaired())


@pytest.mark.parametrize("command", ["run", "sweep"])
def test_cli_defaults_follow_a_changed_dataclass_default(command, monkeypatch):
    """A flag whose default were a typed literal (1e-3, 1.1, 1e-6) would not follow."""
    o = P.Options(dt=2e-3, rtol=1e-7, derivative="exact", controller="repaired",
                  system="continuous", early_exit=1.5)
    g, d, r = P.Gains(k0=1.3), P.Disturbance(kind="clipped"), P.Repaired(k0=0.3,
                                                                           smooth_width=0.1)
    monkeypatch.setattr(cli, "Options", functools.partial(P.Options, **{
        k: getattr(o, k) for k in ("dt", "rtol", "derivative", "controller", "system",
                                   "early_exit")}))
    monkeypatch.setattr(cli, "Gains", functools.partial(P.Gains, k0=g.k0))
    monkeypatch.setattr(cli, "Disturbance", functools.partial(P.Disturbance, kind=d.kind))
    monkeypatch.setattr(cli, "Repaired", functools.partial(P.Repaired, k0=r.k0,
                                                           smooth_width=r.smooth_width))
    assert _defaults(command) == _expected(command, o, g, d, r)


def test_cli_options_of_run_and_sweep_are_built_by_one_function():
    run = cli._parser().parse_args(["run", "--scenario", "1", "--dt", "0.002", "--rtol",
                                    "1e-7", "--controller", "repaired"])
    sweep = cli._parser().parse_args(["sweep", "--map", "line", "--out", "x.csv", "--dt",
                                      "0.002", "--rtol", "1e-7", "--controller", "repaired",
                                      "--system", "sampled"])
    a, b = cli._options(run), cli._options(sweep)
    assert a == b == P.Options(dt=0.002, rtol=1e-7, atol=1e-10, controller="repaired")


# --- claims read their checks by name -------------------------------------------------

def _checks(names, outcomes):
    return claims.Checks(**{n: (f"statement {n}", ok) for n, ok in zip(names, outcomes)})


EVIDENCE = collections.defaultdict(lambda: 0.5)      # every number a rule may format


@pytest.mark.parametrize("key", sorted(claims.RULES))
def test_reordering_the_checks_leaves_every_verdict_unchanged(key):
    rule = claims.RULES[key]
    verdicts = set()
    for outcomes in itertools.product([False, True], repeat=len(rule.names)):
        c = _checks(rule.names, outcomes)
        verdict = rule.decide(c, EVIDENCE)
        verdicts.add(verdict)
        for order in itertools.permutations(rule.names):
            assert rule.decide(c.reordered(order), EVIDENCE) == verdict, (outcomes, order)
    assert len(verdicts) >= 2, "the verdict must depend on the checks"
    for name in set(rule.names) - set(rule.shown):   # each check it reads matters
        assert any(rule.decide(_checks(rule.names, o), EVIDENCE) !=
                   rule.decide(_checks(rule.names, [ok ^ (n == name) for ok, n in
                                                    zip(o, rule.names)]), EVIDENCE)
                   for o in itertools.product([False, True], repeat=len(rule.names))), name


def test_a_positional_rule_would_be_caught():
    """The foil: reading by position is what the test above would see change."""
    c = _checks(("a", "b"), (True, False))
    first = lambda checks: list(checks.values())[0]   # noqa: E731 - the old habit
    assert first(c) != first(c.reordered(("b", "a")))
    assert c.a == c.reordered(("b", "a")).a


@pytest.mark.parametrize("key", sorted(claims.RULES))
def test_a_missing_or_renamed_check_raises(key):
    rule = claims.RULES[key]
    for i, name in enumerate(rule.names):
        renamed = rule.names[:i] + (name + "_renamed",) + rule.names[i + 1:]
        with pytest.raises(ValueError, match="its rule reads"):
            claims._claim(key, "claim", "section", _checks(renamed, [True] * len(renamed)),
                          EVIDENCE)
        if name in rule.shown:                        # in the ledger, not in the verdict
            continue
        raised = False
        for outcomes in itertools.product([False, True], repeat=len(renamed)):
            try:
                rule.decide(_checks(renamed, outcomes), EVIDENCE)
            except AttributeError as exc:
                assert repr(name) in str(exc)
                raised = True
        assert raised, f"{key}'s rule never reads {name!r}"


def test_checks_map_statements_to_outcomes_in_order():
    c = claims.Checks(b=("second", False), a=("first", True))
    assert list(c.items()) == [("second", False), ("first", True)]
    assert c["first"] is True and c.names == ("b", "a")
    with pytest.raises(ValueError):
        claims.Checks(items=("x", True))              # would shadow Mapping.items
    with pytest.raises(ValueError):
        c.reordered(("a",))


def test_a_sentence_states_the_threshold_its_check_uses(monkeypatch):
    """Each threshold is one constant: changing it changes the sentence too."""
    monkeypatch.setattr(claims, "LINE_SHARE", 0.9)
    maps = {"line": {"converged": 0.92, "failed near the origin": 0.1,
                     "failed farther out": 0.0}, "far-line": {"converged": 1.0}}
    c = claims._region(maps)
    assert c.checks.line_map and "at least 90 % of starts converge" in next(iter(c.checks))


# --- the parameter table lives with the parameters ------------------------------------

def test_every_field_of_every_parameter_class_has_its_row():
    from dataclasses import fields

    from polarsmc.model.case import Case
    from polarsmc.model.dynamics import Robot

    table = P.parameter_table(values=True)
    classes = {"Gains": P.Gains, "Switching": P.Switching, "Disturbance": P.Disturbance,
               "Options": P.Options, "Kanayama": P.Kanayama, "Dixon": P.Dixon,
               "Aicardi": P.Aicardi, "Repaired": P.Repaired, "Actuators": P.Actuators,
               "Robot": Robot, "Case": Case}
    keys = [f"{g}.{f.name}" for g, cls in classes.items() for f in fields(cls)]
    assert list(table.index) == keys + ["simulate().seed"]
    for cls in classes.values():
        if cls is not Case:                   # Case's rows are kept in sim.params
            assert all(f.metadata["symbol"] for f in fields(cls)), cls
    assert (table[["symbol", "unit", "source, or where the paper is silent"]] != "").all().all()
    stated = table[table.status.isin(["stated", "departs"])]
    assert stated["paper value"].notna().all() and (stated["paper"] != "—").all()
    assert (table.loc[table.status == "ours only", "paper"] == "—").all()
    assert set(table.status) == {p.label for p in enums.Provenance}
    # our values are read from the defaults, not copied into the metadata
    assert table.loc["Gains.k0", "our value"] == P.Gains().k0
    mine = P.parameter_table({"Gains": P.Gains(k0=1.5)}, values=True)
    assert mine.loc["Gains.k0", "our value"] == 1.5 and mine.loc["Gains.k0", "polarsmc"] == "1.5"
    assert mine.loc["Gains.k0", "paper value"] == 1.1


def test_a_field_without_metadata_is_reported():
    import dataclasses

    @dataclasses.dataclass(frozen=True)
    class Extra:
        described: float = dataclasses.field(default=1.0, metadata=enums.about(
            "x", "m", enums.Provenance.OURS_ONLY, "a test"))
        bare: float = 2.0
        bare_too: int = 3

    with pytest.raises(ValueError, match=r"\['Extra.bare', 'Extra.bare_too'\]"):
        P.parameter_table({"Extra": Extra()})


# --- each formula once: g, D, A; the torques; the executor loop -------------------------

def test_g_of_errors_is_g_vector_of_the_switches_and_the_row_sign():
    from polarsmc.laws.sliding import g_of_errors, g_vector
    from polarsmc.laws.surfaces import switch

    for mode in enums.Mode:
        for signum in enums.Signum:
            for a, rho_e, phi_e in ((0.3, 0.02, -1.0), (-2.0, -3.0, 0.01)):
                sign2 = -1.0 if mode == enums.Mode.REVERSE else 1.0
                want = g_vector(a, switch(rho_e, signum, 0.05), switch(phi_e, signum, 0.05),
                                sign2)
                assert g_of_errors(a, rho_e, phi_e, signum, 0.05, mode) == want
    up = g_of_errors(0.3, 1.0, 1.0, enums.Signum.SIGN, 0.05, enums.Mode.POSITION)
    down = g_of_errors(0.3, 1.0, 1.0, enums.Signum.SIGN, 0.05, enums.Mode.REVERSE)
    assert up[0] == down[0] and up[1] == -down[1] != 0.0


@pytest.mark.parametrize("w_theta", [0.0, 0.05])
def test_the_amplification_matrix_holds_the_determinant(w_theta):
    import numpy as np

    from polarsmc.laws.sliding import amplification_matrix, determinant

    rng = np.random.default_rng(3)
    for _ in range(50):
        k0, s_theta = rng.uniform(0, 1.5), rng.normal(scale=0.1)
        g1, g2 = rng.uniform(-1.4, 1.4, 2)
        A = amplification_matrix(k0, s_theta, g1, g2, w_theta)
        D = determinant(k0, s_theta, g2, w_theta)
        assert A[1, 1] == D and A[0, 0] == 1.0 and A[1, 0] == 0.0
        assert np.linalg.det(A) == pytest.approx(D, abs=1e-12)
        u = rng.normal(size=2)                      # ds/dt = A u: u2 enters both rows
        assert A @ u == pytest.approx([u[0] + (A[0, 1]) * u[1], D * u[1]])
    assert np.array_equal(amplification_matrix(0.0, 0.3, 1.0, 1.0), np.eye(2))


def test_the_torques_are_one_formula_with_the_matrix_form_as_oracle():
    import numpy as np

    from polarsmc.model import dynamics
    from polarsmc.sim import actuators
    from polarsmc.sim.packing import kernel_options

    robot = dynamics.Robot(m=3.0, I_c=0.1, r=0.1, b=0.2, d=0.02)
    opt = kernel_options(robot=robot)
    assert dynamics.torque_constants(robot) == (opt.tau_m, opt.tau_i, opt.tau_f, opt.tau_b)
    rng = np.random.default_rng(0)
    v, w, u1, u2 = rng.normal(size=(4, 30))
    vec = dynamics.torque_pair.py_func(v, w, u1, u2, *dynamics.torque_constants(robot))
    for k in range(30):
        loop = actuators.torques(v[k], w[k], u1[k], u2[k], opt)
        assert loop == (vec[0][k], vec[1][k])        # bit for bit, the loop's formula
        np.testing.assert_allclose(loop, dynamics.computed_torque(
            (v[k], w[k]), (0.0, 0.0), (u1[k], u2[k]), robot), rtol=1e-12, atol=1e-12)
    rec = {"v": v[None], "omega": w[None], "u1": u1[None], "u2": u2[None]}
    assert np.array_equal(dynamics.wheel_torques(rec, 0, robot), np.stack(vec, axis=-1))


class _Reversed:
    """An executor whose futures finish in reverse order of submission."""

    def __init__(self):
        self.order = []

    def submit(self, fn, *args):
        from concurrent.futures import Future

        f = Future()
        self.order.append((f, fn, args))
        return f

    def finish(self):
        for f, fn, args in reversed(self.order):
            f.set_result(fn(*args))


def test_run_tasks_keeps_the_order_of_the_tasks():
    from polarsmc.studies.experiments import run_tasks

    tasks = [(i, 2) for i in range(5)]
    seen = []
    assert run_tasks(pow, tasks, done=seen.append) == [i * i for i in range(5)]
    assert seen == tasks
    ex = _Reversed()
    real_submit = ex.submit

    def submit(fn, *args):
        f = real_submit(fn, *args)
        if len(ex.order) == len(tasks):
            ex.finish()
        return f
    ex.submit = submit
    seen.clear()
    assert run_tasks(pow, tasks, executor=ex, done=seen.append) == [i * i for i in range(5)]
    assert seen == tasks
