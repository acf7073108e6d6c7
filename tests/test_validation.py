import inspect
import math
import re
from unittest import mock

import numpy as np
import pytest

from polarsmc import (Case, Disturbance, Gains, Options, Posture, Reference, Switching, scenario,
                      simulate)
from polarsmc.model.dynamics import Robot


@pytest.mark.parametrize("kwargs, match", [
    (dict(k0=1.0), r"k0 must be > 1"),
    (dict(k0=float("nan")), r"k0 must be a finite number"),
    (dict(k1=0.0), r"k1 must be > 0"),
    (dict(k2=-1.0), r"k2 must be > 0"),
    (dict(k3=0.0), r"k3 must be > 0"),
    (dict(k3_heading=-2.0), r"k3_heading must be > 0"),
    (dict(q1=0.0), r"q1 must be > 0"),
    (dict(q2=-10.0), r"q2 must be > 0"),
    (dict(p1=0.0), r"p1 must be > 0"),
    (dict(p2=float("inf")), r"p2 must be a finite number"),
    (dict(fm1=-0.1), r"fm1 must be >= 0"),
    (dict(k1="two"), r"k1 must be a finite number"),
])
def test_gains_reject_invalid(kwargs, match):
    with pytest.raises(ValueError, match=match):
        Gains(**kwargs)


@pytest.mark.parametrize("kwargs, match", [
    (dict(dt=0.0), r"dt must be > 0"),
    (dict(dt=-1e-3), r"dt must be > 0"),
    (dict(boundary_layer=0.0), r"boundary_layer must be > 0"),
    (dict(rho_eps=0.0), r"rho_eps must be > 0"),
    (dict(substeps=0), r"substeps must be an integer >= 1"),
    (dict(substeps=1.5), r"substeps must be an integer >= 1"),
    (dict(derivative="implicit"), r"derivative must be one of"),
    (dict(signum="tanh"), r"signum must be one of"),
    (dict(origin="polar"), r"origin must be one of"),
])
def test_options_reject_invalid(kwargs, match):
    with pytest.raises(ValueError, match=match):
        Options(**kwargs)


def test_posture_and_reference_reject_invalid():
    with pytest.raises(ValueError, match=r"rho must be >= 0"):
        Posture(-0.1, 0.0, 0.0)
    with pytest.raises(ValueError, match=r"phi must be a finite number"):
        Posture(1.0, math.nan, 0.0)
    with pytest.raises(ValueError, match=r"v_r must be a finite number"):
        Reference.constant(Posture(1, 0, 0), math.inf, 0.0)
    with pytest.raises(ValueError, match=r"strictly increasing"):
        Reference(Posture(1, 0, 0), times=(0.0, 0.0), v=(1.0, 1.0), omega=(0.0, 0.0))
    with pytest.raises(ValueError, match=r"start at 0"):
        Reference(Posture(1, 0, 0), times=(1.0,), v=(1.0,), omega=(0.0,))
    with pytest.raises(ValueError, match=r"same length"):
        Reference(Posture(1, 0, 0), times=(0.0,), v=(1.0, 2.0), omega=(0.0,))


def test_disturbance_switching_robot_reject_invalid():
    with pytest.raises(ValueError, match=r"disturbance kind must be one of"):
        Disturbance(kind="uniform")
    with pytest.raises(ValueError, match=r"variance must be >= 0"):
        Disturbance(variance=-1.0)
    with pytest.raises(ValueError, match=r"enter_distance must be > 0"):
        Switching(enter_distance=0.0)
    with pytest.raises(ValueError, match=r"brake must be True or False"):
        Switching(brake=1)
    with pytest.raises(ValueError, match=r"m must be > 0"):
        Robot(m=0.0)


