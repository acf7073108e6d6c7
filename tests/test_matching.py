"""The gain rule of the comparison controllers (polarsmc.studies.matching) and the
defaults in polarsmc.sim.params that it produced."""

import pytest

from polarsmc.model.scenarios import scenario
from polarsmc.sim.params import Aicardi, Dixon, Kanayama
from polarsmc.studies.matching import (CONT, FAMILIES, MATCHED_ON, family_options,
                                       match_lambda, matched_default,
                                       settling_time)

DEFAULT_LAMBDA = {"dixon": Dixon().k1, "aicardi": Aicardi().gamma}


def test_family_members_carry_the_rule():
    kan = family_options("kanayama", 1.5).kanayama
    assert kan == Kanayama(kx=1.5, ky=1.5**2, kth=3.0, kv=15.0)
    assert kan.ky == pytest.approx(kan.kth**2 / 4)          # critically damped
    opt = family_options("dixon", 2.0, options=CONT)
    assert opt.controller == "dixon" and opt.system == "continuous"
    with pytest.raises(ValueError, match="controller must be one of"):
        family_options("samson", 1.0)


@pytest.mark.parametrize("controller", sorted(DEFAULT_LAMBDA))
def test_the_defaults_are_members_of_their_family(controller):
    lam = DEFAULT_LAMBDA[controller]
    member = getattr(family_options(controller, lam), controller)
    default = getattr(family_options(controller, lam).__class__(), controller)
    for name, value in vars(default).items():
        if value is None:
            assert getattr(member, name) is None, name
        else:
            assert getattr(member, name) == pytest.approx(value, rel=1e-12), name


@pytest.mark.parametrize("controller", sorted(DEFAULT_LAMBDA))
def test_the_rule_reproduces_the_defaults(controller):
    """Bisection on the settling time, rounded to two digits, gives the default."""
    assert matched_default(controller) == DEFAULT_LAMBDA[controller]


def test_a_wrong_default_would_fail():
    # foil: 0.05 below Aicardi's default the family settles on the other side throughout
    lam = DEFAULT_LAMBDA["aicardi"]
    with pytest.raises(ValueError):
        match_lambda("aicardi", bracket=(lam - 0.055, lam - 0.045), xtol=0.01)


def test_matched_lambda_equalises_the_settling_times():
    case = scenario(MATCHED_ON["aicardi"])
    lam = match_lambda("aicardi", case, xtol=1e-3)
    gap = settling_time(family_options("aicardi", lam), case) - settling_time(CONT, case)
    assert abs(gap) < 0.02
    assert set(FAMILIES) == set(MATCHED_ON)
