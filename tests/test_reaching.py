"""The reaching check as one function: it passes the repaired law, whose closed loop is
the reaching law (26), and fails the paper's law read kinematically."""

import numpy as np
import pytest

from polarsmc import Gains, Options
from polarsmc.studies.reaching import (layer_return, lyapunov_rise_table, reaching_escape,
                                       reaching_summary, reaching_table, reaching_until_flip)
from polarsmc.studies.repair import reaching_residual

CONT = dict(system="continuous")


@pytest.fixture(scope="module")
def tables():
    return {name: reaching_table(Options(**kw, **CONT), ["constant"], runs=(1,),
                                 law=name)
            for name, kw in (("repaired", dict(controller="repaired")),
                             ("kinematic", dict(derivative="kinematic")))}


def test_the_repaired_law_meets_the_reaching_law_and_the_foil_without_a_misses(tables):
    t = tables["repaired"]
    assert list(t[["law", "f", "scenario", "status"]].iloc[0]) == \
        ["repaired", "constant", 1, "ok"]
    assert t["instants"].iloc[0] > 400
    assert t["error"].iloc[0] < 1e-3
    assert t["error without A"].iloc[0] > 0.05
    assert t["V rises"].iloc[0] == 0 and t["V falls"].iloc[0]
    assert t["within bound"].iloc[0] and t["bound negative"].iloc[0]


def test_the_check_fails_the_paper_law_read_kinematically(tables):
    # the foil of the verdict: a law whose closed loop is not (26)
    t = tables["kinematic"]
    assert t["error"].iloc[0] > 1.0
    assert t["V rises"].iloc[0] > 0.1 and not t["V falls"].iloc[0]


def test_the_summary_counts_the_residuals_instants():
    from polarsmc import scenario, simulate, Disturbance

    r = simulate(scenario(1), options=Options(controller="repaired", **CONT),
                 disturbance=Disturbance(kind="none"), record_interval=1e-3, duration=0.5)
    s, res = reaching_summary(r, 0), reaching_residual(r, 0)
    assert s["instants"] == len(res) > 0
    assert s["V rises"] == (res["dV"] > 0).mean()
    assert "law" not in reaching_table(r.options, ["none"], runs=(1,), duration=0.2)


class _Stopped:
    """A recorded run that stops (NaN) after four instants, as a SimResult would show."""

    def __init__(self):
        self.time = np.arange(6) * 0.1
        self.gains = [Gains()]
        nan = np.nan
        self._data = {"s1": np.array([[3.0, 2.0, 1.0, 0.5, nan, nan]]),
                      "s2": np.array([[4.0, 2.0, 1.0, 0.5, nan, nan]]),
                      "omega": np.array([[0.0, -7.0, 50.0, -80.0, nan, 9e9]])}

    def __getitem__(self, name):
        return self._data[name]

    def summary(self):
        return {"min_det": np.array([0.3])}


def test_the_escape_is_read_up_to_the_last_finite_instant():
    e = reaching_escape(_Stopped(), q=2.0)
    assert e["t_end"] == pytest.approx(0.3)
    assert e["s0"] == 5.0 and e["s_end"] == pytest.approx(np.hypot(0.5, 0.5))
    assert e["s_min"] == e["s_end"]
    assert e["predicted"] == pytest.approx(5.0 * np.exp(-0.6))
    assert e["omega_max"] == 80.0            # not the 9e9 after the stop
    assert e["min_det"] == 0.3
    assert reaching_escape(_Stopped())["predicted"] == \
        pytest.approx(5.0 * np.exp(-Gains().q1 * 0.3))


class _Recorded:
    """A recorded run built from given signals."""

    def __init__(self, t, **signals):
        self.time = np.asarray(t, float)
        self.gains = [Gains()]
        self._data = {k: np.asarray(v, float)[None, :] for k, v in signals.items()}

    def __getitem__(self, name):
        return self._data[name]