def test_simulate_rejects_invalid():
    s = scenario(1)
    with pytest.raises(ValueError, match=r"duration must be > 0"):
        simulate(s, duration=0.0)
    with pytest.raises(ValueError, match=r"duration must be > 0"):
        simulate(s, duration=-1.0)
    with pytest.raises(ValueError, match=r"whole number of control periods"):
        simulate(s, duration=1.0005, options=Options(dt=1e-3))
    with pytest.raises(ValueError, match=r"record_interval must be a positive whole number"):
        simulate(s, duration=1.0, record_interval=0.0015)
    with pytest.raises(ValueError, match=r"record_interval must be > 0"):
        simulate(s, duration=1.0, record_interval=-0.01)
    with pytest.raises(ValueError, match=r"cases must be"):
        simulate([])
    with pytest.raises(ValueError, match=r"gains must be one Gains or a sequence of 2"):
        simulate([s, s], gains=[Gains()])
    with pytest.raises(ValueError, match=r"seed must be >= 0"):
        simulate(s, seed=-1)
    with pytest.raises(ValueError, match=r"different durations"):
        simulate([scenario(1, duration=5.0), scenario(2, duration=6.0)])
    with pytest.raises(ValueError, match=r"scenario must be one of 1-6"):
        scenario(7)
    with pytest.raises(ValueError, match=r"initial velocity"):
        Case(reference=s.reference, robot=s.robot, velocity=(1.0, np.nan))


def test_baseline_and_model_error_options_validated():
    from polarsmc.sim.params import Kanayama

    with pytest.raises(ValueError, match=r"controller must be one of"):
        Options(controller="pid")
    with pytest.raises(ValueError, match=r"input_gain must be > 0"):
        Options(input_gain=(0.0, 1.0))
    with pytest.raises(ValueError, match=r"input_gain must be a pair"):
        Options(input_gain=(1.0,))
    with pytest.raises(ValueError, match=r"kx must be > 0"):
        Kanayama(kx=0.0)
    with pytest.raises(ValueError, match=r"kanayama must be a Kanayama"):
        Options(kanayama=3)


# --- parameter hardening ("API defects") -------------------------------------------------------
# The tests below need only polarsmc.sim.params and polarsmc.model.dynamics.

from polarsmc.model import dynamics as D  # noqa: E402
from polarsmc.sim import params as P  # noqa: E402

NOT_NUMBERS = ["2", "2.5", b"2", "nan", True, False, np.True_, np.False_, None, [1.0], (1.0,),
               np.array([1.0]), 1 + 0j, 10**400]
NUMBERS = [2, 2.5, np.int64(3), np.int8(-1), np.uint16(7), np.float64(0.5), np.float32(0.25)]

# (constructor, field) for every real-valued field of the parameter classes
REAL_FIELDS = ([(P.Gains, f) for f in ("k0", "k1", "k2", "k3", "k3_heading", "q1", "q2",
                                       "p1", "p2", "fm1", "fm2")]
               + [(P.Switching, f) for f in ("enter_distance", "exit_distance", "enter_speed",
                                             "still_speed")]
               + [(P.Disturbance, f) for f in ("variance", "bound")]
               + [(P.Kanayama, f) for f in ("kx", "ky", "kth", "kv")]
               + [(P.Options, f) for f in ("dt", "boundary_layer", "rho_eps", "det_tol",
                                           "diverge_bound", "settle_distance", "settle_heading")]
               + [(D.Robot, f) for f in ("m", "I_c", "r", "b", "d")])

CHOICES = [(P.Options, "derivative", "derivative"), (P.Options, "signum", "signum"),
           (P.Options, "origin", "origin"), (P.Options, "controller", "controller"),
           (P.Disturbance, "kind", "disturbance kind")]


def _ids(value):
    return P.show(value, 20)


def test_parameter_error_is_a_value_error_and_exported():
    assert issubclass(P.ParameterError, ValueError) and P.ParameterError is not ValueError
    assert P.ParameterError.__module__ == "polarsmc"   # as it is imported
    assert "ParameterError" in P.__all__
    with pytest.raises(P.ParameterError) as info:
        P.Gains(k1=0.0)
    assert type(info.value) is P.ParameterError


