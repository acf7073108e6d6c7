"""The public API is documented in numpydoc form, every argument by name (python-control's
habit), and every model function names the equation it implements."""

import inspect
import re

import pytest
from numpydoc.docscrape import NumpyDocString

import polarsmc
from polarsmc.sim import actuators, disturbance, metrics, packing, params, plant, registry
from polarsmc.laws import aicardi, dixon, kanayama, sliding, surfaces
from polarsmc.model import dynamics, kinematics, reference, scenarios
from polarsmc.sim import result
from polarsmc.studies import claims, experiments, regions
from polarsmc.outputs import plotting


def _py(obj):
    return getattr(obj, "py_func", obj)        # a numba dispatcher wraps the Python function


PUBLIC_FUNCTIONS = [
    polarsmc.simulate, polarsmc.scenario, polarsmc.scenarios,
    polarsmc.scenario5_toward_origin,
    kinematics.wrap_angle, kinematics.cartesian_rates, kinematics.polar_rates,
    surfaces.switch, surfaces.switch_rate, surfaces.tracking_errors,
    surfaces.position_surface,
    sliding.g_vector, sliding.position_control, sliding.heading_control,
    sliding.next_mode, sliding.position_law, sliding.worst_disturbance,
    sliding.g_of_errors, sliding.determinant, sliding.amplification_matrix,
    reference.reference_accelerations, reference.reference_step,
    kanayama.robot_frame_errors, kanayama.kanayama_control, kanayama.velocity_loop,
    kanayama.control, dixon.control, aicardi.control, aicardi.applies,
    registry.applies, registry.spec, dixon.dixon_errors, dixon.dixon_radius, dixon.dixon_law,
    dixon.oscillator_rate, dixon.oscillator_step, dixon.dixon_start, aicardi.aicardi_errors,
    aicardi.sinc, aicardi.aicardi_law,
    actuators.torques, actuators.input_from_torques, actuators.clamp, actuators.bounded_rate,
    actuators.actuate, actuators.saturated,
    plant.explicit_rk,
    packing.law_gains, packing.kernel_options,
    metrics.summary_records, metrics.settling_time, metrics.total_variation,
    metrics.converged,
    plotting.xy_plot, plotting.errors_plot, plotting.velocities_plot,
    plotting.scenario_figure,
    dynamics.computed_torque, dynamics.torque_plant, dynamics.wheel_torques,
    dynamics.torque_constants, dynamics.torque_pair, experiments.run_tasks,
    experiments.random_postures, experiments.initial_posture_study,
    experiments.parallel_summary, experiments.sweep, experiments.determinant_along,
    experiments.stays_bounded, experiments.lyapunov_along, experiments.lyapunov_rises,
    regions.map_cases, regions.region_map, regions.map_verdict,
    plotting.region_map_plot, plant.embedded_rk,
]
PUBLIC_CLASSES = [polarsmc.Gains, polarsmc.Options, polarsmc.Switching,
                  polarsmc.Disturbance, polarsmc.Case, polarsmc.Posture, polarsmc.Reference,
                  polarsmc.Limits, regions.MapSpec, experiments.Tolerance, dynamics.Robot,
                  disturbance.Draws, polarsmc.Actuators, params.Kanayama, params.Dixon,
                  params.Aicardi, scenarios.Scenario, result.SimResult, claims.Checks]


def _documented(section) -> set:
    names = set()
    for p in section:
        for name in re.split(r"\s*,\s*", p.name):
            names.add(name.strip().lstrip("*"))
    return names


def _name(obj):
    return _py(obj).__qualname__


@pytest.mark.parametrize("obj", PUBLIC_FUNCTIONS, ids=_name)
def test_every_function_argument_is_documented(obj):
    func = _py(obj)
    doc = NumpyDocString(inspect.getdoc(func) or "")
    params = [p for p in inspect.signature(func).parameters]
    missing = [p for p in params if p not in _documented(doc["Parameters"])]
    assert not missing, f"{func.__qualname__}: Parameters section lacks {missing}"
    assert doc["Returns"] or doc["Yields"], f"{func.__qualname__}: no Returns section"


@pytest.mark.parametrize("cls", PUBLIC_CLASSES, ids=lambda c: c.__name__)
def test_every_field_of_a_parameter_class_is_documented(cls):
    doc = NumpyDocString(inspect.getdoc(cls) or "")
    params = [p for p in inspect.signature(cls).parameters]
    missing = [p for p in params if p not in _documented(doc["Parameters"])]
    assert not missing, f"{cls.__name__}: Parameters section lacks {missing}"


def test_the_parser_sees_a_missing_argument():
    """The check above can fail: a docstring that names an argument only in prose."""
    def f(alpha, beta):
        """Do it with alpha and beta.

        Parameters
        ----------
        alpha : float
            The first.

        Returns
        -------
        float
        """

    doc = NumpyDocString(inspect.getdoc(f))
    assert "beta" not in _documented(doc["Parameters"])


MODEL = {
    kinematics: ["cartesian_rates", "polar_rates", "M_matrix", "N_matrix"],
    surfaces: ["tracking_errors", "sliding_variable", "position_surface", "heading_surface"],
    reference: ["reference_rates", "reference_accelerations", "reference_step"],
    sliding: ["position_control", "heading_control", "next_mode", "g_vector"],
    dynamics: ["H_matrix", "F_vector", "computed_torque", "torque_pair", "torque_plant"],
}


@pytest.mark.parametrize("mod", MODEL, ids=lambda m: m.__name__)
def test_each_model_function_names_its_equation(mod):
    for name in MODEL[mod]:
        doc = inspect.getdoc(_py(getattr(mod, name))) or ""
        first = doc.split("\n\n")[0]
        assert re.search(r"\((\d+)\)|Table I", first), f"{mod.__name__}.{name}: {first!r}"
