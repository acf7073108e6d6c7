import math

import numpy as np
import pytest

from polarsmc import (Case, Disturbance, Gains, Options, Posture, Reference, Switching, scenario,
                      simulate)
from polarsmc.dynamics import Robot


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
    from polarsmc.params import Kanayama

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