@pytest.mark.parametrize("make", [
    lambda: P.Gains(k0=1.0), lambda: P.Gains(k1="two"), lambda: P.Gains(fm1=-0.1),
    lambda: P.Gains(fm2=2.0), lambda: P.Options(dt=0.0), lambda: P.Options(substeps=0),
    lambda: P.Options(substeps=1.5), lambda: P.Options(derivative="implicit"),
    lambda: P.Options(signum=["sat"]), lambda: P.Options(origin=np.array(["joint", "freeze"])),
    lambda: P.Options(controller="pid"), lambda: P.Options(input_gain=(0.0, 1.0)),
    lambda: P.Options(input_gain=(1.0,)), lambda: P.Options(input_gain=3.0),
    lambda: P.Options(input_gain=np.array(1.0)), lambda: P.Options(kanayama=3),
    lambda: P.Kanayama(kx=0.0), lambda: P.Disturbance(kind="uniform"),
    lambda: P.Disturbance(kind={}), lambda: P.Disturbance(variance=-1.0),
    lambda: P.Switching(enter_distance=0.0), lambda: P.Switching(brake=1),
    lambda: P.Switching(enter_distance=0.2, exit_distance=0.1), lambda: D.Robot(m=0.0),
    lambda: D.Robot(d=-0.01), lambda: P.check_finite("x", math.inf),
    lambda: P.check_positive("x", 0), lambda: P.check_int("x", 5, 0, 4),
    lambda: P.check_bool("x", 1),
])
def test_every_validation_failure_is_a_parameter_error(make):
    with pytest.raises(P.ParameterError):
        make()


@pytest.mark.parametrize("value", NOT_NUMBERS, ids=_ids)
def test_check_finite_rejects_non_numbers(value):
    with pytest.raises(P.ParameterError, match=r"^x must be a finite number, got "):
        P.check_finite("x", value)
    with pytest.raises(P.ParameterError, match=r"^x must be a finite number, got "):
        P.check_positive("x", value)


@pytest.mark.parametrize("value", NUMBERS, ids=_ids)
def test_check_finite_accepts_python_and_numpy_numbers(value):
    x = P.check_finite("x", value)
    assert type(x) is float and x == float(value)


@pytest.mark.parametrize("value", [np.int64(2), np.float64(2.5), np.float32(0.5), np.uint8(4)],
                         ids=_ids)
def test_check_positive_returns_a_python_float(value):
    x = P.check_positive("x", value)
    assert type(x) is float and x == float(value)


@pytest.mark.parametrize("cls, field", REAL_FIELDS, ids=lambda x: getattr(x, "__name__", x))
@pytest.mark.parametrize("value", ["2", True, False, np.True_, b"1"], ids=_ids)
def test_number_fields_reject_strings_and_bools(cls, field, value):
    with pytest.raises(P.ParameterError, match=rf"^{field} must be a finite number"):
        cls(**{field: value})


@pytest.mark.parametrize("cls, field", REAL_FIELDS, ids=lambda x: getattr(x, "__name__", x))
def test_number_fields_accept_numpy_scalars_as_python_floats(cls, field):
    default = getattr(cls(), field)
    obj = cls(**{field: np.float64(default)})
    assert type(getattr(obj, field)) is float and getattr(obj, field) == default


def test_integer_valued_numpy_scalars_accepted():
    assert P.Gains(k1=np.int64(3)).k1 == 3.0 and type(P.Gains(k1=np.int64(3)).k1) is float
    assert type(D.Robot(m=np.int32(5)).m) is float


@pytest.mark.parametrize("value", ["11", b"11", ("1", "1"), ["1.0", 1.0], (True, 1.0),
                                   (1.0, np.False_), (1.0, 2.0, 3.0), (), 1.0, None, {1.0, 2.0},
                                   np.array(1.0), np.ones(3), np.ones((2, 2))], ids=_ids)
def test_input_gain_must_be_a_pair_of_numbers(value):
    with pytest.raises(P.ParameterError, match=r"^input_gain must be (a pair|a finite number)"):
        P.Options(input_gain=value)


@pytest.mark.parametrize("value", [(2, 0.5), [1.0, 1.0], np.array([0.5, 2.0]),
                                   (np.float32(0.5), np.int64(2))], ids=_ids)
