"""One vocabulary (issue 17): each discrete option's names, each default and each
tolerance are written once, and everything that offers or reads them derives from there."""

from __future__ import annotations

import argparse
import functools

import pytest

from polarsmc.base import enums
from polarsmc.outputs import cli
from polarsmc.sim import params as P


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