def test_reaching_until_flip_checks_the_bound_before_the_first_sign_change():
    # paper's gains: q1 = q2 = 10, eta = (0.5, 0.5); with s1 = s2 = exp(-k t), V = s^2,
    # dV/dt = -2k s^2 against the bound -20 s^2 - s: met for k = 20 while s > 0.05,
    # missed by s for k = 10 (the foil)
    assert (Gains().q1, Gains().q2, Gains().eta) == (10.0, 10.0, (0.5, 0.5))
    t = np.linspace(0.0, 2.0, 2001)
    rho = np.where(t < 1.0, 1.0, -1.0)          # rho_e changes sign at t = 1
    out = {}
    for k in (20.0, 10.0):
        s = np.where(t < 1.0, np.exp(-k * t), 3.0)
        run = _Recorded(t, s1=s, s2=s, rho_e=rho, phi_e=np.ones_like(t))
        out[k] = reaching_until_flip(run)
    assert out[20.0]["share"] == 1.0 and out[10.0]["share"] == 0.0
    assert out[20.0]["t_flip"] == pytest.approx(1.0, abs=1e-3)
    assert out[20.0]["jump"] == pytest.approx(3 * np.sqrt(2))
    assert out[20.0]["t_reach"] == pytest.approx(np.log(np.sqrt(2) / 0.01) / 20.0, abs=1e-3)


def test_layer_return_finds_the_entry_and_the_largest_exit():
    t = np.arange(6.0)
    run = _Recorded(t, s1=[1.0, 0.5, 0.03, 0.2, 0.7, 0.01], s2=np.zeros(6))
    out = layer_return(run, layer=0.05)
    assert (out["index"], out["t_reach"], out["back_up"], out["t_back"]) == \
        (2, 2.0, 0.7, 4.0)


def test_lyapunov_rise_table_separates_the_exact_reading_from_the_kinematic():
    from polarsmc import Disturbance, scenario, simulate
    from polarsmc.studies.experiments import lyapunov_rises

    quiet = Disturbance(kind="none")
    configs = {"exact": (Options(derivative="exact", **CONT), quiet),
               "kinematic": (Options(**CONT), quiet)}
    shares, status = lyapunov_rise_table(configs, numbers=[1])
    assert list(shares.index) == ["Scenario 1"] and list(shares.columns) == list(configs)
    assert list(status["kinematic"]) == ["ok"]
    assert shares.loc["Scenario 1", "exact"] < 1e-3            # (28) by construction
    assert shares.loc["Scenario 1", "kinematic"] > 1e-3        # the reading that is not
    r = simulate(scenario(1), options=Options(**CONT), disturbance=quiet,
                 record_interval=1e-3)
    assert shares.loc["Scenario 1", "kinematic"] == lyapunov_rises(r, outside=0.05)["share"]


def test_the_growth_bound_holds_along_repaired_runs_and_a_looser_k0_breaks_it():
    """|s_theta| <= (|s2| + |Gamma| + sqrt(2) k0 w/2) / (1 - sqrt(2) k0) along the run;
    written with a smaller k0 than the run's (a bound the algebra does not give), it
    fails at the k0 = 0.65 start whose transient the 1e6 guard stopped."""
    from polarsmc import Disturbance, Repaired, simulate
    from polarsmc.studies.reaching import growth_bound_along
    from polarsmc.studies.regions import map_cases

    case = map_cases("line", 8)[1][128]
    run = simulate(case, disturbance=Disturbance(kind="none"), record_interval=1e-3,
                   options=Options(controller="repaired", diverge_bound=1e10,
                                   repaired=Repaired(k0=0.65), **CONT))
    good = growth_bound_along(run)
    assert good["holds"] and 0 < good["ratio"] <= 1 and len(good["t"]) > 1000
    bad = growth_bound_along(run, k0=0.5)
    assert not bad["holds"] and bad["ratio"] > 1
    with pytest.raises(ValueError, match="1/sqrt"):
        growth_bound_along(run, k0=0.75)