def test_input_gain_accepts_sequences_and_arrays_of_numbers(value):
    gain = P.Options(input_gain=value).input_gain
    assert type(gain) is tuple and all(type(g) is float for g in gain)
    assert gain == tuple(float(g) for g in value)


@pytest.mark.parametrize("value", [0, -1, 1001, 10**9, np.int64(10**9), 1.5, 2.0,
                                   np.float64(2.0), "2", b"2", True, False, np.True_, None, [2]],
                         ids=_ids)
def test_substeps_must_be_an_integer_from_1_to_1000(value):
    with pytest.raises(P.ParameterError,
                       match=r"^substeps must be an integer >= 1 and <= 1000, got "):
        P.Options(substeps=value)


@pytest.mark.parametrize("value", [1, 2, 1000, np.int64(2), np.int32(1000), np.uint8(7)],
                         ids=_ids)
def test_substeps_accepts_python_and_numpy_integers(value):
    n = P.Options(substeps=value).substeps
    assert type(n) is int and n == int(value)


def test_substeps_bound_is_documented():
    assert "1000" in inspect.getdoc(P.Options).split("substeps : int", 1)[1].split(" : ", 1)[0]


def test_check_int_rules_and_messages():
    assert P.check_int("n", 5, 1, 10) == 5
    assert type(P.check_int("n", np.int16(5), 1, 10)) is int
    assert P.check_int("n", -(10**30)) == -(10**30)   # no bounds
    with pytest.raises(P.ParameterError, match=r"^n must be an integer >= 1 and <= 10, got 0$"):
        P.check_int("n", 0, 1, 10)
    with pytest.raises(P.ParameterError, match=r"^n must be an integer >= 1 and <= 10, got 11$"):
        P.check_int("n", 11, 1, 10)
    with pytest.raises(P.ParameterError, match=r"^n must be an integer >= 0, got -1$"):
        P.check_int("n", -1, 0, None)
    with pytest.raises(P.ParameterError, match=r"^n must be an integer <= 3, got 4$"):
        P.check_int("n", 4, None, 3)
    with pytest.raises(P.ParameterError, match=r"^n must be an integer, got 1.5$"):
        P.check_int("n", 1.5)
    for bad in (True, np.True_, np.False_, "3", 3.0):
        with pytest.raises(P.ParameterError, match=r"^n must be an integer"):
            P.check_int("n", bad, 0, 10)


@pytest.mark.parametrize("field", ["brake", "n_surface"])
@pytest.mark.parametrize("value", [1, 0, 1.0, np.int64(1), "True", "", None, [True]], ids=_ids)
def test_switching_flags_must_be_true_or_false(field, value):
    with pytest.raises(P.ParameterError, match=rf"^{field} must be True or False, got "):
        P.Switching(**{field: value})


@pytest.mark.parametrize("field", ["brake", "n_surface"])
@pytest.mark.parametrize("value", [True, False, np.True_, np.False_], ids=_ids)
def test_switching_flags_accept_python_and_numpy_bools(field, value):
    flag = getattr(P.Switching(**{field: value}), field)
    assert type(flag) is bool and flag == bool(value)


def test_check_bool():
    assert P.check_bool("f", np.True_) is True and P.check_bool("f", False) is False
    with pytest.raises(P.ParameterError, match=r"^f must be True or False, got 'yes'$"):
        P.check_bool("f", "yes")


@pytest.mark.parametrize("kwargs, match", [
    (dict(fm1=2), r"^fm1 must be < p1 \(eta_1 = p1 - fm1 > 0, Theorem 1\), got fm1=2.0 >= p1=1.0$"),
    (dict(fm1=1.0), r"^fm1 must be < p1 .*got fm1=1.0 >= p1=1.0$"),
    (dict(p1=0.5), r"^fm1 must be < p1 .*got fm1=0.5 >= p1=0.5$"),
    (dict(fm2=3.0, p2=2.0), r"^fm2 must be < p2 \(eta_2 = p2 - fm2 > 0, Theorem 1\), got fm2=3.0"),
    (dict(p2=0.25), r"^fm2 must be < p2"),
])
def test_gains_require_positive_eta(kwargs, match):
    with pytest.raises(P.ParameterError, match=match):
        P.Gains(**kwargs)


