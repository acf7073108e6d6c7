"""Every argument of the public API is documented (python-control's habit)."""

import inspect

import pytest

import polarsmc
from polarsmc import dynamics, metrics, plotting


PUBLIC = [polarsmc.simulate, polarsmc.scenario, polarsmc.Gains, polarsmc.Options,
          polarsmc.Switching, polarsmc.Case, plotting.scenario_figure, metrics.settling_time]


@pytest.mark.parametrize("obj", PUBLIC, ids=lambda o: o.__name__)
def test_every_parameter_is_documented(obj):
    doc = inspect.getdoc(obj) or ""
    target = obj.__init__ if inspect.isclass(obj) else obj
    params = [p for p in inspect.signature(target).parameters if p not in ("self",)]
    missing = [p for p in params if p not in doc]
    assert not missing, f"{obj.__name__}: undocumented {missing}"


def test_each_model_function_names_its_equation():
    from polarsmc import controllers, kinematics, reference, surfaces

    for mod, names in ((kinematics, ["cartesian_rates", "polar_rates", "M_matrix", "N_matrix"]),
                       (surfaces, ["tracking_errors", "sliding_variables", "surface"]),
                       (reference, ["reference_rates"]),
                       (controllers, ["position_law", "heading_law"]),
                       (dynamics, ["H_matrix", "F_vector", "computed_torque", "torque_plant"])):
        for name in names:
            doc = getattr(mod, name).__doc__
            assert "(" in doc and any(ch.isdigit() for ch in doc), f"{mod.__name__}.{name}"
