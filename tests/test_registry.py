"""The controller registry: every controller the options accept has one entry, and the
simulator learns about a controller only from it (packing, states, supervision, where it
applies), so the entry and the loops agree."""

import numpy as np
import pytest

from polarsmc import Disturbance, Options, ParameterError, scenario, scenarios, simulate
from polarsmc.base.enums import Controller, Derivative, Mode
from polarsmc.laws import dixon
from polarsmc.sim.layout import N_LAW
from polarsmc.sim.packing import initial_state, kernel_options, law_gains
from polarsmc.sim.params import CONTROLLERS, Gains
from polarsmc.sim.registry import REGISTRY, ControllerSpec, applies, spec


def test_every_controller_the_options_accept_has_one_entry_and_its_own_code():
    assert set(REGISTRY) == set(CONTROLLERS)
    assert len({s.code for s in REGISTRY.values()}) == len(REGISTRY)
    for name, s in REGISTRY.items():
        assert s.name == name and s.code == Controller.from_name(name)


def test_an_unknown_controller_is_refused_naming_the_choices():
    with pytest.raises(ParameterError, match=r"controller must be one of .*'dixon'"):
        spec("pid")


def test_an_entry_with_a_state_count_the_loops_cannot_carry_is_refused():
    with pytest.raises(ValueError, match="n_states must be 0 or 2"):
        ControllerSpec("x", Controller.CHWA, "x", None, False, n_states=1)


@pytest.mark.parametrize("name", list(REGISTRY))
def test_the_kernel_options_carry_what_the_entry_says(name):
    s = spec(name)
    o = Options(controller=name)
    k = kernel_options(o)
    assert (k.controller, k.supervised, k.n_states) == (int(s.code), s.supervised, s.n_states)
    packed = () if s.pack is None else tuple(s.pack(s.record(o)))
    assert k.law.shape == (N_LAW,)
    assert tuple(k.law[:len(packed)]) == packed and not k.law[len(packed):].any()


def test_changing_a_comparison_gain_changes_only_that_controllers_law():
    base = kernel_options(Options(controller="dixon")).law
    o = Options(controller="dixon", dixon=Options().dixon.__class__(k1=9.0))
    assert kernel_options(o).law[0] == 9.0 and base[0] != 9.0
    # the other controllers' records do not reach the law of the one in use
    o = Options(controller="dixon", kanayama=Options().kanayama.__class__(kv=77.0))
    assert np.array_equal(kernel_options(o).law, base)


def test_only_the_repaired_entry_changes_the_laws_gains_and_the_reading():
    g = Gains()
    for name, s in REGISTRY.items():
        o = Options(controller=name)
        lg = law_gains(g, o)
        if name == "repaired":
            assert (lg.k0, lg.w_theta) == (o.repaired.k0, o.repaired.w_theta)
            assert s.exact and kernel_options(o).derivative == Derivative.EXACT
        else:
            assert (lg.k0, lg.w_theta) == (g.k0, 0.0) and not s.exact


def test_the_entrys_start_fills_the_controller_states():
    case = scenario(3)
    st = initial_state([case], Options(controller="dixon"))[0]
    assert (st["xc1"], st["xc2"], st["pc1"]) == dixon.dixon_start(case, Options().dixon)
    st = initial_state([case], Options(controller="kanayama"))[0]
    assert (st["xc1"], st["xc2"], st["pc1"]) == (0.0, 0.0, 0.0)


@pytest.mark.parametrize("system", ["sampled", "continuous"])
def test_unsupervised_controllers_run_in_baseline_mode_and_supervised_ones_switch(system):
    for name, s in REGISTRY.items():
        cases = [c for c in scenarios() if applies(name, c)]
        r = simulate(cases, options=Options(controller=name, system=system), duration=2.0,
                     record_interval=0.1, disturbance=Disturbance(kind="none"))
        modes = set(np.unique(r["mode"][~np.isnan(r["mode"])]).tolist())
        table_one = {float(m) for m in (Mode.POSITION, Mode.REVERSE, Mode.HEADING)}
        if s.supervised:
            assert modes and modes <= table_one, name
        else:
            assert modes == {float(Mode.BASELINE)}, name
        carries = np.nanmax(np.abs(r["zd1"])) > 0.0
        assert carries == (s.n_states > 0), name


def test_the_worst_disturbance_needs_a_supervised_controller():
    for name, s in REGISTRY.items():
        case = scenario(2) if name == "aicardi" else scenario(1)
        run = lambda: simulate(case, options=Options(controller=name), duration=0.01,  # noqa: E731
                               disturbance=Disturbance(kind="worst"))
        if s.supervised:
            assert run().status == ["ok"]
        else:
            with pytest.raises(ParameterError, match="worst"):
                run()