def test_gains_defaults_and_valid_eta_accepted():
    assert P.Gains().eta == (0.5, 0.5)
    g = P.Gains(p1=3, fm1=2, p2=0.5, fm2=0)
    assert g.eta == (1.0, 0.5) and min(g.eta) > 0


@pytest.mark.parametrize("cls, field, label", CHOICES, ids=lambda x: getattr(x, "__name__", x))
@pytest.mark.parametrize("value", [["exact"], {"sat": 1}, {"none"}, 1, None, b"exact",
                                   ("exact",), mock.ANY, np.array(["exact"]),
                                   np.array(["sat", "joint"]), "x" * 100_000], ids=_ids)
def test_choice_fields_reject_non_strings_and_unknown_names(cls, field, label, value):
    with pytest.raises(P.ParameterError, match=rf"^{label} must be one of \(") as info:
        cls(**{field: value})
    assert len(str(info.value)) < 200


@pytest.mark.parametrize("cls, field, allowed", [
    (P.Options, "derivative", P.DERIVATIVES), (P.Options, "signum", P.SIGNUMS),
    (P.Options, "origin", P.ORIGIN_RULES), (P.Options, "controller", P.CONTROLLERS),
    (P.Disturbance, "kind", P.DISTURBANCE_KINDS)], ids=lambda x: getattr(x, "__name__", x))
def test_choice_fields_accept_every_listed_name(cls, field, allowed):
    for name in allowed:
        assert getattr(cls(**{field: name}), field) == name


BIG = [0.123456789] * 8000          # repr() is about 100 kB


@pytest.mark.parametrize("make", [
    lambda: P.Gains(k1=BIG), lambda: P.Gains(k0=BIG), lambda: P.Options(dt=BIG),
    lambda: P.Options(substeps=BIG), lambda: P.Options(input_gain=BIG),
    lambda: P.Options(input_gain=(1.0, BIG)), lambda: P.Options(derivative=BIG),
    lambda: P.Options(kanayama=BIG), lambda: P.Switching(brake=BIG),
    lambda: P.Switching(n_surface=BIG), lambda: P.Disturbance(kind=BIG),
    lambda: P.Disturbance(variance=BIG), lambda: P.Kanayama(kv=BIG), lambda: D.Robot(m=BIG),
    lambda: P.check_int("n", BIG, 1, 10), lambda: P.check_positive("x", "y" * 100_000),
])
def test_messages_do_not_echo_huge_values(make):
    assert len(repr(BIG)) > 100_000
    with pytest.raises(P.ParameterError) as info:
        make()
    message = str(info.value)
    assert len(message) < 200, message[:300]
    assert "..." in message


def test_show_truncates_repr_to_60_characters():
    assert P.show(0.5) == "0.5" and P.show("ab") == "'ab'"
    assert P.show("x" * 58) == repr("x" * 58)                 # 60 characters: kept whole
    cut = P.show("x" * 59)
    assert len(cut) == 60 and cut.endswith("...") and cut.startswith("'xxx")
    assert len(P.show(BIG)) == 60
    assert len(P.show(BIG, 20)) == 20

    class Broken:
        def __repr__(self):
            raise RuntimeError("no repr")

    assert "Broken" in P.show(Broken())


@pytest.mark.parametrize("cls", [P.Gains, P.Switching, P.Disturbance, P.Kanayama, P.Options,
                                 D.Robot], ids=lambda c: c.__name__)
def test_dataclass_docstrings_list_every_field(cls):
    from dataclasses import fields

    doc = inspect.getdoc(cls)
    assert "\nParameters\n----------\n" in doc
    section = re.split(r"\n\n(?=\w+\n-+\n)", doc.split("\nParameters\n----------\n", 1)[1])[0]
    documented = set()
    for line in section.splitlines():
        m = re.match(r"^([A-Za-z_][\w, ]*?) : \S", line)
        if m:
            documented.update(n.strip() for n in m.group(1).split(","))
    assert {f.name for f in fields(cls)} <= documented, documented
